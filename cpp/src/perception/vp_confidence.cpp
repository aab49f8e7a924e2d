#include "wheelchair_vs/perception/vp_confidence.hpp"

#include <algorithm>
#include <cmath>

namespace wvs {

double corridor_confidence(const CorridorFeatures& f, double agree_rad) {
    const double q_lines = std::clamp(f.vp_directions / 20.0, 0.05, 1.0);
    // Without a horizon frame (checks disabled) the factors it gives are neutral.
    const double q_horizon = std::isfinite(f.forward_support) ? std::clamp(f.forward_support / 0.05, 0.05, 1.0) : 1.0;
    const double q_sides = f.valid_left && f.valid_right ? 1.0 : 0.7;
    const double gap = std::isfinite(f.forward_agreement_rad) ? f.forward_agreement_rad : 0.0;
    const double q_agree = std::clamp(1.0 - 0.5 * gap / std::max(agree_rad, 1e-9), 0.0, 1.0);
    return std::pow(q_lines * q_horizon * q_sides * q_agree, 0.25);
}

}  // namespace wvs
