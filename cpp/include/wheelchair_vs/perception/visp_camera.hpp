// CameraModel <-> ViSP's vpCameraParameters. ViSP's perspectiveProjWithDistortion model projects a
// normalized point (x, y) to u = u0 + px x (1 + kud r²), v = v0 + py y (1 + kud r²), r² = x² + y²: OpenCV's
// model with k1 = kud and k2 = p1 = p2 = k3 = 0. Its kdu (distorted -> undistorted, u -> x) is the least-
// squares inverse fitted over the image.
#pragma once
#include <visp3/core/vpCameraParameters.h>

#include "wheelchair_vs/camera_model.hpp"

namespace wvs {

// Throws wvs::Error when the model is not representable: k2, p1, p2 or k3 not zero.
vpCameraParameters to_visp(const CameraModel& camera);

// From perspectiveProjWithoutDistortion or perspectiveProjWithDistortion (kud -> k1) parameters of an
// image of the given size. Throws wvs::Error for other projection models.
CameraModel from_visp(const vpCameraParameters& cam, int width, int height);

}  // namespace wvs
