// The continuous varying-feature-set inverse J^⊕H of Mansard et al. 2009, eq (10):
//   J^⊕H = Σ_{P ∈ B(k)} (Π_{i∈P} h_i)(Π_{i∉P} (1 - h_i)) J_P^+,   J_P = H_0(P) J,
// where H_0(P) keeps the rows of J in P and zeroes the others, and B(k) holds all 2^k subsets.
// For k = 2 this is eq (11):
//   J^⊕H = h1(1-h2)[J1; 0]^+ + (1-h1)h2[0; J2]^+ + h1 h2 J^+.
// Properties: equals (HJ)^+ H when every h_i is 0 or 1; continuous in H.
#pragma once
#include <Eigen/Dense>

namespace wvs {

// Moore-Penrose pseudo-inverse by SVD; singular values below tol * σ_max count as zero.
Eigen::MatrixXd pseudo_inverse(const Eigen::MatrixXd& A, double tol = 1e-10);

// eq (10) for a k x n J and k weights h in [0, 1]; returns n x k. k <= 16.
Eigen::MatrixXd continuous_inverse(const Eigen::MatrixXd& J, const Eigen::VectorXd& h);

// eq (11), the k = 2 closed form.
Eigen::Matrix2d continuous_inverse_2(const Eigen::Matrix2d& J, double h1, double h2);

}  // namespace wvs
