#include "wheelchair_vs/control/haptic_force.hpp"

namespace wvs {

Eigen::Vector2d haptic_force(const Eigen::Matrix2d& M, const Eigen::Vector2d& e, const Eigen::Vector2d& u_c,
                             double alpha, double f_max, ForceSign sign, double band) {
    const Eigen::Matrix2d S = Eigen::Vector2d(1.0, -1.0).asDiagonal();  // (u, ω-left) <-> force frame
    Eigen::Vector2d fmax_uw;  // F_max in (u, ω) coordinates
    if (sign == ForceSign::Paper) {
        // eq (15), written in the force frame, then mapped to (u, ω).
        const Eigen::Vector2d fmax_frame(e(0) > 0.0 ? f_max : -f_max, e(1) > 0.0 ? -f_max : f_max);
        fmax_uw = S * fmax_frame;
    } else {
        fmax_uw = (u_c / band).cwiseMax(-1.0).cwiseMin(1.0) * f_max;
    }
    return S * (alpha * M * fmax_uw);  // eq (14)
}

}  // namespace wvs
