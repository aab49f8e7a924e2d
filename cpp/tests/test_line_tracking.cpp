// Line tracking (issue 13) on a rendered corridor sequence: the chair weaves down a 1.5 m corridor
// (heading ψ(t) = 0.25 sin(2π t / 4 s) rad, 0.6 m/s, 15 fps) seen through the simulator's barrel lens
// (k1 = -0.25, k2 = 0.07) with sensor noise and, turning faster than 0.3 rad/s, motion blur; the same
// trajectory as python/wheelchair_vs/corridor_sequence.py.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/perception/feature_extractor.hpp"
#include "wheelchair_vs/perception/line_tracker.hpp"
#include "wheelchair_vs/pipeline.hpp"
#include "wheelchair_vs/sim/corridor_renderer.hpp"
#include "wheelchair_vs/sim/ground_truth_features.hpp"

using namespace wvs;
using namespace wvs::sim;

namespace {

constexpr double kDeg = M_PI / 180.0;

CameraModel sim_camera() {
    CameraModel c = CameraModel::from_fov(640, 480, 85.0 * kDeg);
    c.dist = {-0.25, 0.07, 0.0, 0.0, 0.0};
    return c;
}

struct SeqFrame {
    double t;
    cv::Mat image;
    CorridorFeatures truth;
};

// `n` frames of the weaving chair; frames listed in `blank` are a uniform grey (a cut: no corridor).
std::vector<SeqFrame> render_sequence(int n, const std::vector<int>& blank = {}) {
    static const CameraModel cam = sim_camera();
    CorridorSpec spec;
    spec.width = 1.5;
    spec.length = 25.0;
    spec.seed = 5;
    const CorridorWorld world(spec);
    const CorridorRenderer renderer(cam);
    const CameraMount mount;
    const double fps = 15.0, dt = 1.0 / fps, speed = 0.6, amp = 0.25, w = 2.0 * M_PI / 4.0, exposure = 0.02;
    double x = 0.0, y = 0.1;
    std::vector<SeqFrame> out;
    for (int k = 0; k < n; ++k) {
        const double t = k * dt, yaw = amp * std::sin(w * t), omega = amp * w * std::cos(w * t);
        const CameraPose pose = camera_pose(ChairPose{x, y, yaw}, mount);
        std::vector<CameraPose> poses{pose};
        if (std::abs(omega) > 0.3)
            poses.insert(poses.begin(), camera_pose(ChairPose{x - speed * exposure * std::cos(yaw),
                                                              y - speed * exposure * std::sin(yaw),
                                                              yaw - omega * exposure},
                                                    mount));
        RenderSettings s;
        s.noise_seed = static_cast<std::uint32_t>(5 * 7919 + k);
        cv::Mat img = std::find(blank.begin(), blank.end(), k) != blank.end()
                          ? cv::Mat(cam.height, cam.width, CV_8UC1, cv::Scalar(128))
                          : renderer.render(world, poses, t, s);
        out.push_back({t, img, ground_truth_features(cam, pose, world)});
        const double mid = amp * std::sin(w * (t + 0.5 * dt));
        x += speed * std::cos(mid) * dt;
        y += speed * std::sin(mid) * dt;
    }
    return out;
}

const std::vector<SeqFrame>& sequence() {
    static const std::vector<SeqFrame> seq = render_sequence(45);
    return seq;
}

// Tracking is on by default (line_tracker.hpp); these tests set it, so that they do not follow the default.
FeatureParams tracking_on() {
    FeatureParams p;
    p.tracking.enabled = true;
    return p;
}

bool has_stage(const PipelineResult& r, const std::string& stage) {
    for (const auto& [k, v] : r.timings_ms)
        if (k == stage) return true;
    return false;
}

}  // namespace

