// Where the camera sits on the chair (paper §3, eq (1)-(2): c_t_r = (w, h, -l) in the camera frame). One
// struct shared by the control law (ControlParams::mount), the simulator's camera pose and the pipeline.
//
// Robot frame: x forward, y left, z up, origin mid-axle on the floor. In it the camera is at (l, w, h).
#pragma once

namespace wvs {

struct CameraMount {
    double h = 0.8;   // camera height above the floor, in [m]
    double w = 0.32;  // lateral offset of the camera, positive to the LEFT of the chair's centre line, in [m]
    double l = 0.4;   // camera ahead of the wheel axle, in [m]

    // Throws wvs::Error naming the bad value ("mount.h = 0 must be > 0") unless h > 0 and w, l are finite.
    void validate() const;
};

}  // namespace wvs
