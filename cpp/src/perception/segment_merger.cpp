#include "wheelchair_vs/perception/segment_merger.hpp"

#include <algorithm>
#include <cmath>

#include "wheelchair_vs/error.hpp"

namespace wvs {

void SegmentMergerParams::validate() const {
    require_in_range("merger max_angle_rad", max_angle_rad, 0.0, M_PI / 4);
    require_finite("merger max_offset_px", max_offset_px);
    require_finite("merger max_gap_px", max_gap_px);
    if (max_offset_px < 0) throw Error("merger max_offset_px = " + std::to_string(max_offset_px) + " must be >= 0");
    if (max_gap_px < 0) throw Error("merger max_gap_px = " + std::to_string(max_gap_px) + " must be >= 0");
}

namespace {

// Angle between the two undirected segments, in [rad], in [0, π/2].
double angle_between(const LineSegment& a, const LineSegment& b) {
    const double ta = std::atan2(a.v2 - a.v1, a.u2 - a.u1), tb = std::atan2(b.v2 - b.v1, b.u2 - b.u1);
    double d = std::fmod(std::abs(ta - tb), M_PI);
    return std::min(d, M_PI - d);
}

// Merges b into a (a the longer) when slope and extremities agree; returns false otherwise.
bool try_merge(const LineSegment& a, const LineSegment& b, const SegmentMergerParams& p, LineSegment& merged) {
    if (angle_between(a, b) > p.max_angle_rad) return false;
    if (a.line_distance(b.u1, b.v1) > p.max_offset_px || a.line_distance(b.u2, b.v2) > p.max_offset_px) return false;
    const double len = a.length();
    if (len <= 0) return false;
    const double du = (a.u2 - a.u1) / len, dv = (a.v2 - a.v1) / len;
    // Positions along a's line: a spans [0, len].
    const double t1 = (b.u1 - a.u1) * du + (b.v1 - a.v1) * dv;
    const double t2 = (b.u2 - a.u1) * du + (b.v2 - a.v1) * dv;
    const double bmin = std::min(t1, t2), bmax = std::max(t1, t2);
    const double gap = std::max(bmin - len, 0.0 - bmax);  // > 0 when disjoint
    if (gap > p.max_gap_px) return false;
    const double lo = std::min(0.0, bmin), hi = std::max(len, bmax);
    merged = LineSegment{a.u1 + lo * du, a.v1 + lo * dv, a.u1 + hi * du, a.v1 + hi * dv};
    return true;
}

}  // namespace

std::vector<LineSegment> merge_segments(const std::vector<LineSegment>& segments, const SegmentMergerParams& params) {
    params.validate();
    std::vector<LineSegment> segs = segments;
    // Candidates are looked up by slope: segments sorted by their angle in [0, π), only those within
    // max_angle_rad (with wrap-around at π) are tested, so a pass costs O(n log n + n k), not O(n²).
    bool changed = true;
    while (changed) {
        changed = false;
        const size_t n = segs.size();
        std::vector<double> ang(n), len(n);
        for (size_t i = 0; i < n; ++i) {
            double a = std::atan2(segs[i].v2 - segs[i].v1, segs[i].u2 - segs[i].u1);
            if (a < 0) a += M_PI;
            if (a >= M_PI) a -= M_PI;
            ang[i] = a;
            len[i] = segs[i].length();
        }
        std::vector<size_t> by_angle(n), by_length(n);
        for (size_t i = 0; i < n; ++i) by_angle[i] = by_length[i] = i;
        std::sort(by_angle.begin(), by_angle.end(), [&](size_t a, size_t b) { return ang[a] < ang[b]; });
        std::sort(by_length.begin(), by_length.end(), [&](size_t a, size_t b) { return len[a] > len[b]; });
        std::vector<double> sorted_ang(n);
        for (size_t k = 0; k < n; ++k) sorted_ang[k] = ang[by_angle[k]];
        std::vector<bool> gone(n, false);
        const double tol = params.max_angle_rad;
        auto visit = [&](size_t i, double lo, double hi) {
            auto first = std::lower_bound(sorted_ang.begin(), sorted_ang.end(), lo);
            auto last = std::upper_bound(sorted_ang.begin(), sorted_ang.end(), hi);
            for (auto it = first; it < last; ++it) {
                const size_t j = by_angle[static_cast<size_t>(it - sorted_ang.begin())];
                if (j == i || gone[j]) continue;
                if (len[j] > len[i] || (len[j] == len[i] && j < i)) continue;  // the longer absorbs the shorter
                LineSegment m;
                if (try_merge(segs[i], segs[j], params, m)) {
                    segs[i] = m;
                    gone[j] = true;
                    changed = true;
                }
            }
        };
        for (size_t i : by_length) {
            if (gone[i]) continue;
            visit(i, ang[i] - tol, ang[i] + tol);
            if (ang[i] - tol < 0) visit(i, ang[i] - tol + M_PI, M_PI);
            if (ang[i] + tol >= M_PI) visit(i, 0.0, ang[i] + tol - M_PI);
        }
        std::vector<LineSegment> kept;
        kept.reserve(n);
        for (size_t i = 0; i < n; ++i)
            if (!gone[i]) kept.push_back(segs[i]);
        segs.swap(kept);
    }
    std::sort(segs.begin(), segs.end(),
              [](const LineSegment& x, const LineSegment& y) { return x.length() > y.length(); });
    return segs;
}

}  // namespace wvs