TEST(LineTracking, FollowsTheBoundariesAndTheVanishingPointWithinToleranceOfGroundTruth) {
    // Tolerance: 1° on the boundaries' normal angles and on atan x_f (full detection on this sequence:
    // boundaries within 0.6°, VP within 0.7°).
    Pipeline pipe(sim_camera(), ControlParams::paper_defaults(), tracking_on());
    int tracked = 0;
    for (const auto& f : sequence()) {
        const PipelineResult r = pipe.perceive(f.image, f.t);
        ASSERT_TRUE(r.features.valid()) << "t = " << f.t;
        EXPECT_EQ(r.tracked, has_stage(r, "track") && !has_stage(r, "lsd")) << "t = " << f.t;
        if (!r.tracked) {
            EXPECT_TRUE(has_stage(r, "lsd"));
            continue;
        }
        ++tracked;
        EXPECT_EQ(r.track_loss, "none");
        EXPECT_NEAR(std::atan(r.features.x_f), std::atan(f.truth.x_f), 1.0 * kDeg) << "t = " << f.t;
        ASSERT_TRUE(r.features.valid_left && r.features.valid_right) << "t = " << f.t;
        EXPECT_NEAR(r.features.theta_l, f.truth.theta_l, 1.0 * kDeg) << "t = " << f.t;
        EXPECT_NEAR(r.features.theta_r, f.truth.theta_r, 1.0 * kDeg) << "t = " << f.t;
    }
    // Full detections: the first frame and one every revalidate_frames + 1 (10 tracked in a row).
    EXPECT_GE(tracked, 36) << "of " << sequence().size();
}

TEST(LineTracking, TrackingOffDetectsEveryFrame) {
    FeatureParams p;
    p.tracking.enabled = false;
    Pipeline pipe(sim_camera(), ControlParams::paper_defaults(), p);
    for (int k = 0; k < 4; ++k) {
        const PipelineResult r = pipe.perceive(sequence()[k].image, sequence()[k].t);
        EXPECT_FALSE(r.tracked);
        EXPECT_TRUE(has_stage(r, "lsd"));
        EXPECT_FALSE(has_stage(r, "track"));
    }
}

TEST(LineTracking, DeclaresLossOnAFrameWithNoCorridorAndRecoversByFullDetection) {
    const std::vector<SeqFrame> seq = render_sequence(12, {6});
    Pipeline pipe(sim_camera(), ControlParams::paper_defaults(), tracking_on());
    std::vector<PipelineResult> rs;
    for (const auto& f : seq) rs.push_back(pipe.perceive(f.image, f.t));
    ASSERT_TRUE(rs[5].tracked);
    // The cut: tracking tried, found no vanishing point in its strips (a measurement loss, not "not ready"),
    // the full detection found none either: no features, no motion.
    EXPECT_FALSE(rs[6].tracked);
    EXPECT_EQ(rs[6].track_loss, "vp_support");
    EXPECT_TRUE(has_stage(rs[6], "track"));
    EXPECT_TRUE(has_stage(rs[6], "lsd"));
    EXPECT_EQ(rs[6].status, PipelineStatus::NoVanishingPoint);
    // Back in view: nothing to track from, so a full detection; it follows a frame without features, so the
    // next frame is detected again (confirm_detection: `unconfirmed`), and tracking starts from that one.
    EXPECT_FALSE(rs[7].tracked);
    EXPECT_EQ(rs[7].track_loss, "not_ready");
    EXPECT_TRUE(rs[7].features.valid());
    EXPECT_NEAR(std::atan(rs[7].features.x_f), std::atan(seq[7].truth.x_f), 1.0 * kDeg);
    EXPECT_FALSE(rs[8].tracked);
    EXPECT_EQ(rs[8].track_loss, "unconfirmed");
    EXPECT_FALSE(has_stage(rs[8], "track"));
    EXPECT_TRUE(rs[9].tracked);
    EXPECT_TRUE(rs[10].tracked);
}

TEST(LineTracking, WithoutConfirmationTheFirstDetectionIsTrackedFrom) {
    FeatureParams p = tracking_on();
    p.tracking.confirm_detection = false;
    Pipeline pipe(sim_camera(), ControlParams::paper_defaults(), p);
    std::string pattern;
    for (int k = 0; k < 4; ++k) pattern += pipe.perceive(sequence()[k].image, sequence()[k].t).tracked ? 'T' : 'D';
    EXPECT_EQ(pattern, "DTTT");
}

