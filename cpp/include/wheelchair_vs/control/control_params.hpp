// Every parameter of the assistance control law, with its unit. Validated on construction from
// Python and by the controller; each error names the offending field.
#pragma once
#include <string>

#include "wheelchair_vs/camera_mount.hpp"

namespace wvs {

// How the joystick force of eq (14) takes its signs.
enum class ForceSign {
    Paper,       // eq (15): quadrant of (x_f - x_f*, θ_m - θ_m*), force frame of Fig. 2d (see haptic_force.hpp)
    Correction,  // signs of the correction u_c = -λ J^⊕H e, smoothed over a band: the stick is pushed the way
                 // the chair is corrected, and the force stays continuous (eq 15 is not: haptic_force.hpp)
};

// What the controller does with the user's command.
enum class ControlMode {
    Assist,      // eq (13): u = -λ J^⊕H e + P u_op
    Passive,     // eq (16): u = -λ J^⊕H e + P (u_op - u_f), u_f from the force on the stick
    Autonomous,  // corridor following: u = u*, ω servoes s to s* (Pasteau et al. 2016)
};

// Which activation and gain the law uses (beyond the paper, issue 14).
enum class ControlLaw {
    Paper,  // eq (9) on the measured features, constant λ
    Reach,  // eq (9) on the features predicted over response_time under the user's command as well (time to
            // the limit, not only distance), and λ (1 + gain_boost max(h)) (a fast turn toward the wall is caught)
};

struct ControlParams {
    CameraMount mount;          // camera mount (h, w, l), eq (1)-(2): c_t_r = (w, h, -l) in the camera frame
    double fov = 1.4835298641951802;  // horizontal field of view, in [rad] (85°)

    // x_f intervals of eq (9): tolerated [xf_min, xf_max], safe [xf_safe_min, xf_safe_max] (normalized).
    double xf_min = -0.9;
    double xf_safe_min = -0.3;
    double xf_safe_max = 0.3;
    double xf_max = 0.9;

    // θ_m intervals (eq 17-18, corrected, see theta_intervals.hpp) from the corridor and the margins.
    double corridor_width = 1.8;  // W_cor configured, in [m]: the intervals' width until one is measured
    // W_cor follows the width the camera measured over its last frames (measured_corridor_width.hpp: the median
    // of the two-boundary frames of the last PerceptionParams.width_memory_s, within ±50 % of corridor_width);
    // false: always corridor_width.
    bool measured_width = true;
    double margin_l = 0.15;       // hard camera-to-left-wall margin, in [m]
    double margin_r = 0.60;       // hard camera-to-right-wall margin, in [m]
    double margin_act = 0.30;     // activation band inside the hard margins, in [m]

    double lambda = 0.3;          // visual servoing gain λ of eq (12), in [1/s]
    double alpha = 0.7;           // force normalization α of eq (14), unitless in [0, 1]
    double f_max = 3.3;           // maximum force of the haptic device at nominal position, in [N]
    ForceSign force_sign = ForceSign::Correction;
    // Correction signs: F_max,i = f_max clamp(u_c,i / correction_band, -1, 1), band in [m/s] and [rad/s].
    double correction_band = 0.05;

    ControlMode mode = ControlMode::Assist;
    ControlLaw law = ControlLaw::Paper;
    // Reach law: h_i = max(h_i(s), h_i(s + T J_s u_op)), T = response_time, in [s]; λ_eff = λ (1 + gain_boost h_max).
    double response_time = 0.6;
    double gain_boost = 0.0;   // measured: 2.0 added corrective effort and no collision avoided (docs/simulator.md)
    double u_star = 0.4;          // forward speed of the autonomous mode, in [m/s]
    // Passive mode (eq 16): velocity per newton on the stick, u_f = passive_gain ⊙ (F + F*), in [(m/s)/N, (rad/s)/N].
    double passive_gain_u = 0.1;
    double passive_gain_omega = 0.2;

    // Throws wvs::Error naming the first bad field: non-finite values, h/l/fov/λ/f_max <= 0,
    // α outside [0, 1], unordered x_f intervals, or θ_m intervals that the width and margins cannot order.
    void validate() const;

    // Sets margin_l and margin_r (camera-to-wall distances) so that at the tolerated θ_m limits the chair's
    // side, not the camera, is wall_clearance from the wall: with the camera w to the left of the centre of
    // a chair chair_width wide, margin_l = max(0, chair_width/2 - w) + clearance and
    // margin_r = chair_width/2 + w + clearance, in [m]. The paper's 0.15/0.60 m were for its own chair.
    void set_margins_from_footprint(double chair_width_m, double wall_clearance_m);

    // The paper's experimental values (§6.1), corridor width 1.8 m.
    static ControlParams paper_defaults();

    std::string to_string() const;
};

const char* to_string(ForceSign s);
const char* to_string(ControlMode m);
ForceSign force_sign_from_string(const std::string& s);
ControlMode control_mode_from_string(const std::string& s);
const char* to_string(ControlLaw l);
ControlLaw control_law_from_string(const std::string& s);

}  // namespace wvs
