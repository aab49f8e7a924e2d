#include "wheelchair_vs/perception/visp_camera.hpp"

#include "wheelchair_vs/error.hpp"

namespace wvs {

vpCameraParameters to_visp(const CameraModel& c) {
    c.validate();
    if (c.fisheye) throw Error("camera model fisheye (equidistant) has no counterpart in ViSP's vpCameraParameters "
                               "perspective models");
    const char* names[8] = {"k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"};
    for (int i = 1; i < 8; ++i)
        if (c.dist[i] != 0.0)
            throw Error(std::string("camera ") + names[i] + " = " + std::to_string(c.dist[i]) +
                        " has no counterpart in ViSP's perspectiveProjWithDistortion model (only k1 = kud)");
    vpCameraParameters cam;
    if (c.dist[0] == 0.0) {
        cam.initPersProjWithoutDistortion(c.fx, c.fy, c.cx, c.cy);
        return cam;
    }
    // kdu: x_u ≈ x_d (1 + kdu r_d²), least squares over a grid of image points.
    double num = 0.0, den = 0.0;
    const double k1 = c.dist[0];
    for (int i = 0; i <= 20; ++i) {
        for (int j = 0; j <= 20; ++j) {
            const double x = c.x_of_u(c.width * j / 20.0), y = c.y_of_v(c.height * i / 20.0);  // undistorted
            const double r2 = x * x + y * y, s = 1.0 + k1 * r2;
            const double xd = x * s, yd = y * s, rd2 = xd * xd + yd * yd;
            // residual (x - xd) - kdu xd rd2, same for y
            num += (x - xd) * xd * rd2 + (y - yd) * yd * rd2;
            den += (xd * rd2) * (xd * rd2) + (yd * rd2) * (yd * rd2);
        }
    }
    cam.initPersProjWithDistortion(c.fx, c.fy, c.cx, c.cy, k1, den > 0 ? num / den : 0.0);
    return cam;
}

CameraModel from_visp(const vpCameraParameters& cam, int width, int height) {
    CameraModel c;
    c.width = width;
    c.height = height;
    c.fx = cam.get_px();
    c.fy = cam.get_py();
    c.cx = cam.get_u0();
    c.cy = cam.get_v0();
    switch (cam.get_projModel()) {
        case vpCameraParameters::perspectiveProjWithoutDistortion: break;
        case vpCameraParameters::perspectiveProjWithDistortion: c.dist[0] = cam.get_kud(); break;
        default: throw Error("ViSP camera model " + std::to_string(static_cast<int>(cam.get_projModel())) +
                             " is not supported (perspective projection with or without distortion only)");
    }
    c.validate();
    return c;
}

}  // namespace wvs
