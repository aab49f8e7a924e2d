// Margins from the chair's footprint (paper-notes item 3): at the tolerated θ_m limits the chair's sides,
// not the camera, are wall_clearance from the walls.
#include <gtest/gtest.h>

#include <cmath>

#include "corridor_projection.hpp"
#include "wheelchair_vs/control/control_params.hpp"
#include "wheelchair_vs/control/theta_intervals.hpp"

using namespace wvs;

TEST(MarginsFromFootprint, ChairSideIsAtTheClearanceWhenThetaReachesEachLimit) {
    ControlParams p = ControlParams::paper_defaults();
    const double chair_w = 0.65, clearance = 0.05, W = 1.8;
    p.corridor_width = W;
    p.set_margins_from_footprint(chair_w, clearance);
    p.validate();
    const Interval iv = theta_intervals(W, p.mount.h, p.margin_l, p.margin_r, p.margin_act);
    const CameraMount& m = p.mount;
    // An aligned chair at lateral offset y (chair centre, left positive): find where the projected
    // median line has θ = θ_m⁺ and θ_m⁻ by bisection, then measure the chair's side clearances.
    auto theta_at = [&](double y) { return wvs_test::floor_line(wvs_test::Pose{0, y, 0}, m, 0.0).y(); };
    auto solve = [&](double target) {
        double lo = -W / 2, hi = W / 2;  // θ_m decreases as the chair moves left
        for (int k = 0; k < 80; ++k) {
            const double mid = 0.5 * (lo + hi);
            (theta_at(mid) > target ? lo : hi) = mid;
        }
        return 0.5 * (lo + hi);
    };
    const double y_right = solve(iv.max), y_left = solve(iv.min);
    EXPECT_NEAR((y_right - chair_w / 2) - (-W / 2), clearance, 1e-9) << "right side at θ_m⁺";
    EXPECT_NEAR(W / 2 - (y_left + chair_w / 2), clearance, 1e-9) << "left side at θ_m⁻";
    // The paper's margins on the same chair leave it touching the right wall at θ_m⁺.
    ControlParams paper = ControlParams::paper_defaults();
    const Interval ip = theta_intervals(W, paper.mount.h, paper.margin_l, paper.margin_r, paper.margin_act);
    EXPECT_LT((solve(ip.max) - chair_w / 2) - (-W / 2), 0.0);
}
