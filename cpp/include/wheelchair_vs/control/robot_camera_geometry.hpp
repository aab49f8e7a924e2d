// The rigid mount of the camera on the chair (paper §3).
//   eq (1): cRr = [0 -1 0; 0 0 -1; 1 0 0]   (robot x forward, y left, z up -> camera x right, y down, z forward)
//   eq (2): cWr = [cRr  [c_t_r]x cRr; 0  cRr], c_t_r = (w, h, -l): the robot origin (mid-axle, on the floor)
//           seen from the camera: w to the right, h below, l behind, in [m]
//   eq (3): rJr = [1 0 0 0 0 0; 0 0 0 0 0 1]^T: (u, ω) -> robot twist (v_x, v_y, v_z, ω_x, ω_y, ω_z)
// Product: camera twist = cWr rJr (u, ω) = (-l ω, 0, u - w ω, 0, -ω, 0).
#pragma once
#include <visp3/core/vpMatrix.h>
#include <visp3/core/vpRotationMatrix.h>
#include <visp3/core/vpVelocityTwistMatrix.h>

namespace wvs {

vpRotationMatrix camera_R_robot();                                   // eq (1)
vpVelocityTwistMatrix camera_W_robot(double w_m, double h_m, double l_m);  // eq (2)
vpMatrix robot_J_robot();                                            // eq (3), 6x2

}  // namespace wvs
