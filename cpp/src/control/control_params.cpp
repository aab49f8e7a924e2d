#include "wheelchair_vs/control/control_params.hpp"

#include <algorithm>
#include <sstream>

#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/interval.hpp"
#include "wheelchair_vs/control/theta_intervals.hpp"

namespace wvs {

void ControlParams::validate() const {
    mount.validate();
    require_in_range("fov", fov, 1e-3, 3.1);
    Interval{xf_min, xf_safe_min, xf_safe_max, xf_max}.validate("xf");
    theta_intervals(corridor_width, mount.h, margin_l, margin_r, margin_act);
    require_positive("lambda", lambda);
    require_in_range("alpha", alpha, 0.0, 1.0);
    require_in_range("f_max", f_max, 0.0, 1e3);
    require_in_range("correction_band", correction_band, 1e-6, 10.0);
    require_in_range("u_star", u_star, -5.0, 5.0);
    require_in_range("passive_gain_u", passive_gain_u, 0.0, 1e3);
    require_in_range("passive_gain_omega", passive_gain_omega, 0.0, 1e3);
    require_in_range("response_time", response_time, 0.0, 3.0);
    require_in_range("gain_boost", gain_boost, 0.0, 10.0);
}

void ControlParams::set_margins_from_footprint(double chair_width_m, double wall_clearance_m) {
    require_in_range("chair_width", chair_width_m, 0.0, 5.0);
    require_in_range("wall_clearance", wall_clearance_m, 0.0, 5.0);
    require_finite("mount.w", mount.w);
    const double half = chair_width_m / 2.0;
    margin_l = std::max(0.0, half - mount.w) + wall_clearance_m;
    margin_r = std::max(0.0, half + mount.w) + wall_clearance_m;
}

ControlParams ControlParams::paper_defaults() {
    ControlParams p;  // the member defaults are the paper's §6.1 values (force signs: see haptic_force.hpp)
    p.validate();
    return p;
}

std::string ControlParams::to_string() const {
    std::ostringstream os;
    os << "ControlParams(h=" << mount.h << ", w=" << mount.w << ", l=" << mount.l << ", fov=" << fov << ", xf=[" << xf_min << ", "
       << xf_safe_min << ", " << xf_safe_max << ", " << xf_max << "], corridor_width=" << corridor_width
       << ", measured_width=" << (measured_width ? "true" : "false")
       << ", margin_l=" << margin_l << ", margin_r=" << margin_r << ", margin_act=" << margin_act
       << ", lambda=" << lambda << ", alpha=" << alpha << ", f_max=" << f_max
       << ", force_sign=" << wvs::to_string(force_sign) << ", mode=" << wvs::to_string(mode)
       << ", law=" << wvs::to_string(law) << ", response_time=" << response_time << ", gain_boost=" << gain_boost << ")";
    return os.str();
}

const char* to_string(ForceSign s) { return s == ForceSign::Paper ? "paper" : "correction"; }

const char* to_string(ControlMode m) {
    switch (m) {
        case ControlMode::Assist: return "assist";
        case ControlMode::Passive: return "passive";
        case ControlMode::Autonomous: return "autonomous";
    }
    return "?";
}

ForceSign force_sign_from_string(const std::string& s) {
    if (s == "paper") return ForceSign::Paper;
    if (s == "correction") return ForceSign::Correction;
    throw Error("force_sign = '" + s + "' must be 'paper' or 'correction'");
}

ControlMode control_mode_from_string(const std::string& s) {
    if (s == "assist") return ControlMode::Assist;
    if (s == "passive") return ControlMode::Passive;
    if (s == "autonomous") return ControlMode::Autonomous;
    throw Error("mode = '" + s + "' must be 'assist', 'passive' or 'autonomous'");
}

const char* to_string(ControlLaw l) { return l == ControlLaw::Paper ? "paper" : "reach"; }

ControlLaw control_law_from_string(const std::string& s) {
    if (s == "paper") return ControlLaw::Paper;
    if (s == "reach") return ControlLaw::Reach;
    throw Error("law = '" + s + "' must be 'paper' or 'reach'");
}

}  // namespace wvs
