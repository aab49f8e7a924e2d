#include "wheelchair_vs/perception/corridor_check.hpp"

#include <cmath>
#include <cstdio>

#include "wheelchair_vs/error.hpp"

namespace wvs {

const char* to_string(CorridorCheck c) {
    switch (c) {
        case CorridorCheck::Passed: return "passed";
        case CorridorCheck::NotACorridor: return "not_a_corridor";
        case CorridorCheck::InconsistentWidth: return "inconsistent_width";
    }
    return "unknown";
}

void CorridorCheckParams::validate() const {
    require_in_range("check forward_margin", forward_margin, 0.0, 5.0);
    require_in_range("check agree_rad", agree_rad, 1e-4, M_PI / 2);
    require_in_range("check prior_gate_rad", prior_gate_rad, 1e-4, M_PI / 2);
    require_in_range("check max_rival_ratio", max_rival_ratio, 0.0, 1.0);
    require_in_range("check width_tolerance", width_tolerance, 0.0, 10.0);
    manhattan.validate();
}

namespace {

std::string fmt(const char* f, double a, double b = 0.0, double c = 0.0) {
    char buf[256];
    std::snprintf(buf, sizeof buf, f, a, b, c);
    return buf;
}

double deg(double rad) { return rad * 180.0 / M_PI; }

}  // namespace

bool forward_in_view(const ManhattanHorizon& h, const CameraModel& camera, const CorridorCheckParams& p) {
    if (!h.found) return true;  // no frame to judge by
    if (h.forward.z() <= 1e-6) return false;
    const double u = camera.u_of_x(h.forward.x() / h.forward.z());
    const double m = p.forward_margin * camera.width;
    return u >= -m && u <= camera.width + m;
}

CorridorVerdict check_forward_direction(const Eigen::Vector3d& d, const ManhattanHorizon& h, const CameraModel& camera,
                                        const CorridorCheckParams& p) {
    CorridorVerdict v;
    if (!p.enabled || !h.found) return v;
    if (h.rival_ratio() > p.max_rival_ratio) {
        v.check = CorridorCheck::NotACorridor;
        v.reason = fmt("not a corridor ahead: the scene's horizontal directions are ambiguous (a frame %.0f deg "
                       "from the best one has %.0f %% of its vote)",
                       deg(frame_gap(h.rival_azimuth, h.forward_azimuth)),
                       100.0 * h.rival_ratio());
        return v;
    }
    if (!forward_in_view(h, camera, p)) {
        v.check = CorridorCheck::NotACorridor;
        const double u = h.forward.z() > 1e-6 ? camera.u_of_x(h.forward.x() / h.forward.z()) : NAN;
        v.reason = fmt("not a corridor ahead: the scene's forward direction is %.0f deg to the side (u = %.0f px), "
                       "outside the view: facing a wall or looking across",
                       deg(std::abs(h.forward_azimuth)), u);
        return v;
    }
    // Azimuth on the horizon (the elevation is the Manhattan prior's business).
    const double a_f = azimuth_gap(h.azimuth(d), h.forward_azimuth);
    const double bound = p.agree_rad;
    if (a_f > bound) {
        const double a_l = azimuth_gap(h.azimuth(d), h.forward_azimuth + M_PI / 2);
        v.check = CorridorCheck::NotACorridor;
        v.reason = a_l <= bound
                       ? fmt("not a corridor ahead: the vanishing point is the scene's lateral direction, %.0f deg "
                             "to the side (%.1f deg from it; the direction nearer the optical axis is %.1f deg "
                             "from it)",
                             deg(std::abs(h.azimuth(d))), deg(a_l), deg(a_f))
                       : fmt("not a corridor ahead: the vanishing point is %.1f deg from the scene's forward "
                             "direction (more than %.1f: clutter or a chance meeting of lines)",
                             deg(a_f), deg(bound));
    }
    return v;
}

CorridorVerdict check_corridor_width(double x_f, double theta_l, double theta_r, double h_m, double W_m,
                                     const CorridorCheckParams& p) {
    CorridorVerdict v;
    if (!p.enabled || p.width_tolerance <= 0.0 || !std::isfinite(x_f)) return v;
    const double cos_psi = 1.0 / std::sqrt(1.0 + x_f * x_f);
    const bool L = std::isfinite(theta_l), R = std::isfinite(theta_r);
    if (L && R) {
        const double w = h_m * std::abs(std::tan(theta_l) - std::tan(theta_r)) * cos_psi;
        if (std::abs(w - W_m) > p.width_tolerance * W_m) {
            v.check = CorridorCheck::InconsistentWidth;
            v.reason = fmt("inconsistent width: the boundaries imply a corridor %.2f m wide, the known width is "
                           "%.2f m (tolerance %.0f %%)",
                           w, W_m, 100.0 * p.width_tolerance);
        }
    } else if (L || R) {
        const double X = h_m * std::abs(std::tan(L ? theta_l : theta_r)) * cos_psi;
        if (X > (1.0 + p.width_tolerance) * W_m) {
            v.check = CorridorCheck::InconsistentWidth;
            v.reason = std::string("inconsistent width: the ") + (L ? "left" : "right") +
                       fmt(" boundary puts its wall %.2f m to the side, farther than the corridor is wide (%.2f m "
                           "+ %.0f %%)",
                           X, W_m, 100.0 * p.width_tolerance);
        }
    }
    return v;
}

}  // namespace wvs
