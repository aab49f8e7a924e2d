#include "wheelchair_vs/vp_confidence.hpp"

#include <algorithm>
#include <cmath>

namespace wvs {

double corridor_confidence(const CorridorFeatures& f) { return std::clamp(f.inlier_share, 0.0, 1.0); }

}  // namespace wvs
