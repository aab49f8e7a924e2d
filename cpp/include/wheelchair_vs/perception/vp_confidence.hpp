// Confidence of one frame's corridor features, calibrated on real photographs (the tuning half of yud-more
// and yud-indoor; docs/perception-integrity.md has the curve: confidence bins vs median error on both halves):
// a higher value means a lower forward-direction error. It is the geometric mean of four factors in [0, 1]:
//   q_lines   = clamp(n_dir / 20, 0.05, 1)          n_dir: distinct lines (orientations) through the vanishing point
//   q_horizon = clamp(S_f / 0.05, 0.05, 1)          S_f: share of the whole-horizon vote on the forward axis
//   q_sides   = 1 with both boundaries, 0.7 with one (θ_m then rests on the known width)
//   q_agree   = 1 - 0.5 |Δφ| / agree_rad      Δφ: azimuth gap between the vanishing point and the forward axis
// Measured on the photographs, the share of inlier length (the confidence before) ranked the errors worse
// (Spearman -0.17 on the tuning half) than the distinct lines (-0.30) and the forward support (-0.32).
#pragma once

#include "wheelchair_vs/perception/corridor_features.hpp"

namespace wvs {

// In [0, 1], of features that passed the integrity checks (the caller gives 0 to the others).
// agree_rad: the check's agreement bound, in [rad] (> 0).
double corridor_confidence(const CorridorFeatures& f, double agree_rad);

}  // namespace wvs
