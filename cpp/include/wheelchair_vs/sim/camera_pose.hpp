// Poses of the simulator: the chair on the floor (planar, about the mid-axle) and the camera rigidly
// mounted on it (paper §3, c_t_r = (w, h, -l); the mount is wvs::CameraMount, camera_mount.hpp).
//
// World frame: x along the first corridor leg, y to the left, z up, floor at z = 0.
// Robot frame: x forward, y left, z up, origin mid-axle on the floor; yaw about z (positive = left).
// Camera frame: x right, y down, z forward (eq 1). The camera sits h above the floor, w to the LEFT of
// the chair's centre line and l ahead of the axle: in the robot frame it is at (l, w, h).
#pragma once
#include <Eigen/Dense>
#include <string>

#include "wheelchair_vs/camera_mount.hpp"

namespace wvs::sim {

struct ChairPose {
    double x = 0.0;    // mid-axle position in the world, in [m]
    double y = 0.0;    // mid-axle position in the world (left positive), in [m]
    double yaw = 0.0;  // heading about z, 0 along world x, positive to the left, in [rad]
};

struct CameraPose {
    Eigen::Vector3d position{0, 0, 0};                      // optical centre in the world, in [m]
    Eigen::Matrix3d world_R_cam = Eigen::Matrix3d::Identity();  // columns: camera x, y, z axes in the world

    // Camera looking along `yaw` (level), at `position`.
    static CameraPose level(const Eigen::Vector3d& position, double yaw);
    // Heading of the optical axis in the world plane, in [rad].
    double yaw() const;
};

// The camera pose of a chair pose (level camera, looking forward).
CameraPose camera_pose(const ChairPose& chair, const CameraMount& mount);

std::string to_string(const ChairPose& p);

}  // namespace wvs::sim
