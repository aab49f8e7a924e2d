#include "wheelchair_vs/control/continuous_inverse.hpp"

#include <sstream>

#include "wheelchair_vs/error.hpp"

namespace wvs {

Eigen::MatrixXd pseudo_inverse(const Eigen::MatrixXd& A, double tol) {
    if (A.size() == 0) return Eigen::MatrixXd::Zero(A.cols(), A.rows());
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd& sv = svd.singularValues();
    const double cut = tol * (sv.size() ? sv(0) : 0.0);
    Eigen::VectorXd inv = Eigen::VectorXd::Zero(sv.size());
    for (Eigen::Index i = 0; i < sv.size(); ++i)
        if (sv(i) > cut && sv(i) > 0.0) inv(i) = 1.0 / sv(i);
    return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
}

Eigen::MatrixXd continuous_inverse(const Eigen::MatrixXd& J, const Eigen::VectorXd& h) {
    const Eigen::Index k = J.rows();
    if (h.size() != k) {
        std::ostringstream os;
        os << "continuous_inverse: h has " << h.size() << " weights for a J with " << k << " rows";
        throw Error(os.str());
    }
    if (k > 16) throw Error("continuous_inverse: k = " + std::to_string(k) + " rows exceeds 16 (2^k subsets)");
    for (Eigen::Index i = 0; i < k; ++i) require_in_range("activation weight h_i", h(i), 0.0, 1.0);

    Eigen::MatrixXd out = Eigen::MatrixXd::Zero(J.cols(), k);
    for (unsigned long mask = 0; mask < (1ul << k); ++mask) {
        double coeff = 1.0;  // Π_{i∈P} h_i Π_{i∉P} (1 - h_i)
        Eigen::MatrixXd JP = J;
        for (Eigen::Index i = 0; i < k; ++i) {
            if (mask & (1ul << i)) {
                coeff *= h(i);
            } else {
                coeff *= 1.0 - h(i);
                JP.row(i).setZero();  // J_P = H_0 J
            }
        }
        if (coeff == 0.0 || mask == 0) continue;  // J_∅^+ = 0
        out += coeff * pseudo_inverse(JP);
    }
    return out;
}

Eigen::Matrix2d continuous_inverse_2(const Eigen::Matrix2d& J, double h1, double h2) {
    require_in_range("h_xf", h1, 0.0, 1.0);
    require_in_range("h_thetam", h2, 0.0, 1.0);
    Eigen::Matrix2d J1 = Eigen::Matrix2d::Zero(), J2 = Eigen::Matrix2d::Zero();
    J1.row(0) = J.row(0);
    J2.row(1) = J.row(1);
    Eigen::Matrix2d out = h1 * (1 - h2) * pseudo_inverse(J1) + (1 - h1) * h2 * pseudo_inverse(J2) +
                          h1 * h2 * pseudo_inverse(J);
    return out;
}

}  // namespace wvs
