#include "wheelchair_vs/control/measured_corridor_width.hpp"

#include <algorithm>
#include <cmath>

namespace wvs {

double law_corridor_width(const ControlParams& p, double measured_m) {
    const double configured = p.corridor_width;
    if (!p.measured_width || !std::isfinite(measured_m) || measured_m <= 0.0) return configured;
    const double lo = std::max((1.0 - width_deviation_max) * configured, p.margin_l + p.margin_r + min_free_travel_m);
    const double hi = std::max(lo, (1.0 + width_deviation_max) * configured);
    return std::clamp(measured_m, lo, hi);
}

}  // namespace wvs
