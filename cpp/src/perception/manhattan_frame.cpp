#include "wheelchair_vs/perception/manhattan_frame.hpp"

#include <algorithm>
#include <cmath>

#include "wheelchair_vs/error.hpp"

namespace wvs {

void ManhattanFrameParams::validate() const {
    require_in_range("frame forward_band_rad", forward_band_rad, 1e-5, 0.5);
    require_in_range("frame vertical_band_rad", vertical_band_rad, 1e-5, 0.5);
    require_in_range("frame lateral_band_rad", lateral_band_rad, 1e-5, 0.5);
    require_in_range("frame iterations", iterations, 1, 100);
    require_in_range("frame min_inliers", min_inliers, 2, 1e6);
    require_in_range("frame max_skew_rad", max_skew_rad, 0.0, M_PI / 2);
    require_in_range("frame max_shift_rad", max_shift_rad, 0.0, M_PI / 2);
}

namespace {

struct Circle {
    Eigen::Vector3d n;  // unit normal of the segment's plane
    double w;           // length, in [px]
};

// Columns lateral, vertical, forward: the rotation nearest [v × f, v, f] (polar decomposition).
Eigen::Matrix3d orthonormal_frame(const Eigen::Vector3d& f, const Eigen::Vector3d& v) {
    Eigen::Matrix3d M;
    M.col(0) = v.cross(f).normalized();
    M.col(1) = v;
    M.col(2) = f;
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
    if (R.determinant() < 0) {  // cannot happen for a near-orthogonal right-handed M; kept as a guard
        Eigen::Matrix3d U = svd.matrixU();
        U.col(2) = -U.col(2);
        R = U * svd.matrixV().transpose();
    }
    return R;
}

}  // namespace

ManhattanFrame refine_manhattan_frame(const std::vector<LineSegment>& segments, const CameraModel& cam,
                                      const Eigen::Vector3d& forward0, const Eigen::Vector3d& vertical0,
                                      const ManhattanFrameParams& p) {
    p.validate();
    ManhattanFrame out;
    const Eigen::Vector3d f0 = forward0.normalized(), v0 = vertical0.normalized();
    if (!f0.allFinite() || !v0.allFinite()) return out;
    if (std::asin(std::min(1.0, std::abs(f0.dot(v0)))) > p.max_skew_rad) return out;

    std::vector<Circle> circles;
    circles.reserve(segments.size());
    for (const LineSegment& s : segments) {
        const Eigen::Vector3d p1(cam.x_of_u(s.u1), cam.y_of_v(s.v1), 1.0);
        const Eigen::Vector3d p2(cam.x_of_u(s.u2), cam.y_of_v(s.v2), 1.0);
        const Eigen::Vector3d n = p1.cross(p2);
        const double nn = n.norm();
        if (nn < 1e-12) continue;
        circles.push_back({n / nn, s.length()});
    }
    const double sb[3] = {std::sin(p.lateral_band_rad), std::sin(p.vertical_band_rad), std::sin(p.forward_band_rad)};

    Eigen::Matrix3d R = orthonormal_frame(f0, v0);
    int count[3] = {0, 0, 0};
    double cost = 0.0, wsum = 0.0;
    // Assigns every circle to its nearest axis (in units of its band); accumulates the normal equations.
    auto assign = [&](const Eigen::Matrix3d& Rc, Eigen::Matrix3d* H, Eigen::Vector3d* g) {
        count[0] = count[1] = count[2] = 0;
        cost = wsum = 0.0;
        for (const Circle& c : circles) {
            const Eigen::Vector3d m = Rc.transpose() * c.n;
            int k = -1;
            double best = 1.0;
            for (int a = 0; a < 3; ++a) {
                const double ratio = std::abs(m[a]) / sb[a];
                if (ratio < best) {
                    best = ratio;
                    k = a;
                }
            }
            if (k < 0) continue;
            ++count[k];
            cost += c.w * m[k] * m[k];
            wsum += c.w;
            if (H) {
                const Eigen::Vector3d J = Eigen::Vector3d::Unit(k).cross(m);
                *H += c.w * J * J.transpose();
                *g += c.w * m[k] * J;
            }
        }
    };
    for (int it = 0; it < p.iterations; ++it) {
        Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
        Eigen::Vector3d g = Eigen::Vector3d::Zero();
        assign(R, &H, &g);
        if (count[1] < p.min_inliers || count[2] < p.min_inliers) return out;
        const Eigen::LDLT<Eigen::Matrix3d> ldlt(H);
        if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return out;
        const Eigen::Vector3d delta = -ldlt.solve(g);
        if (!delta.allFinite()) return out;
        const double th = delta.norm();
        if (th > 1e-15) R = R * Eigen::AngleAxisd(th, delta / th).toRotationMatrix();
        out.iterations = it + 1;
        if (th < 1e-9) break;
    }
    assign(R, nullptr, nullptr);
    if (count[1] < p.min_inliers || count[2] < p.min_inliers) return out;
    Eigen::Vector3d f = R.col(2), v = R.col(1);
    if (f.z() < 0) f = -f;
    if (v.y() < 0) v = -v;
    if (f.z() <= 1e-6) return out;
    if (std::acos(std::min(1.0, std::abs(f.dot(f0)))) > p.max_shift_rad) return out;
    out.found = true;
    out.forward = f;
    out.vertical = v;
    out.lateral = v.cross(f).normalized();
    out.lateral_inliers = count[0];
    out.vertical_inliers = count[1];
    out.forward_inliers = count[2];
    out.rms_rad = wsum > 0 ? std::sqrt(cost / wsum) : 0.0;
    return out;
}

}  // namespace wvs
