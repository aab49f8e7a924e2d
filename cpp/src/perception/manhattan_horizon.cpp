#include "wheelchair_vs/perception/manhattan_horizon.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "wheelchair_vs/error.hpp"

namespace wvs {

void ManhattanHorizonParams::validate() const {
    require_in_range("manhattan bin_rad", bin_rad, 1e-4, 0.1);
    require_in_range("manhattan min_crossing_rad", min_crossing_rad, 0.0, M_PI / 4);
    require_in_range("manhattan rival_gap_rad", rival_gap_rad, 0.0, M_PI / 4);
}

double azimuth_gap(double a, double b) { return std::abs(std::remainder(a - b, M_PI)); }
double frame_gap(double a, double b) { return std::abs(std::remainder(a - b, M_PI / 2)); }

double ManhattanHorizon::azimuth(const Eigen::Vector3d& d) const {
    return std::remainder(std::atan2(d.dot(e2), d.dot(e1)), M_PI);
}

double ManhattanHorizon::support_at(const Eigen::Vector3d& d) const {
    if (!found || support.empty()) return 0.0;
    const int n = static_cast<int>(support.size());
    const double phi = std::fmod(azimuth(d) + 2.0 * M_PI, M_PI);
    return support[static_cast<int>(phi / M_PI * n) % n];
}

ManhattanHorizon estimate_manhattan_horizon(const std::vector<LineSegment>& segments, const Eigen::Vector3d& vertical,
                                            const CameraModel& camera, const ManhattanHorizonParams& p) {
    p.validate();
    ManhattanHorizon out;
    Eigen::Vector3d v = vertical.normalized();
    if (!v.allFinite()) v = Eigen::Vector3d(0, 1, 0);
    if (v.y() < 0) v = -v;
    out.vertical = v;
    const Eigen::Vector3d z(0, 0, 1);
    Eigen::Vector3d e1 = z - z.dot(v) * v;
    if (e1.norm() < 1e-6) return out;  // looking straight up or down: no horizon ahead
    e1.normalize();
    const Eigen::Vector3d e2 = v.cross(e1);

    const int n = std::max(4, static_cast<int>(std::lround(M_PI / p.bin_rad)));
    const int half = n / 2;
    std::vector<double> hist(n, 0.0);
    std::vector<std::pair<double, double>> crossings;  // (φ in [0, π), length)
    const double min_s = std::sin(p.min_crossing_rad);
    for (const auto& s : segments) {
        const Eigen::Vector3d p1(camera.x_of_u(s.u1), camera.y_of_v(s.v1), 1.0);
        const Eigen::Vector3d p2(camera.x_of_u(s.u2), camera.y_of_v(s.v2), 1.0);
        Eigen::Vector3d nrm = p1.cross(p2);
        const double nn = nrm.norm();
        if (nn < 1e-12) continue;
        nrm /= nn;
        const Eigen::Vector3d d = nrm.cross(v);
        const double sd = d.norm();  // sin of the crossing angle with the horizon
        if (sd < min_s) continue;
        double phi = std::atan2(d.dot(e2), d.dot(e1));  // undirected: fold into [0, π)
        phi = std::fmod(phi + 2.0 * M_PI, M_PI);
        const int k = static_cast<int>(phi / M_PI * n) % n;
        hist[k] += s.length();
        crossings.emplace_back(phi, s.length());
        out.voting_length += s.length();
    }
    if (out.voting_length <= 0.0) return out;
    // 5-tap binomial smoothing on the circle of azimuths (period π).
    std::vector<double> sm(n, 0.0);
    const double kern[5] = {1.0 / 16, 4.0 / 16, 6.0 / 16, 4.0 / 16, 1.0 / 16};
    for (int k = 0; k < n; ++k)
        for (int t = -2; t <= 2; ++t) sm[k] += kern[t + 2] * hist[((k + t) % n + n) % n];
    // The frame: φ* in [0, π/2) maximizing S(φ) + S(φ + π/2).
    int best = 0;
    double best_s = -1.0;
    for (int k = 0; k < half; ++k) {
        const double s2 = sm[k] + sm[(k + half) % n];
        if (s2 > best_s) {
            best_s = s2;
            best = k;
        }
    }
    // The axis nearer the optical axis (φ = 0 ≡ π) is forward.
    auto dist0 = [&](int k) { return std::min(k, n - k); };
    // The rival frame (see the header): frames repeat every π/2, so k and k + half are the same one.
    int rival = -1;
    double rival_s = 0.0;
    for (int k = 0; k < half; ++k) {
        if (frame_gap((k - best) * M_PI / n, 0.0) < p.rival_gap_rad) continue;  // bins apart first, as before
        const double s2 = sm[k] + sm[(k + half) % n];
        if (s2 > rival_s) {
            rival_s = s2;
            rival = k;
        }
    }
    out.frame_score = best_s / out.voting_length;
    out.rival_score = rival_s / out.voting_length;
    if (rival >= 0) {
        const int r = dist0(rival) <= dist0(rival + half) ? rival : rival + half;
        out.rival_azimuth = std::remainder((r + 0.5) * M_PI / n, M_PI);
    }
    const int a = best, b = (best + half) % n;
    const int kf = dist0(a) <= dist0(b) ? a : b;
    const int kl = kf == a ? b : a;
    double phi_f = (kf + 0.5) * M_PI / n;
    // Refinement: weighted mean of the crossings within 2° of the bin centre (differences folded mod π).
    double sw = 0.0, sd = 0.0;
    for (const auto& [phi, w] : crossings) {
        double dphi = std::remainder(phi - phi_f, M_PI);
        if (std::abs(dphi) > 2.0 * M_PI / 180.0) continue;
        sw += w;
        sd += w * dphi;
    }
    if (sw > 0) phi_f += sd / sw;
    phi_f = std::remainder(phi_f, M_PI);  // in [-π/2, π/2]: here within about [-π/4, π/4]
    out.e1 = e1;
    out.e2 = e2;
    out.support.resize(n);
    for (int k = 0; k < n; ++k) out.support[k] = sm[k] / out.voting_length;
    out.forward_azimuth = phi_f;
    out.forward = std::cos(phi_f) * e1 + std::sin(phi_f) * e2;
    if (out.forward.z() < 0) out.forward = -out.forward;
    out.lateral = v.cross(out.forward).normalized();
    out.forward_support = sm[kf] / out.voting_length;
    out.lateral_support = sm[kl] / out.voting_length;
    out.found = true;
    return out;
}

}  // namespace wvs
