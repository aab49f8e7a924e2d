// Bindings of the root types every layer shares: the feature vector s (features.hpp) and the camera
// mount (camera_mount.hpp). Bound first: the other files' structs hold them.
#include <limits>
#include <sstream>

#include "bindings.hpp"
#include "wheelchair_vs/camera_mount.hpp"
#include "wheelchair_vs/features.hpp"

using namespace wvs;

namespace {

std::string repr(const Features& s) {
    std::ostringstream os;
    os << "Features(x_f=" << s.x_f << ", y_f=" << s.y_f << ", theta_l=" << s.theta_l << ", theta_r=" << s.theta_r
       << ", theta_m=" << s.theta_m << ", rho_m=" << s.rho_m << ")";
    return os.str();
}

}  // namespace

void bind_features(py::module_& m) {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    py::class_<Features>(m, "Features",
                         "The visual feature vector s (features.hpp): vanishing point, boundaries, median line of "
                         "eq (4)-(5); normalized image coordinates, angles in [rad]; NaN: not measured.")
        .def(py::init([](double x_f, double y_f, double theta_l, double theta_r, double theta_m, double rho_m) {
                 return Features{x_f, y_f, theta_l, theta_r, theta_m, rho_m};
             }),
             py::arg("x_f") = nan, py::arg("y_f") = nan, py::arg("theta_l") = nan, py::arg("theta_r") = nan,
             py::arg("theta_m") = nan, py::arg("rho_m") = nan)
        .def_readwrite("x_f", &Features::x_f, "vanishing point x, normalized")
        .def_readwrite("y_f", &Features::y_f, "vanishing point y, normalized")
        .def_readwrite("theta_l", &Features::theta_l, "left boundary normal angle [rad]")
        .def_readwrite("theta_r", &Features::theta_r, "right boundary normal angle [rad]")
        .def_readwrite("theta_m", &Features::theta_m, "median line normal angle, eq (5) [rad]")
        .def_readwrite("rho_m", &Features::rho_m, "median line distance, eq (4), normalized")
        .def("__repr__", [](const Features& s) { return repr(s); });

    m.def(
        "median_line",
        [](double x_f, double y_f, double theta_l, double theta_r) {
            const MedianLine ml = median_line(x_f, y_f, theta_l, theta_r);
            return std::make_pair(ml.theta_m, ml.rho_m);
        },
        py::arg("x_f"), py::arg("y_f"), py::arg("theta_l"), py::arg("theta_r"),
        "(theta_m, rho_m) of eq (5) and (4) from the boundaries [rad] and the vanishing point (normalized).");
    m.def("line_rho_through", &line_rho_through, py::arg("x_f"), py::arg("y_f"), py::arg("theta"),
          "eq (4): rho = x_f cos(theta) + y_f sin(theta) of the line of normal angle theta [rad] through (x_f, y_f).");

    py::class_<CameraMount>(m, "CameraMount",
                            "Camera on the chair: h above the floor, w left of centre, l ahead of the axle [m].")
        .def(py::init([](double h, double w, double l) {
                 CameraMount c{h, w, l};
                 c.validate();
                 return c;
             }),
             py::arg("h") = CameraMount{}.h, py::arg("w") = CameraMount{}.w, py::arg("l") = CameraMount{}.l)
        .def_readwrite("h", &CameraMount::h, "camera height above the floor [m]")
        .def_readwrite("w", &CameraMount::w, "camera offset to the LEFT of the chair centre [m]")
        .def_readwrite("l", &CameraMount::l, "camera ahead of the wheel axle [m]")
        .def("validate", &CameraMount::validate)
        .def("__eq__", [](const CameraMount& a, const CameraMount& b) { return a.h == b.h && a.w == b.w && a.l == b.l; })
        .def("__repr__", [](const CameraMount& c) {
            std::ostringstream os;
            os << "CameraMount(h=" << c.h << ", w=" << c.w << ", l=" << c.l << ")";
            return os.str();
        });
}
