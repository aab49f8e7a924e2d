#include "bindings.hpp"
#include "wheelchair_vs/error.hpp"

void bind_errors(py::module_& m) {
    // wvs::Error -> wheelchair_vs.WheelchairVsError (a ValueError subclass), message kept.
    py::register_exception<wvs::Error>(m, "WheelchairVsError", PyExc_ValueError);
}
