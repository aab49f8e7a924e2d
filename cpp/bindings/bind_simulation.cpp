// The simulator's C++ half: corridor world, renderer, ground-truth features. Cameras are the bound Camera
// (validated when it was built); ground truth comes back as the bound CorridorFeatures, the type perception
// returns, so measured and true features compare field by field.
#include <cmath>
#include <cstring>

#include "bindings.hpp"
#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/sim/camera_pose.hpp"
#include "wheelchair_vs/sim/corridor_renderer.hpp"
#include "wheelchair_vs/sim/corridor_world.hpp"
#include "wheelchair_vs/sim/ground_truth_features.hpp"

using namespace wvs;
using namespace wvs::sim;

void bind_simulation(py::module_& m) {
    py::enum_<Turn>(m, "Turn", "Optional L-turn at the end of the corridor's first leg.")
        .value("none", Turn::None)
        .value("left", Turn::Left)
        .value("right", Turn::Right);

    py::class_<ChairPose>(m, "ChairPose", "Mid-axle pose on the floor: x, y [m], yaw [rad] (left positive).")
        .def(py::init([](double x, double y, double yaw) { return ChairPose{x, y, yaw}; }), py::arg("x") = 0.0,
             py::arg("y") = 0.0, py::arg("yaw") = 0.0)
        .def_readwrite("x", &ChairPose::x)
        .def_readwrite("y", &ChairPose::y)
        .def_readwrite("yaw", &ChairPose::yaw)
        .def("__repr__", [](const ChairPose& p) { return to_string(p); });

    py::class_<CameraPose>(m, "CameraPose", "Camera optical centre [m] and world_R_cam (columns: camera axes in the world).")
        .def_readonly("position", &CameraPose::position)
        .def_readonly("world_R_cam", &CameraPose::world_R_cam)
        .def_property_readonly("yaw", &CameraPose::yaw)
        .def_static("level", &CameraPose::level, py::arg("position"), py::arg("yaw"),
                    "A level camera at `position` [m] looking along `yaw` [rad].");
    m.def("camera_pose", &camera_pose, py::arg("chair"), py::arg("mount"), "Camera pose of a chair pose.");

    py::class_<Walker>(m, "Walker", "A person walking (billboard occluder); bounces inside the first leg.")
        .def(py::init([](double x, double y, double vx, double vy, double width, double height, double albedo) {
                 return Walker{x, y, vx, vy, width, height, albedo};
             }),
             py::arg("x") = 5.0, py::arg("y") = 0.0, py::arg("vx") = 1.2, py::arg("vy") = 0.0, py::arg("width") = 0.5,
             py::arg("height") = 1.75, py::arg("albedo") = 0.25)
        .def_readwrite("x", &Walker::x)
        .def_readwrite("y", &Walker::y)
        .def_readwrite("vx", &Walker::vx)
        .def_readwrite("vy", &Walker::vy);

    py::class_<CorridorSpec> spec(m, "CorridorSpec", "Corridor geometry, decoration and lighting (see corridor_world.hpp).");
    spec.def(py::init([](const py::kwargs& kw) { return from_kwargs<CorridorSpec>(kw, "CorridorSpec"); }),
             "CorridorSpec(**fields): defaults overridden by the given fields, validated.")
        .def("validate", &CorridorSpec::validate);
#define WVS_SPEC(name, doc) spec.def_readwrite(#name, &CorridorSpec::name, doc)
    WVS_SPEC(width, "wall to wall [m]");
    WVS_SPEC(length, "first leg, x = 0 to the end wall or the turn [m]");
    WVS_SPEC(start, "back wall x [m]");
    WVS_SPEC(height, "floor to ceiling [m]");
    WVS_SPEC(turn, "Turn.none / left / right");
    WVS_SPEC(turn_length, "second leg [m]");
    WVS_SPEC(door_spacing, "mean door spacing [m], 0 = none");
    WVS_SPEC(poster_spacing, "mean poster spacing [m], 0 = none");
    WVS_SPEC(skirting_height, "skirting board height [m]");
    WVS_SPEC(light_spacing, "ceiling light spacing [m]");
    WVS_SPEC(lights_off, "share of lights off [0, 1]");
    WVS_SPEC(lighting, "overall light level, 1 = nominal");
    WVS_SPEC(seed, "placement and texture seed");
    WVS_SPEC(walkers, "list of Walker");
#undef WVS_SPEC

    py::class_<CorridorAxis>(m, "CorridorAxis", "Centre line of a leg: point (x, y) [m], heading [rad], width [m], end [m].")
        .def_readonly("x", &CorridorAxis::x)
        .def_readonly("y", &CorridorAxis::y)
        .def_readonly("heading", &CorridorAxis::heading)
        .def_readonly("width", &CorridorAxis::width)
        .def_readonly("end", &CorridorAxis::end);

    py::class_<CorridorWorld>(m, "CorridorWorld", "The simulated corridor built from a CorridorSpec.")
        .def(py::init<const CorridorSpec&>(), py::arg("spec"))
        .def_property_readonly("spec", &CorridorWorld::spec)
        .def("wall_distance", &CorridorWorld::wall_distance, py::arg("x"), py::arg("y"),
             "Signed distance [m] from a floor point to the nearest wall (> 0 inside).")
        .def("wall_distances",
             [](const CorridorWorld& w, py::array_t<double, py::array::c_style | py::array::forcecast> pts) {
                 if (pts.ndim() != 2 || pts.shape(1) != 2) throw Error("wall_distances: points must be an (N, 2) array");
                 py::array_t<double> out(pts.shape(0));
                 auto p = pts.unchecked<2>();
                 auto o = out.mutable_unchecked<1>();
                 for (py::ssize_t i = 0; i < pts.shape(0); ++i) o(i) = w.wall_distance(p(i, 0), p(i, 1));
                 return out;
             },
             py::arg("points"), "wall_distance of each row of an (N, 2) array.")
        .def("axis_at", &CorridorWorld::axis_at, py::arg("x"), py::arg("y"))
        .def("first_leg", &CorridorWorld::first_leg)
        .def("second_leg", &CorridorWorld::second_leg)
        .def("illumination", &CorridorWorld::illumination, py::arg("x"), py::arg("y"))
        .def("wall_segments", &CorridorWorld::wall_segments, "Walls as floor-plan segments (x0, y0, x1, y1) [m].")
        .def("people_at",
             [](const CorridorWorld& w, double t) {
                 std::vector<std::array<double, 3>> out;  // (x, y centre, width)
                 for (const auto& q : w.people_at(t)) out.push_back({q.c, 0.5 * (q.a0 + q.a1), q.a1 - q.a0});
                 return out;
             },
             py::arg("t"), "People at time t [s] as (x, y, width) [m].");

    py::class_<RenderSettings>(m, "RenderSettings", "Exposure gain, gamma, vignetting, noise sigma [DN], noise seed.")
        .def(py::init([](double exposure, double gamma, double vignetting, double noise_sigma, std::uint32_t noise_seed,
                         int shading_step) {
                 RenderSettings s{exposure, gamma, vignetting, noise_sigma, noise_seed, shading_step};
                 s.validate();
                 return s;
             }),
             py::arg("exposure") = 1.0, py::arg("gamma") = 0.8, py::arg("vignetting") = 0.25, py::arg("noise_sigma") = 2.0,
             py::arg("noise_seed") = 0u, py::arg("shading_step") = 1)
        .def_readwrite("shading_step", &RenderSettings::shading_step)
        .def_readwrite("exposure", &RenderSettings::exposure)
        .def_readwrite("gamma", &RenderSettings::gamma)
        .def_readwrite("vignetting", &RenderSettings::vignetting)
        .def_readwrite("noise_sigma", &RenderSettings::noise_sigma)
        .def_readwrite("noise_seed", &RenderSettings::noise_seed);

    py::class_<CorridorRenderer>(m, "CorridorRenderer",
                                 "Ray-cast renderer of the chair camera's view (distorted by the camera's model).")
        .def(py::init<const CameraModel&>(), py::arg("camera"))
        .def(
            "render",
            [](const CorridorRenderer& r, const CorridorWorld& world, const std::vector<CameraPose>& poses, double t,
               const RenderSettings& s) {
                cv::Mat img;
                {
                    py::gil_scoped_release release;
                    img = r.render(world, poses, t, s);
                }
                py::array_t<std::uint8_t> out({img.rows, img.cols});
                std::memcpy(out.mutable_data(), img.data, static_cast<std::size_t>(img.rows) * img.cols);
                return out;
            },
            py::arg("world"), py::arg("poses"), py::arg("t") = 0.0, py::arg("settings") = RenderSettings{},
            "8-bit grey frame (H, W) at time t [s]; several poses are averaged (motion blur).");

    m.def("ground_truth_features",
          py::overload_cast<const CameraModel&, const CameraPose&, const CorridorWorld&>(&ground_truth_features),
          py::arg("camera"), py::arg("pose"), py::arg("world"),
          "Exact features (x_f, y_f, θ_l, θ_r, θ_m, ρ_m of eq 4-5, pixels, validity) of a camera pose in the leg "
          "it stands in, as CorridorFeatures.");
    m.def("ground_truth_features_axis",
          py::overload_cast<const CameraModel&, const CameraPose&, const CorridorAxis&>(&ground_truth_features),
          py::arg("camera"), py::arg("pose"), py::arg("axis"), "ground_truth_features for a given leg axis.");
}