TEST(LineTracking, ADetectionThatJumpsFromTheLastValidFrameIsNotTrackedFrom) {
    // confirm_detection: frame 0, then frame 0 mirrored left-right (the vanishing point moves to the other side
    // of the image centre, far beyond max_vp_jump_rad): tracking from frame 0 is lost (vp_jump), the mirrored
    // frame is fully detected, and as it does not continue frame 0 the next frame is detected again.
    Pipeline pipe(sim_camera(), ControlParams::paper_defaults(), tracking_on());
    const cv::Mat& a = sequence()[10].image;
    cv::Mat b;
    cv::flip(a, b, 1);
    ASSERT_TRUE(pipe.perceive(a, 0.0).features.valid());
    ASSERT_TRUE(pipe.perceive(a, 1.0 / 15).features.valid());  // continues frame 0: tracked from next
    const PipelineResult r2 = pipe.perceive(b, 2.0 / 15);
    ASSERT_FALSE(r2.tracked);
    ASSERT_TRUE(r2.features.valid_vp) << r2.track_loss;
    const PipelineResult r3 = pipe.perceive(b, 3.0 / 15);
    EXPECT_FALSE(r3.tracked);
    EXPECT_EQ(r3.track_loss, "unconfirmed");
    const PipelineResult r4 = pipe.perceive(b, 4.0 / 15);
    EXPECT_TRUE(r4.tracked) << r4.track_loss;
}

TEST(LineTracking, AnOccludedBoundaryIsLostAndFullyDetected) {
    // A person close in front of the left half of the frame (a dark rectangle over the left boundary): the
    // left band has no line any more, tracking declares the loss and the frame is fully detected.
    Pipeline pipe(sim_camera(), ControlParams::paper_defaults(), tracking_on());
    for (int k = 0; k < 4; ++k) ASSERT_TRUE(pipe.perceive(sequence()[k].image, sequence()[k].t).features.valid());
    cv::Mat occluded = sequence()[4].image.clone();
    const int u = static_cast<int>(sequence()[4].truth.vp_u) - 4, v = static_cast<int>(sequence()[4].truth.vp_v) + 4;
    occluded(cv::Rect(0, v, u, occluded.rows - v)).setTo(cv::Scalar(40));  // everything left of and below the VP
    const PipelineResult r = pipe.perceive(occluded, sequence()[4].t);
    EXPECT_FALSE(r.tracked);
    EXPECT_TRUE(r.track_loss == "boundary_lost" || r.track_loss == "boundary_support" ||
                r.track_loss == "boundary_jump" || r.track_loss == "vp_support")
        << r.track_loss;
    EXPECT_TRUE(has_stage(r, "lsd"));
    // The next clear frame is detected or tracked from whatever the full detection found, and the one after
    // is tracked again with both boundaries.
    pipe.perceive(sequence()[5].image, sequence()[5].t);
    pipe.perceive(sequence()[6].image, sequence()[6].t);
    const PipelineResult back = pipe.perceive(sequence()[7].image, sequence()[7].t);
    EXPECT_TRUE(back.features.valid_left && back.features.valid_right);
    EXPECT_NEAR(back.features.theta_l, sequence()[7].truth.theta_l, 1.0 * kDeg);
}

TEST(LineTracking, RevalidatesWithAFullDetectionAfterNTrackedFrames) {
    FeatureParams p = tracking_on();
    p.tracking.revalidate_frames = 3;
    Pipeline pipe(sim_camera(), ControlParams::paper_defaults(), p);
    std::string pattern;
    for (int k = 0; k < 9; ++k) pattern += pipe.perceive(sequence()[k].image, sequence()[k].t).tracked ? 'T' : 'D';
    EXPECT_EQ(pattern, "DDTTTDTTT");  // confirm_detection: the first detection is confirmed by the second
}

TEST(LineTracking, ParametersAreValidated) {
    LineTrackerParams p;
    p.band_px = 0.0;
    EXPECT_THROW(p.validate(), Error);
    p = LineTrackerParams{};
    p.revalidate_frames = 0;
    EXPECT_THROW(p.validate(), Error);
    FeatureParams f;
    f.tracking.max_vp_jump_rad = -1.0;
    EXPECT_THROW(f.validate(), Error);
}

