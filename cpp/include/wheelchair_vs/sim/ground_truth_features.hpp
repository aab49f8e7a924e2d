// Exact corridor features of a camera pose (paper §4, eq 4-5), from the geometry instead of the image.
//
// Camera at lateral offset Y from the leg's centre line (left positive) and relative yaw ψ (camera
// heading minus the leg's heading, positive to the left), height h. The corridor direction projects to
//     x_f = tan ψ,  y_f = 0.
// A floor line at lateral offset D from the camera (left positive) passes through the vanishing point
// with image normal n ∝ (h cos ψ, D, -h sin ψ), i.e. (normalized so cos θ > 0)
//     tan θ = D / (h cos ψ),  ρ = x_f cos θ.
// The walls are at D_l = W/2 - Y and D_r = -W/2 - Y, so θ_l, θ_r follow; θ_m by eq (5), ρ_m by eq (4),
// width_m = h (tan θ_l - tan θ_r) = W / cos ψ (the formula the perception uses). With ψ = 0 this is
// the convention of corridor_features.hpp: tan θ = -X/h for a line X to the right.
#pragma once
#include "wheelchair_vs/camera_model.hpp"
#include "wheelchair_vs/perception/corridor_features.hpp"
#include "wheelchair_vs/sim/camera_pose.hpp"
#include "wheelchair_vs/sim/corridor_world.hpp"

namespace wvs::sim {

// Features of `pose` for the leg `axis`. The vanishing point is valid while the camera faces along
// the leg (|ψ| < π/2); each boundary is valid when some part of it between the camera and the leg's
// far wall projects inside the image. vp_u/vp_v and the boundary segments are in distorted pixels of
// `camera` (what the camera delivers); the segments span the visible part of each boundary.
CorridorFeatures ground_truth_features(const CameraModel& camera, const CameraPose& pose, const CorridorAxis& axis);

// The same for the leg the camera stands in.
CorridorFeatures ground_truth_features(const CameraModel& camera, const CameraPose& pose, const CorridorWorld& world);

// Pixel of a normalized (undistorted) image point through the camera's distortion model.
void distort_point(const CameraModel& camera, double x, double y, double* u, double* v);

}  // namespace wvs::sim
