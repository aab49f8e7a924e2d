// The visual feature vector s of one frame (paper §4), the one type that perception measures, the simulator
// computes exactly, the control law (eq 7-16) takes and the safety supervisor holds.
//
// Line convention everywhere: x cos θ + y sin θ = ρ in normalized image coordinates (x right, y down). A floor
// line at lateral offset X from the camera (X > 0 to the right) seen with the camera aligned has
// tan θ = -X / h (paper-notes item 2); with the camera turned by ψ, tan θ = -X / (h cos ψ).
#pragma once
#include <limits>

namespace wvs {

struct Features {
    static constexpr double nan = std::numeric_limits<double>::quiet_NaN();

    // NaN until measured (or set): a forgotten field is caught as non-finite by the law and the supervisor,
    // never read as a plausible zero (x_f = 0, θ_m = 0 would look like a chair aligned in the corridor).
    double x_f = nan;      // vanishing point abscissa, normalized (unitless), §4.1
    double y_f = nan;      // vanishing point ordinate, normalized (unitless), §4.1
    double theta_l = nan;  // normal angle of the left wall/floor boundary, in [rad], §4.2
    double theta_r = nan;  // normal angle of the right wall/floor boundary, in [rad], §4.2
    double theta_m = nan;  // normal angle of the median line, eq (5), in [rad]
    double rho_m = nan;    // distance of the median line, eq (4), normalized
};

// The median line of the corridor (the floor's centre line), eq (4)-(5).
struct MedianLine {
    double theta_m;  // in [rad]
    double rho_m;    // normalized
};

// Eq (5) then eq (4): θ_m = atan((tan θ_l + tan θ_r) / 2), the line through the vanishing point (x_f, y_f)
// halfway between the two boundaries (tan θ is linear in the lateral offset, see above), and
// ρ_m = x_f cos θ_m + y_f sin θ_m. Angles in [rad], the point normalized. The one implementation:
// perception, the simulator's ground truth and the supervisor's prediction all call it.
MedianLine median_line(double x_f, double y_f, double theta_l, double theta_r);

// Eq (4) alone: ρ of the line of normal angle θ [rad] through the vanishing point (x_f, y_f), normalized.
double line_rho_through(double x_f, double y_f, double theta);

// Sets s.theta_m and s.rho_m from s.theta_l, s.theta_r, s.x_f and s.y_f (median_line).
void set_median_line(Features& s);

}  // namespace wvs
