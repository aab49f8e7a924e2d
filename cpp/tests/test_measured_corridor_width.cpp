// The corridor width measured by the camera: the perception's memory of it (corridor_width_memory.hpp), the
// law's W_cor from it (measured_corridor_width.hpp), the supervisor that applies it with the features it came
// with, and the physics that motivates it: with the measured width the θ_m limit is reached where the camera
// is margin_r from the real wall, whatever corridor_width says.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "perception_scene.hpp"
#include "wheelchair_vs/control/measured_corridor_width.hpp"
#include "wheelchair_vs/control/theta_intervals.hpp"
#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/perception/corridor_width_memory.hpp"
#include "wheelchair_vs/perception/feature_extractor.hpp"
#include "wheelchair_vs/pipeline.hpp"
#include "wheelchair_vs/safety/safety_supervisor.hpp"

using namespace wvs;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const CameraModel kCam = CameraModel::from_fov(640, 480, 85.0 * M_PI / 180.0);
}  // namespace

TEST(CorridorWidthMemory, MedianOfTheWindowNeedsMinFramesAndForgetsOldAndBackwardTime) {
    CorridorWidthMemory m;  // 3 s, 3 frames
    EXPECT_TRUE(std::isnan(m.width(0.0)));
    m.observe(0.0, 1.2);
    m.observe(0.1, 1.3);
    EXPECT_TRUE(std::isnan(m.width(0.1)));  // 2 < min_frames
    m.observe(0.2, 5.0);                     // one wrong frame does not move the median
    EXPECT_DOUBLE_EQ(m.width(0.2), 1.3);
    m.observe(0.3, 1.25);
    EXPECT_DOUBLE_EQ(m.width(0.3), 0.5 * (1.25 + 1.3));  // even count: the mean of the middle two
    EXPECT_EQ(m.frames(3.05), 3);            // the frame at t = 0 is older than 3 s at t = 3.05
    EXPECT_DOUBLE_EQ(m.width(3.05), 1.3);
    EXPECT_TRUE(std::isnan(m.width(3.25)));  // only the 1.25 m frame is left
    // Non-finite or non-positive widths and times are not remembered.
    m.observe(3.3, kNaN);
    m.observe(3.3, -1.0);
    m.observe(kNaN, 1.0);
    m.observe(3.3, std::numeric_limits<double>::infinity());
    EXPECT_EQ(m.frames(3.3), 1);
    EXPECT_TRUE(std::isnan(m.width(kNaN)));
    // Time going back is a new sequence.
    m.observe(0.0, 2.0);
    EXPECT_EQ(m.frames(0.0), 1);
    EXPECT_TRUE(std::isnan(m.width(-1.0)));
    // Off, and bad parameters named.
    CorridorWidthMemory off({0.0, 1});
    off.observe(0.0, 1.2);
    EXPECT_TRUE(std::isnan(off.width(0.0)));
    try {
        CorridorWidthMemory bad({-1.0, 3});
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("width_memory_s = -1"), std::string::npos) << e.what();
    }
    EXPECT_THROW(CorridorWidthMemory({3.0, 0}), Error);
}

TEST(MeasuredCorridorWidth, BoundedAroundTheConfiguredWidthAndAboveWhatTheChairFits) {
    ControlParams p;  // corridor_width 1.8, margins 0.15 + 0.60
    EXPECT_DOUBLE_EQ(law_corridor_width(p, 1.2), 1.2);
    EXPECT_DOUBLE_EQ(law_corridor_width(p, 2.5), 2.5);
    EXPECT_DOUBLE_EQ(law_corridor_width(p, 9.0), 1.8 * (1 + width_deviation_max));
    EXPECT_DOUBLE_EQ(law_corridor_width(p, 0.3), 1.8 * (1 - width_deviation_max));
    ControlParams wide = p;  // margins the chair needs beyond half the configured width
    wide.margin_r = 1.0;
    EXPECT_DOUBLE_EQ(law_corridor_width(wide, 0.3), 0.15 + 1.0 + min_free_travel_m);
    for (double bad : {kNaN, -1.0, 0.0, std::numeric_limits<double>::infinity()})
        EXPECT_DOUBLE_EQ(law_corridor_width(p, bad), 1.8) << bad;
    p.measured_width = false;
    EXPECT_DOUBLE_EQ(law_corridor_width(p, 1.2), 1.8);
    // Every bounded width builds ordered intervals (the controller accepts it).
    p.measured_width = true;
    for (double w = 0.01; w < 5.0; w += 0.01) EXPECT_NO_THROW(AssistanceController(p).set_corridor_width(law_corridor_width(p, w)));
}

