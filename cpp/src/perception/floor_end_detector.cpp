#include "wheelchair_vs/perception/floor_end_detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "wheelchair_vs/error.hpp"

namespace wvs {

void FloorEndParams::validate() const {
    require_in_range("floor_end max_angle_from_horizontal_rad", max_angle_from_horizontal_rad, 0.0, M_PI / 4);
    require_in_range("floor_end min_coverage", min_coverage, 1e-3, 1.0);
    require_in_range("floor_end row_tolerance_px", row_tolerance_px, 0.0, 100.0);
    require_in_range("floor_end margin_px", margin_px, 0.0, 1000.0);
    require_in_range("floor_end min_below_vp_px", min_below_vp_px, 0.0, 1e4);
    require_in_range("floor_end min_wedge_px", min_wedge_px, 0.0, 1e4);
    require_finite("floor_end contrast", contrast);
    require_in_range("floor_end band_px", band_px, 1.0, 100.0);
}

namespace {

// u of the boundary line at row v (the boundary runs from the vanishing point down).
double u_at(const Boundary& b, double v) {
    const double dv = b.segment[3] - b.segment[1];
    if (std::abs(dv) < 1e-9) return b.segment[2];
    return b.segment[0] + (b.segment[2] - b.segment[0]) * (v - b.segment[1]) / dv;
}

}  // namespace

double detect_floor_end(const std::vector<LineSegment>& segments, double vp_u, double vp_v, const Boundaries& b,
                        const CameraModel& camera, const FloorEndParams& p, const cv::Mat* gray) {
    p.validate();
    (void)vp_u;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (!b.left.found && !b.right.found) return nan;
    auto wedge = [&](double v) {
        const double lo = b.left.found ? std::max(0.0, u_at(b.left, v)) : 0.0;
        const double hi = b.right.found ? std::min(camera.width - 1.0, u_at(b.right, v)) : camera.width - 1.0;
        return std::make_pair(lo, hi);
    };
    struct Piece {
        double v, lo, hi;
    };
    std::vector<Piece> pieces;
    for (const auto& s : segments) {
        if (s.angle_from_vertical() < M_PI / 2 - p.max_angle_from_horizontal_rad) continue;
        const double v = s.mid_v();
        if (v < vp_v + p.min_below_vp_px) continue;
        const auto [wl, wr] = wedge(v);
        if (wr - wl < p.min_wedge_px) continue;
        const double lo = std::min(s.u1, s.u2), hi = std::max(s.u1, s.u2);
        if (lo < wl - p.margin_px || hi > wr + p.margin_px) continue;
        pieces.push_back({v, std::max(lo, wl), std::min(hi, wr)});
    }
    std::sort(pieces.begin(), pieces.end(), [](const Piece& a, const Piece& c) { return a.v < c.v; });
    for (size_t i = 0; i < pieces.size(); ++i) {
        // The group of pieces whose rows lie within the tolerance of this one; coverage of their union.
        std::vector<std::pair<double, double>> iv;
        double vsum = 0.0;
        for (size_t j = 0; j < pieces.size(); ++j) {
            if (std::abs(pieces[j].v - pieces[i].v) > p.row_tolerance_px) continue;
            iv.emplace_back(pieces[j].lo, pieces[j].hi);
            vsum += pieces[j].v;
        }
        std::sort(iv.begin(), iv.end());
        double covered = 0.0, cur_lo = iv[0].first, cur_hi = iv[0].second;
        for (size_t k = 1; k < iv.size(); ++k) {
            if (iv[k].first > cur_hi) {
                covered += cur_hi - cur_lo;
                cur_lo = iv[k].first;
                cur_hi = iv[k].second;
            } else {
                cur_hi = std::max(cur_hi, iv[k].second);
            }
        }
        covered += cur_hi - cur_lo;
        const double v = vsum / static_cast<double>(iv.size());
        const auto [wl, wr] = wedge(v);
        if (wr - wl < p.min_wedge_px || covered < p.min_coverage * (wr - wl)) continue;
        if (gray && !gray->empty() && gray->type() == CV_8UC1) {
            // Mean intensity of the bands above and below, over the middle 80 % of the wedge.
            // Rows and columns in full-resolution pixels, read from the (possibly downscaled) image.
            const double sc = static_cast<double>(gray->cols) / camera.width;
            auto band_mean = [&](double v0, double v1) {
                double sum = 0.0;
                int n = 0;
                for (int r = static_cast<int>(std::ceil(v0)); r <= static_cast<int>(std::floor(v1)); ++r) {
                    const int gr = static_cast<int>(std::lround(sc * (r + 0.5) - 0.5));
                    if (r < 0 || r >= camera.height || gr < 0 || gr >= gray->rows) continue;
                    const auto [l, h] = wedge(r);
                    const int c0 = std::max(0, static_cast<int>(l + 0.1 * (h - l)));
                    const int c1 = std::min(camera.width - 1, static_cast<int>(h - 0.1 * (h - l)));
                    const uint8_t* row = gray->ptr<uint8_t>(gr);
                    for (int c = c0; c <= c1; ++c) {
                        const int gc = std::min(gray->cols - 1, static_cast<int>(std::lround(sc * (c + 0.5) - 0.5)));
                        sum += row[std::max(0, gc)];
                        ++n;
                    }
                }
                return n ? sum / n : std::numeric_limits<double>::quiet_NaN();
            };
            const double above = band_mean(v - 3.0 - p.band_px, v - 3.0);
            const double below = band_mean(v + 3.0, v + 3.0 + p.band_px);
            if (!(std::abs(above - below) > p.contrast)) continue;  // floor on both sides (or unknown)
        }
        return v;
    }
    return nan;
}

}  // namespace wvs
