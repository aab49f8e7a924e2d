#include "bindings.hpp"

// Placeholder until the simulation bindings land; replaced by the owner of that concept.
void bind_simulation(py::module_& m) { (void)m; }