TEST(MeasuredCorridorWidth, TheThetaLimitIsReachedAtTheMarginFromTheRealWallOnlyWithTheMeasuredWidth) {
    // θ_m of a camera aligned in a 1.2 m corridor at distance d_r from the right wall (eq 5, paper-notes item
    // 2: θ_m = atan((W_true - 2 d_r) / (2h))), against the tolerated limit θ_m⁺ of eq (17) at W.
    ControlParams p;
    p.set_margins_from_footprint(0.65, 0.05);  // margin_r = 0.325 + 0.32 + 0.05
    const double W_true = 1.2, h = p.mount.h;
    auto d_r_at_limit = [&](double W) {  // bisection on d_r: θ_m(d_r) = θ_m⁺(W)
        const double limit = theta_intervals(W, h, p.margin_l, p.margin_r, p.margin_act).max;
        double lo = 0.0, hi = W_true;
        for (int k = 0; k < 100; ++k) {
            const double mid = 0.5 * (lo + hi);
            (theta_m_at(W_true, h, mid) >= limit ? lo : hi) = mid;
        }
        return lo;
    };
    // Measured (the true width): the limit is where the camera is margin_r from the wall.
    p.corridor_width = 1.8;
    EXPECT_NEAR(d_r_at_limit(law_corridor_width(p, W_true)), p.margin_r, 1e-9);
    // Configured 1.8 m: (1.8 - 1.2) / 2 = 0.3 m later, i.e. with the chair's side already 0.25 m into the wall.
    EXPECT_NEAR(d_r_at_limit(1.8), p.margin_r - 0.3, 1e-9);
}

namespace {
struct Sup {
    ControlParams cp = [] {
        ControlParams c;
        c.corridor_width = 1.8;
        return c;
    }();
    SafetySupervisor sup{AssistanceController(cp), SafetyParams{}};
    double t = 0.0;
    SafetyOutput tick(double width_m, bool valid = true, double u_op = 0.0) {
        SafetyInput i;
        i.t = i.frame_t = i.joystick_t = t;
        t += 1.0 / 30.0;
        i.features_valid = valid;
        i.confidence = 1.0;
        i.s.x_f = 0.0;
        i.s.y_f = -0.05;
        i.s.theta_m = -0.38;
        i.s.rho_m = i.s.y_f * std::sin(i.s.theta_m);
        i.u_op = u_op;
        i.corridor_width_m = width_m;
        return sup.step(i);
    }
};
}  // namespace

TEST(MeasuredCorridorWidth, TheSupervisorsLawUsesTheWidthHeldWithTheFeaturesAndBoundsAnyValue) {
    Sup s;
    SafetyOutput o;
    for (int k = 0; k < 40; ++k) o = s.tick(1.2);  // neutral: arms, confirms the track (1 s)
    for (int k = 0; k < 5; ++k) o = s.tick(1.2, true, 0.3);
    ASSERT_TRUE(o.law_ran);
    EXPECT_NEAR(o.corridor_width_m, 1.2, 1e-12);
    EXPECT_NEAR(s.sup.controller().theta_interval().max,
                theta_intervals(1.2, s.cp.mount.h, s.cp.margin_l, s.cp.margin_r, s.cp.margin_act).max, 1e-12);
    EXPECT_DOUBLE_EQ(s.sup.configured_corridor_width(), 1.8);
    // Held features keep the width they came with.
    o = s.tick(kNaN, false, 0.3);
    EXPECT_NEAR(o.corridor_width_m, 1.2, 1e-12);
    // A good reading without a measured width: the configured one.
    o = s.tick(kNaN, true, 0.3);
    EXPECT_NEAR(o.corridor_width_m, 1.8, 1e-12);
    // Any value is bounded, the output finite.
    for (double w : {1e9, -3.0, std::numeric_limits<double>::infinity(), 0.0, 1e-9}) {
        o = s.tick(w, true, 0.3);
        EXPECT_TRUE(std::isfinite(o.corridor_width_m) && o.corridor_width_m >= s.cp.margin_l + s.cp.margin_r &&
                    o.corridor_width_m <= 1.8 * 1.5 + 1e-12)
            << w << " -> " << o.corridor_width_m;
        EXPECT_TRUE(std::isfinite(o.u) && std::isfinite(o.omega) && o.force.allFinite()) << w;
    }
    // Live tuning replaces the configured width and keeps the measured one in force.
    ControlParams c = s.cp;
    c.corridor_width = 2.0;
    s.sup.set_control_params(c);
    o = s.tick(1.3, true, 0.3);
    EXPECT_NEAR(o.corridor_width_m, 1.3, 1e-12);
    EXPECT_DOUBLE_EQ(s.sup.configured_corridor_width(), 2.0);
    // Off: always the configured one.
    c.measured_width = false;
    s.sup.set_control_params(c);
    o = s.tick(1.3, true, 0.3);
    EXPECT_NEAR(o.corridor_width_m, 2.0, 1e-12);
}

