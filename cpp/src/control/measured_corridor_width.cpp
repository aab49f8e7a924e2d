#include "wheelchair_vs/control/measured_corridor_width.hpp"

#include <algorithm>
#include <cmath>

namespace wvs {

std::pair<double, double> law_corridor_width_bounds(const ControlParams& p) {
    const double W = p.corridor_width;
    const double lo = std::max((1.0 - width_deviation_max) * W, p.margin_l + p.margin_r + min_free_travel_m);
    return {lo, std::max(lo, (1.0 + width_deviation_max) * W)};
}

double law_corridor_width(const ControlParams& p, double measured_m) {
    if (!p.measured_width || !std::isfinite(measured_m) || measured_m <= 0.0) return p.corridor_width;
    const auto [lo, hi] = law_corridor_width_bounds(p);
    return std::clamp(measured_m, lo, hi);
}

void apply_law_corridor_width(AssistanceController& ctl, double configured_m, double measured_m) {
    ControlParams c = ctl.params();
    c.corridor_width = configured_m;
    const double w = law_corridor_width(c, measured_m);
    if (std::abs(w - ctl.params().corridor_width) <= 0.005) return;
    try {
        ctl.set_corridor_width(w);
    } catch (const std::exception&) {
        // law_corridor_width keeps the chair's free travel > 0, so the intervals are ordered; should the
        // controller still refuse, the intervals in force stay.
    }
}

}  // namespace wvs
