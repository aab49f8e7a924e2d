#include "wheelchair_vs/features.hpp"

#include <cmath>

namespace wvs {

double line_rho_through(double x_f, double y_f, double theta) {
    return x_f * std::cos(theta) + y_f * std::sin(theta);  // eq (4)
}

MedianLine median_line(double x_f, double y_f, double theta_l, double theta_r) {
    const double theta_m = std::atan(0.5 * (std::tan(theta_l) + std::tan(theta_r)));  // eq (5)
    return {theta_m, line_rho_through(x_f, y_f, theta_m)};
}

void set_median_line(Features& s) {
    const MedianLine m = median_line(s.x_f, s.y_f, s.theta_l, s.theta_r);
    s.theta_m = m.theta_m;
    s.rho_m = m.rho_m;
}

}  // namespace wvs
