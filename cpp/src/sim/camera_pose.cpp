#include "wheelchair_vs/sim/camera_pose.hpp"

#include <cmath>
#include <sstream>

#include "wheelchair_vs/error.hpp"

namespace wvs::sim {

CameraPose CameraPose::level(const Eigen::Vector3d& position, double yaw) {
    CameraPose p;
    p.position = position;
    const double c = std::cos(yaw), s = std::sin(yaw);
    // camera x = -robot y (right), camera y = -z (down), camera z = robot x (forward)
    p.world_R_cam.col(0) = Eigen::Vector3d(s, -c, 0);
    p.world_R_cam.col(1) = Eigen::Vector3d(0, 0, -1);
    p.world_R_cam.col(2) = Eigen::Vector3d(c, s, 0);
    return p;
}

double CameraPose::yaw() const { return std::atan2(world_R_cam(1, 2), world_R_cam(0, 2)); }

CameraPose camera_pose(const ChairPose& chair, const CameraMount& mount) {
    require_finite("chair x", chair.x);
    require_finite("chair y", chair.y);
    require_finite("chair yaw", chair.yaw);
    const double c = std::cos(chair.yaw), s = std::sin(chair.yaw);
    const Eigen::Vector3d pos(chair.x + c * mount.l - s * mount.w, chair.y + s * mount.l + c * mount.w, mount.h);
    return CameraPose::level(pos, chair.yaw);
}

std::string to_string(const ChairPose& p) {
    std::ostringstream os;
    os << "ChairPose(x=" << p.x << ", y=" << p.y << ", yaw=" << p.yaw << ")";
    return os.str();
}

}  // namespace wvs::sim
