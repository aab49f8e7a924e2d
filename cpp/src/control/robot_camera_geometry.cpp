#include "wheelchair_vs/control/robot_camera_geometry.hpp"

#include <visp3/core/vpTranslationVector.h>

namespace wvs {

vpRotationMatrix camera_R_robot() {
    vpRotationMatrix R;
    R[0][0] = 0;  R[0][1] = -1; R[0][2] = 0;
    R[1][0] = 0;  R[1][1] = 0;  R[1][2] = -1;
    R[2][0] = 1;  R[2][1] = 0;  R[2][2] = 0;
    return R;
}

vpVelocityTwistMatrix camera_W_robot(double w, double h, double l) {
    return vpVelocityTwistMatrix(vpTranslationVector(w, h, -l), camera_R_robot());
}

vpMatrix robot_J_robot() {
    vpMatrix J(6, 2, 0.0);
    J[0][0] = 1.0;  // u drives v_x
    J[5][1] = 1.0;  // ω drives ω_z
    return J;
}

}  // namespace wvs