TEST(LineTracking, AnUnchangedFrameIsTrackedToTheFullDetectionsOwnPoint) {
    // LineTracker::calibrate: the offset of the strips' point from the detection's is measured on the
    // detection's own frame, so the same frame again is tracked to the same point (before: the strips' own
    // point, 0.02-0.3° away on these frames and on real photographs).
    // Tracked from the first detection (confirm_detection off), whose filtered point is its measurement.
    FeatureParams p = tracking_on();
    p.tracking.confirm_detection = false;
    for (int k : {0, 10, 20}) {
        Pipeline pipe(sim_camera(), ControlParams::paper_defaults(), p);
        const PipelineResult a = pipe.perceive(sequence()[k].image, 0.0);
        const PipelineResult b = pipe.perceive(sequence()[k].image, 1.0 / 15.0);
        ASSERT_TRUE(a.features.valid() && b.features.valid()) << "frame " << k;
        ASSERT_FALSE(a.tracked);
        ASSERT_TRUE(b.tracked) << "frame " << k << ": " << b.track_loss;
        EXPECT_NEAR(b.features.x_f, a.features.x_f, 1e-9) << "frame " << k;
        EXPECT_NEAR(b.features.y_f, a.features.y_f, 1e-9) << "frame " << k;
        EXPECT_NEAR(b.features.theta_m, a.features.theta_m, 0.1 * kDeg) << "frame " << k;
    }
}

TEST(LineTracking, ABoundaryReplacedByAnotherLineHasNoRate) {
    // observe(): a line's rate is its angle change since the last frame, taken from the nearest previous line of
    // its kind within 3°. A full detection that picks another line for a boundary (10° away) gives it rate 0,
    // not the 10° jump, which the next prediction would add again.
    const CameraModel cam = sim_camera();
    FeatureParams fp;
    LineTracker tr(cam, fp.tracking, fp.lsd, fp.merger, fp.vertical_tolerance_rad, fp.vp, fp.boundary);
    CorridorFeatures f;
    f.valid_vp = f.valid_left = true;
    f.vp_u = 320.0;
    f.vp_v = 240.0;
    auto left_at = [&](double angle_deg) {
        Boundaries b;
        b.left.found = true;
        const double a = angle_deg * kDeg;
        b.left.segment = {320.0, 240.0, 320.0 + 300.0 * std::cos(a), 240.0 + 300.0 * std::sin(a)};
        return b;
    };
    const std::vector<LineSegment> none;
    tr.observe(f, none, none, {}, left_at(140.0), false);
    tr.observe(f, none, none, {}, left_at(141.0), false);
    ASSERT_EQ(tr.lines().size(), 1u);
    EXPECT_NEAR(tr.lines()[0].rate, 1.0 * kDeg, 1e-9);
    tr.observe(f, none, none, {}, left_at(151.0), false);
    EXPECT_NEAR(tr.lines()[0].angle, 151.0 * kDeg, 1e-9);
    EXPECT_EQ(tr.lines()[0].rate, 0.0);
}

