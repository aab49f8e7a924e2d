#include "bindings.hpp"

PYBIND11_MODULE(_core, m) {
    m.doc() = "wheelchair-vs C++ core: features, control law, haptic force, perception, rendering";
    m.attr("__version__") = WVS_VERSION;
    bind_errors(m);
    bind_features(m);
    bind_control(m);
    bind_safety(m);
    bind_perception(m);
    bind_overlay(m);
    bind_simulation(m);
}
