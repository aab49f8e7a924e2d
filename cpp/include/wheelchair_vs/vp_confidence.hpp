// Confidence of one frame's corridor features, calibrated on real photographs: a higher value means a lower
// forward-direction error (docs/perception-integrity.md has the curve: confidence bins vs median error).
#pragma once

#include "wheelchair_vs/corridor_features.hpp"

namespace wvs {

// In [0, 1], of features that passed the integrity checks (0 otherwise is the caller's convention).
double corridor_confidence(const CorridorFeatures& f);

}  // namespace wvs
