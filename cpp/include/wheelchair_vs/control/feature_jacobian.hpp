// Interaction matrix L_s of s = (x_f, θ_m) and the image Jacobian J_s = L_s cWr rJr (eq 7).
//   row x_f: vanishing point abscissa (vpFeatureVanishingPoint::selectX): [0 0 0  x y  -(1+x²)  y]
//   row θ_m: θ of the median line on the floor plane (vpFeatureLine, plane 0x + 1y + 0z - h = 0 in the
//            y-down camera frame): λ_θ = cos θ / h,
//            [λ_θ cos θ  λ_θ sin θ  -λ_θ ρ  -ρ cos θ  -ρ sin θ  -1]
// Closed form, eq (8):
//   J_s = [ 0            1 + x_f²                                      ]
//         [ -λ_θ ρ_m     -λ_θ l cos θ_m + λ_θ w ρ_m + ρ_m sin θ_m      ]
#pragma once
#include <Eigen/Dense>
#include <visp3/core/vpMatrix.h>

#include "wheelchair_vs/camera_mount.hpp"
#include "wheelchair_vs/features.hpp"

namespace wvs {

// Of the features s only x_f, y_f, θ_m and ρ_m are read (the boundaries enter through θ_m, ρ_m).

// L_s (2x6) built from ViSP's features, camera height h_m in [m].
vpMatrix interaction_matrix(const Features& s, double h_m);

// J_s = L_s cWr rJr (eq 7), through ViSP.
Eigen::Matrix2d feature_jacobian(const Features& s, const CameraMount& mount);

// eq (8), closed form.
Eigen::Matrix2d feature_jacobian_closed_form(const Features& s, const CameraMount& mount);

}  // namespace wvs
