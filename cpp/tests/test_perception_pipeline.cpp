#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "perception_scene.hpp"
#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/pipeline.hpp"
#include "wheelchair_vs/perception/rectifier.hpp"

namespace {

const wvs::CameraModel kCam = wvs::CameraModel::from_fov(640, 480, 85.0 * M_PI / 180.0);

double timing(const wvs::PipelineResult& r, const std::string& stage) {
    for (const auto& [k, v] : r.timings_ms)
        if (k == stage) return v;
    return -1.0;
}

}  // namespace

TEST(Pipeline, ALostFrameCommandsNoMotion) {
    wvs::Pipeline pipe(kCam, wvs::ControlParams::paper_defaults());
    const cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(90));
    const auto r = pipe.step(blank, 0.0, 0.6, 0.2);
    EXPECT_EQ(r.status, wvs::PipelineStatus::NoVanishingPoint);
    EXPECT_EQ(r.control.u, 0.0);
    EXPECT_EQ(r.control.omega, 0.0);
    EXPECT_EQ(r.control.force.norm(), 0.0);
    EXPECT_FALSE(r.message.empty());
}

TEST(Pipeline, ACorridorFrameRunsTheControllerAndTimesEveryStage) {
    wvs_test::Scene s;
    s.d_left = 0.5;  // camera on the left handle, near the left wall
    s.d_right = 1.3;
    cv::Mat gray = wvs_test::render(kCam, s), bgr;
    cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
    wvs::Pipeline pipe(kCam, wvs::ControlParams::paper_defaults());
    const auto r = pipe.step(bgr, 0.0, 0.5, 0.0);
    ASSERT_EQ(r.status, wvs::PipelineStatus::Ok) << r.message;
    EXPECT_TRUE(r.features.valid());
    EXPECT_TRUE(std::isfinite(r.control.u));
    EXPECT_GT(r.control.u, 0.0);  // the user's forward command passes
    for (const char* stage : {"rectify", "lsd", "merge", "vanishing_point", "boundaries", "control", "total"})
        EXPECT_GE(timing(r, stage), 0.0) << stage;
    const cv::Mat ov = pipe.overlay(bgr, r);
    EXPECT_EQ(ov.type(), CV_8UC3);
    EXPECT_GT(cv::norm(ov, bgr, cv::NORM_L1), 0.0);  // something was drawn
}

TEST(Pipeline, RejectsAnImageOfTheWrongSizeOrType) {
    wvs::Pipeline pipe(kCam, wvs::ControlParams::paper_defaults());
    EXPECT_THROW(pipe.step(cv::Mat(240, 320, CV_8UC1, cv::Scalar(0)), 0, 0, 0), wvs::Error);
    EXPECT_THROW(pipe.step(cv::Mat(480, 640, CV_16UC1, cv::Scalar(0)), 0, 0, 0), wvs::Error);
    EXPECT_THROW(pipe.step(cv::Mat(), 0, 0, 0), wvs::Error);
    EXPECT_THROW(pipe.step(cv::Mat(480, 640, CV_8UC1, cv::Scalar(0)), NAN, 0, 0), wvs::Error);
}

TEST(Rectifier, MapsPointsBothWaysWithDistortion) {
    wvs::CameraModel c = kCam;
    c.dist = {-0.28, 0.09, 0.001, -0.0005, -0.01};
    wvs::Rectifier r(c);
    EXPECT_FALSE(r.is_identity());
    for (const cv::Point2d p : {cv::Point2d(20, 30), cv::Point2d(320, 240), cv::Point2d(600, 450)}) {
        const cv::Point2d q = r.to_input(r.to_rectified(p));
        EXPECT_NEAR(q.x, p.x, 1e-3);
        EXPECT_NEAR(q.y, p.y, 1e-3);
    }
    // a blob drawn at to_input(p) in the input image is at p after remap
    cv::Mat in(480, 640, CV_8UC1, cv::Scalar(0)), out;
    const cv::Point2d a = r.to_input({100, 100}), b = r.to_input({100, 100});
    cv::circle(in, a, 3, cv::Scalar(255), cv::FILLED);
    r.rectify(in, out);
    const cv::Moments mo = cv::moments(out);
    ASSERT_GT(mo.m00, 0.0);
    EXPECT_NEAR(mo.m10 / mo.m00, 100, 1.0);  // the blob (drawn at a rounded pixel) lands at p
    EXPECT_NEAR(mo.m01 / mo.m00, 100, 1.0);
    (void)b;
}

TEST(Rectifier, WithoutDistortionSharesThePixels) {
    wvs::Rectifier r(kCam);
    EXPECT_TRUE(r.is_identity());
    cv::Mat in(480, 640, CV_8UC1, cv::Scalar(7)), out;
    r.rectify(in, out);
    EXPECT_EQ(out.data, in.data);
}

TEST(Rectifier, RectifiesAndDownscalesInOneRemap) {
    wvs::CameraModel c = kCam;
    c.dist = {-0.25, 0.07, 0.0, 0.0, 0.0};
    wvs::Rectifier r(c);
    r.prepare_downscaled({320, 240});
    cv::Mat in(480, 640, CV_8UC1, cv::Scalar(0)), out;
    const cv::Point2d p(150, 360);  // rectified full-size pixel
    cv::circle(in, r.to_input(p), 4, cv::Scalar(255), cv::FILLED);
    r.rectify_downscaled(in, out);
    ASSERT_EQ(out.size(), cv::Size(320, 240));
    const cv::Moments mo = cv::moments(out);
    ASSERT_GT(mo.m00, 0.0);
    EXPECT_NEAR(mo.m10 / mo.m00, (p.x + 0.5) * 0.5 - 0.5, 0.75);
    EXPECT_NEAR(mo.m01 / mo.m00, (p.y + 0.5) * 0.5 - 0.5, 0.75);
}

