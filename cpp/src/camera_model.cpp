#include "wheelchair_vs/camera_model.hpp"

#include <cmath>
#include <sstream>

#include "wheelchair_vs/error.hpp"

namespace wvs {

void CameraModel::validate() const {
    if (width <= 0) throw Error("camera width = " + std::to_string(width) + " must be > 0");
    if (height <= 0) throw Error("camera height = " + std::to_string(height) + " must be > 0");
    require_positive("camera fx", fx);
    require_positive("camera fy", fy);
    require_in_range("camera cx", cx, 0.0, width);
    require_in_range("camera cy", cy, 0.0, height);
    const char* names[8] = {"camera k1", "camera k2", "camera p1", "camera p2",
                            "camera k3", "camera k4", "camera k5", "camera k6"};
    for (int i = 0; i < 8; ++i) require_finite(names[i], dist[i]);
    if (fisheye)
        for (int i = 4; i < 8; ++i)
            if (dist[i] != 0.0)
                throw Error("camera dist[" + std::to_string(i) + "] = " + std::to_string(dist[i]) +
                            " must be 0 for the fisheye model (its coefficients are k1-k4, dist[0..3])");
}

void CameraModel::require_image_size(int cols, int rows, const std::string& what) const {
    if (cols != width || rows != height)
        throw Error(what + "image size " + std::to_string(cols) + "x" + std::to_string(rows) +
                    " does not match the camera's " + std::to_string(width) + "x" + std::to_string(height));
}

bool CameraModel::has_distortion() const {
    if (fisheye) return true;
    for (double d : dist)
        if (d != 0.0) return true;
    return false;
}

bool CameraModel::is_rational() const {
    return !fisheye && (dist[5] != 0.0 || dist[6] != 0.0 || dist[7] != 0.0);
}

void CameraModel::distort(double x, double y, double* xd, double* yd) const {
    if (fisheye) {
        const double r = std::sqrt(x * x + y * y);
        if (r < 1e-12) {
            *xd = x;
            *yd = y;
            return;
        }
        const double th = std::atan(r), t2 = th * th;
        const double thd = th * (1.0 + t2 * (dist[0] + t2 * (dist[1] + t2 * (dist[2] + t2 * dist[3]))));
        *xd = x * thd / r;
        *yd = y * thd / r;
        return;
    }
    const double k1 = dist[0], k2 = dist[1], p1 = dist[2], p2 = dist[3], k3 = dist[4];
    const double k4 = dist[5], k5 = dist[6], k6 = dist[7];
    const double r2 = x * x + y * y;
    const double g = (1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))) / (1.0 + r2 * (k4 + r2 * (k5 + r2 * k6)));
    *xd = x * g + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
    *yd = y * g + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
}

double CameraModel::horizontal_fov() const { return 2.0 * std::atan(width / (2.0 * fx)); }

CameraModel CameraModel::resized(int w, int h) const {
    if (w <= 0 || h <= 0)
        throw Error("resized camera size " + std::to_string(w) + "x" + std::to_string(h) + " must be positive");
    const double sx = static_cast<double>(w) / width, sy = static_cast<double>(h) / height;
    CameraModel c = *this;
    c.width = w;
    c.height = h;
    c.fx = fx * sx;
    c.fy = fy * sy;
    c.cx = (cx + 0.5) * sx - 0.5;
    c.cy = (cy + 0.5) * sy - 0.5;
    return c;
}

CameraModel CameraModel::from_fov(int w, int h, double hfov_rad) {
    require_in_range("hfov_rad", hfov_rad, 1e-3, M_PI - 1e-3);
    CameraModel c;
    c.width = w;
    c.height = h;
    c.fx = c.fy = w / (2.0 * std::tan(hfov_rad / 2.0));
    c.cx = w / 2.0;
    c.cy = h / 2.0;
    c.validate();
    return c;
}

std::string CameraModel::to_string() const {
    std::ostringstream os;
    os << "CameraModel(" << width << "x" << height << ", fx=" << fx << ", fy=" << fy << ", cx=" << cx
       << ", cy=" << cy << (fisheye ? ", fisheye" : "") << ", dist=[";
    for (int i = 0; i < distortion_count(); ++i) os << (i ? ", " : "") << dist[i];
    os << "])";
    return os.str();
}

}  // namespace wvs