TEST(MeasuredCorridorWidth, AHiddenBoundaryIsInferredFromTheWidthTheLastFramesMeasured) {
    // A 1.4 m corridor; the chair configured for 1.8 m (the width check accepts 1.4). Frames with both
    // boundaries, then the camera turned 43° to the left wall: only the left boundary is visible (as in
    // test_perception_boundary.cpp) and the right one is inferred.
    wvs_test::Scene aligned;
    aligned.d_left = 0.5;
    aligned.d_right = 0.9;
    wvs_test::Scene turned = aligned;
    turned.yaw = -0.75;
    const double tl = std::tan(wvs_test::exact_theta(turned, -turned.d_left));
    const double tr = std::tan(wvs_test::exact_theta(turned, turned.d_right));
    const double theta_m_true = std::atan(0.5 * (tl + tr));  // eq (5) with the real right boundary
    FeatureParams p;
    p.camera_height = aligned.h;
    p.corridor_width = 1.8;
    p.tracking.enabled = false;
    const cv::Mat a = wvs_test::render(kCam, aligned), b = wvs_test::render(kCam, turned);
    // Two extractors see the same frames: one with the memory, one without.
    FeatureParams off = p;
    off.width_memory.window_s = 0.0;
    FeatureExtractor with(kCam, p), without(kCam, off);
    CorridorFeatures fa, fb, ga, gb;
    for (int k = 0; k < 4; ++k) {
        fa = with.extract(a, nullptr, nullptr, nullptr, 0.1 * k);
        ga = without.extract(a, nullptr, nullptr, nullptr, 0.1 * k);
    }
    ASSERT_TRUE(fa.valid() && fa.valid_left && fa.valid_right);
    EXPECT_NEAR(fa.width_m, 1.4, 0.05);
    EXPECT_NEAR(fa.recent_width_m, fa.width_m, 0.02);
    EXPECT_TRUE(std::isnan(ga.recent_width_m));
    for (int k = 4; k < 12; ++k) {  // the turned frames, until the vanishing point's filter follows the turn
        fb = with.extract(b, nullptr, nullptr, nullptr, 0.1 * k);
        gb = without.extract(b, nullptr, nullptr, nullptr, 0.1 * k);
    }
    ASSERT_TRUE(fb.valid() && fb.valid_left && !fb.valid_right) << fb.check_reason;
    ASSERT_TRUE(gb.valid() && gb.valid_left && !gb.valid_right) << gb.check_reason;
    EXPECT_TRUE(fb.theta_m_from_width && fb.inferred_width_measured);
    EXPECT_NEAR(fb.inferred_width_m, 1.4, 0.05);
    EXPECT_NEAR(fb.theta_m, theta_m_true, 0.015);
    // Without the memory the configured 1.8 m puts the inferred wall 0.4 m too far: θ_m is off.
    EXPECT_FALSE(gb.inferred_width_measured);
    EXPECT_DOUBLE_EQ(gb.inferred_width_m, 1.8);
    EXPECT_GT(std::abs(gb.theta_m - theta_m_true), 0.05);
    // Past the window the configured width is used again.
    for (int k = 0; k < 3; ++k) fb = with.extract(b, nullptr, nullptr, nullptr, 4.0 + 0.1 * k);
    EXPECT_FALSE(fb.inferred_width_measured);
    EXPECT_DOUBLE_EQ(fb.inferred_width_m, 1.8);
}

TEST(MeasuredCorridorWidth, PipelineStepUsesItAndOneSwitchTurnsBothUsesOff) {
    // The raw law (Pipeline.step, offline) on a rendered 1.4 m corridor with 1.8 m configured.
    wvs_test::Scene s;
    s.d_left = 0.5;
    s.d_right = 0.9;
    const cv::Mat frame = wvs_test::render(kCam, s);
    ControlParams cp;
    cp.corridor_width = 1.8;
    Pipeline on(kCam, cp);
    PipelineResult r;
    for (int k = 0; k < 4; ++k) r = on.step(frame, 0.1 * k, 0.3, 0.0);
    ASSERT_EQ(r.status, PipelineStatus::Ok) << r.message;
    EXPECT_NEAR(r.features.recent_width_m, 1.4, 0.05);
    EXPECT_NEAR(on.controller().params().corridor_width, r.features.recent_width_m, 0.005);
    // measured_width false: the law keeps 1.8 m and the perception remembers nothing (a hidden boundary would be
    // inferred from 1.8 m too, the width the limits use).
    cp.measured_width = false;
    Pipeline off(kCam, cp);
    for (int k = 0; k < 4; ++k) r = off.step(frame, 0.1 * k, 0.3, 0.0);
    ASSERT_EQ(r.status, PipelineStatus::Ok) << r.message;
    EXPECT_TRUE(std::isnan(r.features.recent_width_m));
    EXPECT_DOUBLE_EQ(off.controller().params().corridor_width, 1.8);
}
