#include "wheelchair_vs/control/feature_jacobian.hpp"

#include <cmath>
#include <visp3/visual_features/vpFeatureLine.h>
#include <visp3/visual_features/vpFeatureVanishingPoint.h>

#include "wheelchair_vs/control/robot_camera_geometry.hpp"

namespace wvs {

vpMatrix interaction_matrix(const Features& s, double h) {
    vpFeatureVanishingPoint vp;
    vp.buildFrom(s.x_f, s.y_f);
    vpFeatureLine median;
    median.buildFrom(s.rho_m, s.theta_m, 0.0, 1.0, 0.0, -h);  // floor plane y = h
    vpMatrix L(2, 6);
    const vpMatrix Lx = vp.interaction(vpFeatureVanishingPoint::selectX());
    const vpMatrix Lt = median.interaction(vpFeatureLine::selectTheta());
    for (unsigned j = 0; j < 6; ++j) {
        L[0][j] = Lx[0][j];
        L[1][j] = Lt[0][j];
    }
    return L;
}

Eigen::Matrix2d feature_jacobian(const Features& s, const CameraMount& mount) {
    const vpMatrix cWr(camera_W_robot(mount.w, mount.h, mount.l));
    const vpMatrix J = interaction_matrix(s, mount.h) * cWr * robot_J_robot();  // eq (7)
    Eigen::Matrix2d out;
    out << J[0][0], J[0][1], J[1][0], J[1][1];
    return out;
}

Eigen::Matrix2d feature_jacobian_closed_form(const Features& s, const CameraMount& mount) {
    const double w = mount.w, h = mount.h, l = mount.l;
    const double lt = std::cos(s.theta_m) / h;  // λ_θm
    Eigen::Matrix2d J;
    J << 0.0, 1.0 + s.x_f * s.x_f,
        -lt * s.rho_m, -lt * l * std::cos(s.theta_m) + lt * w * s.rho_m + s.rho_m * std::sin(s.theta_m);
    return J;
}

}  // namespace wvs
