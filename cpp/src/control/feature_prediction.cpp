#include "wheelchair_vs/control/feature_prediction.hpp"

#include <cmath>

#include "wheelchair_vs/control/feature_jacobian.hpp"

namespace wvs {

bool predict_features(Features& s, double u, double omega, double dt, const CameraMount& mount) {
    const Eigen::Vector2d sdot = feature_jacobian_closed_form(s, mount) * Eigen::Vector2d(u, omega);
    const double x_f = s.x_f + sdot(0) * dt, theta_m = s.theta_m + sdot(1) * dt;  // eq (7)-(8)
    const double rho_m = line_rho_through(x_f, s.y_f, theta_m);                    // eq (4)
    if (!std::isfinite(x_f) || !std::isfinite(theta_m) || !std::isfinite(rho_m)) return false;
    s.x_f = x_f;
    s.theta_m = theta_m;
    s.rho_m = rho_m;
    return true;
}

}  // namespace wvs
