// J_s = L_s cWr rJr (eq 7) against the closed form (eq 8) and against finite differences of a
// reprojected corridor.
#include <gtest/gtest.h>

#include <random>

#include "corridor_projection.hpp"
#include "wheelchair_vs/control/feature_jacobian.hpp"
#include "wheelchair_vs/control/robot_camera_geometry.hpp"
#include "wheelchair_vs/features.hpp"

using namespace wvs;
using wvs_test::Pose;

TEST(RobotCameraGeometry, CameraTwistOfRobotMotionIsClosedForm) {
    const double w = 0.32, h = 0.8, l = 0.4, u = 0.7, om = -0.3;
    vpColVector ur(2);
    ur[0] = u;
    ur[1] = om;
    const vpColVector v = vpMatrix(camera_W_robot(w, h, l)) * robot_J_robot() * ur;
    const double expected[6] = {-l * om, 0.0, u - w * om, 0.0, -om, 0.0};
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(v[i], expected[i], 1e-15) << "component " << i;
}

TEST(FeatureJacobian, ViSPProductEqualsEquation8OverRandomInputs) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    for (int k = 0; k < 1000; ++k) {
        const double x_f = U(rng), y_f = 0.3 * U(rng), theta_m = 1.2 * U(rng), rho_m = 0.5 * U(rng);
        const Features s = wvs_test::law_features(x_f, y_f, theta_m, rho_m);
        const double w = 0.5 * U(rng), h = 0.5 + 0.5 * (U(rng) + 1.0), l = U(rng);
        const Eigen::Matrix2d a = feature_jacobian(s, CameraMount{h, w, l});
        const Eigen::Matrix2d b = feature_jacobian_closed_form(s, CameraMount{h, w, l});
        ASSERT_LT((a - b).cwiseAbs().maxCoeff(), 1e-12) << "sample " << k;
    }
}

TEST(FeatureJacobian, MatchesFiniteDifferenceOfReprojectedCorridor) {
    const CameraMount m{0.8, 0.32, 0.4};
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    const double dt = 1e-6;
    for (int k = 0; k < 200; ++k) {
        const Pose p{0.0, 0.4 * U(rng), 0.5 * U(rng)};
        const double Ym = 0.3 * U(rng);  // median line of the corridor, world y
        const double u = U(rng), om = U(rng);
        auto features = [&](const Pose& q) {
            const Eigen::Vector2d vp = wvs_test::vanishing_point(q);
            const Eigen::Vector2d line = wvs_test::floor_line(q, m, Ym);
            return Eigen::Vector4d(vp.x(), vp.y(), line.y(), line.x());  // x_f, y_f, theta, rho
        };
        auto moved = [&](double sgn) {
            const double e = sgn * dt;
            return Pose{p.x + u * std::cos(p.psi) * e, p.y + u * std::sin(p.psi) * e, p.psi + om * e};
        };
        const Eigen::Vector4d s0 = features(p);
        const Eigen::Vector4d ds = (features(moved(+1)) - features(moved(-1))) / (2 * dt);
        const Eigen::Matrix2d J = feature_jacobian(wvs_test::law_features(s0(0), s0(1), s0(2), s0(3)), m);
        const Eigen::Vector2d pred = J * Eigen::Vector2d(u, om);
        EXPECT_NEAR(ds(0), pred(0), 1e-5) << "x_f, sample " << k;
        EXPECT_NEAR(ds(2), pred(1), 1e-5) << "theta_m, sample " << k;
    }
}

TEST(MedianLine, Equation5HoldsForAnyHeadingAndOffset) {
    const CameraMount m{0.8, 0.32, 0.4};
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    for (int k = 0; k < 200; ++k) {
        const Pose p{0.0, 0.3 * U(rng), 0.6 * U(rng)};
        const double W = 1.5, yl = W / 2, yr = -W / 2;
        const double tl = wvs_test::floor_line(p, m, yl).y(), tr = wvs_test::floor_line(p, m, yr).y();
        const Eigen::Vector2d med = wvs_test::floor_line(p, m, 0.0);
        const Eigen::Vector2d vp = wvs_test::vanishing_point(p);
        const MedianLine ml = median_line(vp.x(), vp.y(), tl, tr);  // the one implementation of eq (4)-(5)
        EXPECT_NEAR(ml.theta_m, med.y(), 1e-9);                      // eq (5)
        EXPECT_NEAR(ml.rho_m, med.x(), 1e-9);                        // eq (4)
        // width = h (tan θ_l - tan θ_r) cos ψ, cos ψ = 1 / sqrt(1 + x_f²) (paper-notes item 2, with heading)
        EXPECT_NEAR(m.h * (std::tan(tl) - std::tan(tr)) / std::sqrt(1 + vp.x() * vp.x()), W, 1e-9);
    }
}