TEST(LineTracking, ABoundaryTheStripsCannotFindOnTheDetectionFrameIsNotTrackedTheOtherIs) {
    // The detection frame's right boundary hidden from the strips (a wedge of ±8° about it painted with the
    // floor's mean grey, on the frame calibrate() and track() see): the right line stays a line of the
    // vanishing point, the left boundary is tracked. Before, the whole frame was untrackable (boundary_lost) and
    // every frame like it was a full detection.
    const CameraModel cam = CameraModel::from_fov(640, 480, 85.0 * kDeg);
    CorridorSpec spec;
    spec.width = 1.5;
    spec.length = 25.0;
    spec.seed = 5;
    const CorridorWorld world(spec);
    const cv::Mat img = CorridorRenderer(cam).render(world, {camera_pose(ChairPose{2.0, 0.1, 0.05}, CameraMount{})},
                                                     0.0, RenderSettings{});
    const FeatureParams p = tracking_on();
    FeatureExtractor fe(cam, p);
    FeatureDetails det;
    const CorridorFeatures f = fe.extract(img, nullptr, &det);
    ASSERT_TRUE(f.valid() && det.boundaries.left.found && det.boundaries.right.found);

    const auto& s = det.boundaries.right.segment;  // vanishing point -> image border
    const double a = std::atan2(s[3] - s[1], s[2] - s[0]), r = 2000.0;
    const cv::Point apex(cvRound(f.vp_u), cvRound(f.vp_v));
    const std::vector<cv::Point> wedge{
        apex, {cvRound(f.vp_u + r * std::cos(a - 8 * kDeg)), cvRound(f.vp_v + r * std::sin(a - 8 * kDeg))},
        {cvRound(f.vp_u + r * std::cos(a + 8 * kDeg)), cvRound(f.vp_v + r * std::sin(a + 8 * kDeg))}};
    cv::Mat mask(img.size(), CV_8UC1, cv::Scalar(0));
    cv::fillConvexPoly(mask, wedge, cv::Scalar(255));
    cv::Mat hidden = img.clone();
    hidden.setTo(cv::mean(img, mask), mask);

    // Observed twice: a detection that continues a valid frame (confirm_detection) is tracked from.
    LineTracker tr(cam, p.tracking, p.lsd, p.merger, p.vertical_tolerance_rad, p.vp, p.boundary);
    for (int k = 0; k < 2; ++k) tr.observe(f, det.segments, det.non_vertical, det.vp_inlier, det.boundaries, false);
    auto kinds = [&](TrackedLine::Kind k) {
        return std::count_if(tr.lines().begin(), tr.lines().end(), [k](const TrackedLine& l) { return l.kind == k; });
    };
    const auto others = kinds(TrackedLine::Kind::Other);
    ASSERT_EQ(kinds(TrackedLine::Kind::Right), 1);
    tr.calibrate(hidden, det.measurement.x, det.measurement.y);
    EXPECT_EQ(kinds(TrackedLine::Kind::Left), 1);
    EXPECT_EQ(kinds(TrackedLine::Kind::Right), 0);
    EXPECT_EQ(kinds(TrackedLine::Kind::Other), others + 1);  // the right line still votes for the point

    VanishingPointState st;
    st.valid = true;
    st.x = f.x_f;
    st.y = f.y_f;
    std::vector<LineSegment> segments, vertical, non_vertical;
    VanishingPointMeasurement m;
    Boundaries b;
    int raw = 0;
    ASSERT_TRUE(tr.track(hidden, st, p.vp.alpha_f, &segments, &vertical, &non_vertical, &m, &b, &raw))
        << to_string(tr.loss());
    EXPECT_TRUE(b.left.found);
    EXPECT_FALSE(b.right.found);
    EXPECT_NEAR(b.left.theta, det.boundaries.left.theta, 0.5 * kDeg);
    EXPECT_NEAR(std::atan(m.x), std::atan(f.x_f), 0.5 * kDeg);

    // With both boundaries hidden there is nothing to track: the next frame is detected, and says why.
    LineTracker none(cam, p.tracking, p.lsd, p.merger, p.vertical_tolerance_rad, p.vp, p.boundary);
    for (int k = 0; k < 2; ++k) none.observe(f, det.segments, det.non_vertical, det.vp_inlier, det.boundaries, false);
    cv::Mat blank = hidden.clone();
    const auto& sl = det.boundaries.left.segment;
    const double al = std::atan2(sl[3] - sl[1], sl[2] - sl[0]);
    const std::vector<cv::Point> wl{
        apex, {cvRound(f.vp_u + r * std::cos(al - 8 * kDeg)), cvRound(f.vp_v + r * std::sin(al - 8 * kDeg))},
        {cvRound(f.vp_u + r * std::cos(al + 8 * kDeg)), cvRound(f.vp_v + r * std::sin(al + 8 * kDeg))}};
    cv::Mat ml(img.size(), CV_8UC1, cv::Scalar(0));
    cv::fillConvexPoly(ml, wl, cv::Scalar(255));
    blank.setTo(cv::mean(img, ml), ml);
    none.calibrate(blank, det.measurement.x, det.measurement.y);
    EXPECT_FALSE(none.track(blank, st, p.vp.alpha_f, &segments, &vertical, &non_vertical, &m, &b, &raw));
    EXPECT_NE(none.loss(), TrackLoss::None);
    EXPECT_NE(none.loss(), TrackLoss::NotReady);
}
