#include <gtest/gtest.h>

#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/core/vpPixelMeterConversion.h>

#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/perception/rectifier.hpp"
#include "wheelchair_vs/perception/visp_camera.hpp"

TEST(VispCamera, ItsDistortedProjectionIsTheRectifiersInputMapping) {
    wvs::CameraModel c = wvs::CameraModel::from_fov(640, 480, 85.0 * M_PI / 180.0);
    c.dist[0] = -0.21;
    const vpCameraParameters cam = wvs::to_visp(c);
    ASSERT_EQ(cam.get_projModel(), vpCameraParameters::perspectiveProjWithDistortion);
    const wvs::Rectifier r(c);
    for (const cv::Point2d p : {cv::Point2d(10, 15), cv::Point2d(320, 240), cv::Point2d(630, 470), cv::Point2d(100, 400)}) {
        double u = 0, v = 0;
        vpMeterPixelConversion::convertPoint(cam, c.x_of_u(p.x), c.y_of_v(p.y), u, v);
        const cv::Point2d q = r.to_input(p);
        EXPECT_NEAR(u, q.x, 1e-9);
        EXPECT_NEAR(v, q.y, 1e-9);
    }
    // ViSP's one-coefficient inverse (kdu) brings central points back within a pixel (only: at the corners
    // of an 85° lens it is ~20 px off, which is why the Rectifier inverts the model iteratively).
    for (const cv::Point2d p : {cv::Point2d(250, 200), cv::Point2d(400, 300), cv::Point2d(320, 240)}) {
        double u = 0, v = 0, x = 0, y = 0;
        vpMeterPixelConversion::convertPoint(cam, c.x_of_u(p.x), c.y_of_v(p.y), u, v);
        vpPixelMeterConversion::convertPoint(cam, u, v, x, y);
        EXPECT_NEAR(c.u_of_x(x), p.x, 1.0);
        EXPECT_NEAR(c.v_of_y(y), p.y, 1.0);
    }
    const wvs::CameraModel back = wvs::from_visp(cam, 640, 480);
    EXPECT_DOUBLE_EQ(back.fx, c.fx);
    EXPECT_DOUBLE_EQ(back.dist[0], c.dist[0]);
}

TEST(VispCamera, RefusesCoefficientsItCannotRepresent) {
    wvs::CameraModel c = wvs::CameraModel::from_fov(640, 480, 1.2);
    c.dist[1] = 0.05;
    try {
        (void)wvs::to_visp(c);
        FAIL() << "no error";
    } catch (const wvs::Error& e) {
        EXPECT_NE(std::string(e.what()).find("k2"), std::string::npos);
    }
    // k4-k6 of the rational model and the fisheye model have none either
    wvs::CameraModel r = wvs::CameraModel::from_fov(640, 480, 1.2);
    r.dist[6] = 0.1;
    wvs::CameraModel f = wvs::CameraModel::from_fov(640, 480, 1.2);
    f.fisheye = true;
    for (const auto& [cam, word] : {std::pair{r, "k5"}, std::pair{f, "fisheye"}}) {
        try {
            (void)wvs::to_visp(cam);
            FAIL() << "no error for " << cam.to_string();
        } catch (const wvs::Error& e) {
            EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
        }
    }
}

TEST(VispCamera, WithoutDistortionStaysWithout) {
    const wvs::CameraModel c = wvs::CameraModel::from_fov(640, 480, 1.2);
    EXPECT_EQ(wvs::to_visp(c).get_projModel(), vpCameraParameters::perspectiveProjWithoutDistortion);
    EXPECT_FALSE(wvs::from_visp(wvs::to_visp(c), 640, 480).has_distortion());
}
