#include "bindings.hpp"

// Placeholder until the perception bindings land; replaced by the owner of that concept.
void bind_perception(py::module_& m) { (void)m; }