TEST(Rectifier, WithoutDistortionDownscalingIsAnAreaResize) {
    wvs::Rectifier r(kCam);
    r.prepare_downscaled({320, 240});
    cv::Mat in(480, 640, CV_8UC1), out, expected;
    cv::randu(in, 0, 255);
    r.rectify_downscaled(in, out);
    cv::resize(in, expected, {320, 240}, 0, 0, cv::INTER_AREA);
    EXPECT_EQ(cv::norm(out, expected, cv::NORM_INF), 0.0);
}

TEST(CameraModel, ResizedCameraSeesAPointWhereTheResizedImageShowsIt) {
    // Independent check: a 3-D point projected by OpenCV through both cameras (with distortion) lands at
    // pixels related by cv::resize's centre convention, u' + 1/2 = (u + 1/2) s.
    wvs::CameraModel c = wvs::CameraModel::from_fov(1280, 960, 85.0 * M_PI / 180.0);
    c.cx = 641.3;
    c.cy = 470.8;
    c.dist = {-0.25, 0.07, 0.001, -0.0005, 0.0};
    const wvs::CameraModel s = c.resized(640, 480);
    EXPECT_EQ(s.width, 640);
    EXPECT_EQ(s.height, 480);
    EXPECT_EQ(s.dist, c.dist);
    auto project = [](const wvs::CameraModel& m, const cv::Point3d& X) {
        const cv::Mat K = (cv::Mat_<double>(3, 3) << m.fx, 0, m.cx, 0, m.fy, m.cy, 0, 0, 1);
        std::vector<cv::Point2d> out;
        cv::projectPoints(std::vector<cv::Point3d>{X}, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K,
                          std::vector<double>(m.dist.begin(), m.dist.end()), out);
        return out[0];
    };
    for (const cv::Point3d X : {cv::Point3d(0.3, -0.2, 2.0), cv::Point3d(-1.1, 0.6, 1.5), cv::Point3d(0, 0, 1)}) {
        const cv::Point2d p = project(c, X), q = project(s, X);
        EXPECT_NEAR(q.x + 0.5, (p.x + 0.5) * 0.5, 1e-9);
        EXPECT_NEAR(q.y + 0.5, (p.y + 0.5) * 0.5, 1e-9);
    }
    EXPECT_THROW(c.resized(0, 480), wvs::Error);
}

TEST(Pipeline, AFrameWiderThanTheWorkingWidthIsPerceivedAtItAndAnswersInItsOwnPixels) {
    // The same corridor ray-cast at 640x480 and at 1280x960 (the 1280 camera is the 640 one resized): both
    // give the exact features, the pixel outputs are the 1280 camera's, and the working camera is 640 wide.
    wvs_test::Scene s;
    s.d_left = 0.5;
    s.d_right = 1.3;
    const wvs::CameraModel big = kCam.resized(1280, 960);
    wvs::Pipeline p_small(kCam, wvs::ControlParams::paper_defaults());
    wvs::Pipeline p_large(big, wvs::ControlParams::paper_defaults());
    EXPECT_EQ(p_large.working_camera().width, 640);
    EXPECT_EQ(p_large.working_camera().height, 480);
    EXPECT_EQ(p_large.camera().width, 1280);
    const cv::Mat large = wvs_test::render(big, s);
    const auto a = p_small.perceive(wvs_test::render(kCam, s), 0.0), b = p_large.perceive(large, 0.0);
    ASSERT_EQ(a.status, wvs::PipelineStatus::Ok) << a.message;
    ASSERT_EQ(b.status, wvs::PipelineStatus::Ok) << b.message;
    const Eigen::Vector2d vp = wvs_test::exact_vp(s);
    EXPECT_NEAR(b.features.x_f, vp.x(), 3e-3);
    EXPECT_NEAR(b.features.x_f, a.features.x_f, 3e-3);
    EXPECT_NEAR(b.features.theta_l, wvs_test::exact_theta(s, -s.d_left), 0.01);
    EXPECT_NEAR(b.features.theta_r, wvs_test::exact_theta(s, s.d_right), 0.01);
    EXPECT_NEAR(b.features.vp_u, big.u_of_x(vp.x()), 2.0);  // in the 1280 image's pixels
    EXPECT_NEAR(b.features.vp_v, big.v_of_y(vp.y()), 2.0);
    // the boundary segment ends at the 1280 image's border
    EXPECT_GT(std::max(b.features.left_boundary[3], b.features.right_boundary[3]), 900.0);
    const cv::Mat ov = p_large.overlay(large, b);
    EXPECT_EQ(ov.cols, 1280);
    EXPECT_EQ(ov.rows, 960);
    // working_width 0: the frame at its own size; out of range: refused, naming the value
    wvs::FeatureParams own;
    own.working_width = 0;
    wvs::Pipeline p_own(big, wvs::ControlParams::paper_defaults(), own);
    EXPECT_EQ(p_own.working_camera().width, 1280);
    own.working_width = 100;
    try {
        wvs::Pipeline bad(big, wvs::ControlParams::paper_defaults(), own);
        FAIL() << "working_width 100 accepted";
    } catch (const wvs::Error& e) {
        EXPECT_NE(std::string(e.what()).find("working_width = 100"), std::string::npos) << e.what();
    }
}
