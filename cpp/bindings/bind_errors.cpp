#include "bindings.hpp"
#include "wheelchair_vs/error.hpp"

void bind_errors(py::module_& m) {
    // wvs::Error -> wheelchair_vs.WheelchairVsError (a ValueError), message kept.
    static py::exception<wvs::Error> exc(m, "WheelchairVsError", PyExc_ValueError);
    (void)exc;
}
