// The camera model's distortion (camera_model.hpp): OpenCV's 5-coefficient model and its 8-coefficient
// rational model (ROS rational_polynomial), checked against OpenCV's own projection, through the rectifier,
// and end to end on a corridor rendered through a rational wide-angle lens.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "wheelchair_vs/camera_model.hpp"
#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/perception/rectifier.hpp"
#include "wheelchair_vs/pipeline.hpp"
#include "wheelchair_vs/sim/corridor_renderer.hpp"
#include "wheelchair_vs/sim/ground_truth_features.hpp"

using namespace wvs;

namespace {

constexpr double kDeg = M_PI / 180.0;

// A wide-angle lens calibrated with OpenCV's rational model (CALIB_RATIONAL_MODEL): barrel distortion of
// 18 % in the corners of a 640x480 image at 85° horizontal field of view; its numerator alone (the
// 5-coefficient reading of the same numbers) would be a 40 % pincushion.
CameraModel rational_camera() {
    CameraModel c = CameraModel::from_fov(640, 480, 85.0 * kDeg);
    c.cx = 322.4;
    c.cy = 237.1;
    c.dist = {0.8, -0.05, 0.0004, -0.0003, 0.0, 1.1, 0.1, 0.0};
    return c;
}

// A fisheye lens (OpenCV's fisheye model, ROS equidistant): 122° across the 640 px image, seen by the
// perception through the pinhole of the same K (94° across).
CameraModel fisheye_camera() {
    CameraModel c = CameraModel::from_fov(640, 480, 90.0 * kDeg);
    c.fx = c.fy = 300.0;
    c.cx = 318.7;
    c.cy = 241.9;
    c.fisheye = true;
    c.dist = {0.02, -0.01, 0.003, -0.0005, 0, 0, 0, 0};
    return c;
}

// OpenCV's projection of the normalized point (x, y, 1) through `c`, with the coefficients OpenCV takes
// (cv::fisheye::projectPoints for the fisheye model).
cv::Point2d opencv_pixel(const CameraModel& c, double x, double y) {
    const cv::Mat K = (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
    const std::vector<double> D(c.dist.begin(), c.dist.begin() + c.distortion_count());
    std::vector<cv::Point2d> out;
    if (c.fisheye) {
        std::vector<cv::Point3d> X{{x, y, 1.0}};
        cv::fisheye::projectPoints(X, out, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D);
    } else {
        cv::projectPoints(std::vector<cv::Point3d>{{x, y, 1.0}}, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, out);
    }
    return out[0];
}

}  // namespace

TEST(CameraModel, DistortIsOpenCvsProjectionForFiveAndEightCoefficients) {
    CameraModel five = CameraModel::from_fov(640, 480, 85.0 * kDeg);
    five.dist = {-0.28, 0.09, 0.001, -0.0005, -0.01};
    const CameraModel eight = rational_camera();
    const CameraModel fish = fisheye_camera();
    EXPECT_FALSE(fish.is_rational());
    EXPECT_EQ(fish.distortion_count(), 4);
    CameraModel plain_fisheye = fish;  // an equidistant projection even without coefficients
    plain_fisheye.dist = {};
    EXPECT_TRUE(plain_fisheye.has_distortion());
    EXPECT_FALSE(five.is_rational());
    EXPECT_EQ(five.distortion_count(), 5);
    EXPECT_TRUE(eight.is_rational());
    EXPECT_EQ(eight.distortion_count(), 8);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    for (const CameraModel& c : {five, eight, fish, plain_fisheye}) {
        for (int i = 0; i < 200; ++i) {
            const double x = 0.95 * U(rng), y = 0.7 * U(rng);  // out to the image corners
            double xd, yd;
            c.distort(x, y, &xd, &yd);
            const cv::Point2d p = opencv_pixel(c, x, y);
            EXPECT_NEAR(c.u_of_x(xd), p.x, 1e-9) << c.to_string() << " x = " << x << " y = " << y;
            EXPECT_NEAR(c.v_of_y(yd), p.y, 1e-9) << c.to_string() << " x = " << x << " y = " << y;
        }
    }
    EXPECT_NE(eight.to_string().find("0.1, 0]"), std::string::npos) << eight.to_string();  // all 8 printed
    CameraModel wrong_fish = fish;
    wrong_fish.dist[4] = 0.1;  // a fisheye has k1-k4 only
    EXPECT_THROW(wrong_fish.validate(), Error);
    EXPECT_NE(fish.to_string().find("fisheye"), std::string::npos);
    CameraModel bad = eight;
    bad.dist[6] = NAN;
    try {
        bad.validate();
        FAIL() << "a non-finite k5 was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("camera k5"), std::string::npos) << e.what();
    }
}

class LensModels : public ::testing::TestWithParam<bool> {};  // false: rational, true: fisheye

TEST_P(LensModels, TheRectifierMapsPointsBothWaysAsOpenCvProjectsThem) {
    const CameraModel c = GetParam() ? fisheye_camera() : rational_camera();
    Rectifier r(c);
    ASSERT_FALSE(r.is_identity());
    for (const cv::Point2d p : {cv::Point2d(15, 20), cv::Point2d(320, 240), cv::Point2d(610, 455)}) {
        const cv::Point2d in = r.to_input(p);
        const cv::Point2d cv_in = opencv_pixel(c, c.x_of_u(p.x), c.y_of_v(p.y));
        EXPECT_NEAR(in.x, cv_in.x, 1e-9);
        EXPECT_NEAR(in.y, cv_in.y, 1e-9);
        const cv::Point2d back = r.to_rectified(in);
        EXPECT_NEAR(back.x, p.x, 1e-3);
        EXPECT_NEAR(back.y, p.y, 1e-3);
    }
    // A blob drawn where the lens shows a rectified pixel is at that pixel after the remap.
    cv::Mat in(480, 640, CV_8UC1, cv::Scalar(0)), out;
    const cv::Point2d p(90, 400);
    cv::circle(in, r.to_input(p), 3, cv::Scalar(255), cv::FILLED);
    r.rectify(in, out);
    const cv::Moments mo = cv::moments(out);
    ASSERT_GT(mo.m00, 0.0);
    EXPECT_NEAR(mo.m10 / mo.m00, p.x, 1.0);
    EXPECT_NEAR(mo.m01 / mo.m00, p.y, 1.0);
}

TEST_P(LensModels, ACorridorSeenThroughTheLensGivesTheGroundTruthFeatures) {
    // The renderer looks through the lens with cv::undistortPoints (cv::fisheye's for the fisheye), the ground
    // truth with CameraModel::distort (checked against OpenCV's projection above), the pipeline rectifies with
    // both.
    const CameraModel cam = GetParam() ? fisheye_camera() : rational_camera();
    sim::CorridorSpec spec;
    spec.width = 1.8;
    spec.length = 25.0;
    spec.seed = 2;
    const sim::CorridorWorld world(spec);
    const sim::CameraPose pose = sim::camera_pose(sim::ChairPose{2.0, 0.15, 0.06}, CameraMount{});
    sim::RenderSettings s;
    s.noise_seed = 11;
    const cv::Mat img = sim::CorridorRenderer(cam).render(world, {pose}, 0.0, s);
    const CorridorFeatures truth = sim::ground_truth_features(cam, pose, world);
    ASSERT_TRUE(truth.valid_vp && truth.valid_left && truth.valid_right);

    Pipeline pipe(cam, ControlParams::paper_defaults());
    const PipelineResult r = pipe.perceive(img, 0.0);
    ASSERT_EQ(r.status, PipelineStatus::Ok) << r.message;
    EXPECT_NEAR(std::atan(r.features.x_f), std::atan(truth.x_f), 0.5 * kDeg);
    EXPECT_NEAR(r.features.theta_m, truth.theta_m, 1.0 * kDeg);
    EXPECT_NEAR(r.features.vp_u, truth.vp_u, 3.0);  // in the lens's own (distorted) pixels
    EXPECT_NEAR(r.features.vp_v, truth.vp_v, 3.0);

    // The same frame read as the nearest 5-coefficient pinhole (k4-k6 dropped; the fisheye read as a plain
    // pinhole): the corridor's straight lines are curves for it, and what it measures is not the truth.
    CameraModel dropped = cam;
    dropped.dist[5] = dropped.dist[6] = dropped.dist[7] = 0.0;
    if (cam.fisheye) {
        dropped.fisheye = false;
        dropped.dist = {};
    }
    Pipeline wrong(dropped, ControlParams::paper_defaults());
    const PipelineResult w = wrong.perceive(img, 0.0);
    const bool near_truth = w.status == PipelineStatus::Ok &&
                            std::abs(std::atan(w.features.x_f) - std::atan(truth.x_f)) < 0.5 * kDeg &&
                            std::abs(w.features.theta_m - truth.theta_m) < 1.0 * kDeg;
    EXPECT_FALSE(near_truth) << "status " << to_string(w.status) << ", x_f " << w.features.x_f << " vs "
                             << truth.x_f << ", theta_m " << w.features.theta_m << " vs " << truth.theta_m;
}

INSTANTIATE_TEST_SUITE_P(RationalAndFisheye, LensModels, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& i) { return i.param ? "Fisheye" : "Rational"; });
