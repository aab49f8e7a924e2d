#include "wheelchair_vs/perception/segment_refiner.hpp"

#include <algorithm>
#include <cmath>

#include "wheelchair_vs/error.hpp"

namespace wvs {

void SegmentRefinerParams::validate() const {
    require_in_range("refiner half_width_px", half_width_px, 1.0, 20.0);
    require_in_range("refiner step_px", step_px, 0.5, 50.0);
    require_in_range("refiner max_move_px", max_move_px, 0.0, 50.0);
    require_in_range("refiner min_samples", min_samples, 2, 1e6);
}

namespace {

// Bilinear intensity at (x, y) (pixel centres at integers); false outside [0, w-1] x [0, h-1].
bool sample(const cv::Mat& img, double x, double y, double& out) {
    if (!(x >= 0.0 && y >= 0.0 && x <= img.cols - 1.0 && y <= img.rows - 1.0)) return false;
    const int x0 = std::min(static_cast<int>(x), img.cols - 2), y0 = std::min(static_cast<int>(y), img.rows - 2);
    const double ax = x - x0, ay = y - y0;
    const uchar* r0 = img.ptr<uchar>(y0);
    const uchar* r1 = img.ptr<uchar>(y0 + 1);
    out = (1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x0 + 1]) + ay * ((1 - ax) * r1[x0] + ax * r1[x0 + 1]);
    return true;
}

}  // namespace

void refine_segments(std::vector<LineSegment>& segments, const cv::Mat& image, double scale,
                     const SegmentRefinerParams& p) {
    p.validate();
    if (!p.enabled || segments.empty()) return;
    if (image.empty() || image.type() != CV_8UC1 || image.cols < 2 || image.rows < 2)
        throw Error("segment refiner: image must be non-empty 8-bit single channel");
    require_in_range("segment refiner scale", scale, 1e-3, 1e3);
    const int hw = static_cast<int>(std::lround(p.half_width_px));
    const int n_off = 2 * hw + 3;  // offsets -hw-1 .. hw+1
    std::vector<double> prof(static_cast<size_t>(n_off));
    std::vector<double> px, py, profiles, cx, cy;  // reused across segments
    for (LineSegment& s : segments) {
        // In the refinement image's pixels.
        const double x1 = (s.u1 + 0.5) * scale - 0.5, y1 = (s.v1 + 0.5) * scale - 0.5;
        const double x2 = (s.u2 + 0.5) * scale - 0.5, y2 = (s.v2 + 0.5) * scale - 0.5;
        const double len = std::hypot(x2 - x1, y2 - y1);
        if (len < 2.0 * p.step_px) continue;
        const double tx = (x2 - x1) / len, ty = (y2 - y1) / len, nx = -ty, ny = tx;
        const int n = std::max(3, static_cast<int>(0.8 * len / p.step_px));
        // Profiles across the segment; the polarity from the summed central differences at offset 0.
        px.clear();
        py.clear();
        profiles.clear();
        cx.clear();
        cy.clear();
        double polarity = 0.0;
        for (int k = 0; k < n; ++k) {
            const double a = 0.1 + 0.8 * k / (n - 1);
            const double x = x1 + a * (x2 - x1), y = y1 + a * (y2 - y1);
            bool inside = true;
            for (int j = 0; j < n_off && inside; ++j) {
                const double o = j - hw - 1;
                inside = sample(image, x + o * nx, y + o * ny, prof[static_cast<size_t>(j)]);
            }
            if (!inside) continue;
            polarity += prof[static_cast<size_t>(hw + 2)] - prof[static_cast<size_t>(hw)];
            profiles.insert(profiles.end(), prof.begin(), prof.end());
            cx.push_back(x);
            cy.push_back(y);
        }
        if (polarity == 0.0) continue;
        const double sign = polarity > 0 ? 1.0 : -1.0;
        for (size_t k = 0; k < cx.size(); ++k) {
            const double* q = &profiles[k * n_off];
            // g[j] = signed central difference at offset j - hw, j in [0, 2 hw].
            int best = -1;
            double gbest = 0.0;
            for (int j = 0; j <= 2 * hw; ++j) {
                const double gj = sign * (q[j + 2] - q[j]);
                if (gj > gbest) {
                    gbest = gj;
                    best = j;
                }
            }
            if (best <= 0 || best >= 2 * hw) continue;  // no peak inside the window
            const double gm = sign * (q[best + 1] - q[best - 1]), gp = sign * (q[best + 3] - q[best + 1]);
            const double den = gm - 2.0 * gbest + gp;
            if (den >= 0.0) continue;
            const double off = (best - hw) + 0.5 * (gm - gp) / den;
            px.push_back(cx[k] + off * nx);
            py.push_back(cy[k] + off * ny);
        }
        if (static_cast<int>(px.size()) < p.min_samples) continue;
        // Total least squares line through the edge points.
        double mx = 0, my = 0;
        for (size_t k = 0; k < px.size(); ++k) {
            mx += px[k];
            my += py[k];
        }
        mx /= static_cast<double>(px.size());
        my /= static_cast<double>(px.size());
        double sxx = 0, sxy = 0, syy = 0;
        for (size_t k = 0; k < px.size(); ++k) {
            const double dx = px[k] - mx, dy = py[k] - my;
            sxx += dx * dx;
            sxy += dx * dy;
            syy += dy * dy;
        }
        const double th = 0.5 * std::atan2(2.0 * sxy, sxx - syy);  // direction of largest spread
        double dx = std::cos(th), dy = std::sin(th);
        if (dx * tx + dy * ty < 0) {
            dx = -dx;
            dy = -dy;
        }
        const double t1 = (x1 - mx) * dx + (y1 - my) * dy, t2 = (x2 - mx) * dx + (y2 - my) * dy;
        const double e1x = mx + t1 * dx, e1y = my + t1 * dy, e2x = mx + t2 * dx, e2y = my + t2 * dy;
        if (std::hypot(e1x - x1, e1y - y1) > p.max_move_px || std::hypot(e2x - x2, e2y - y2) > p.max_move_px) continue;
        s.u1 = (e1x + 0.5) / scale - 0.5;
        s.v1 = (e1y + 0.5) / scale - 0.5;
        s.u2 = (e2x + 0.5) / scale - 0.5;
        s.v2 = (e2y + 0.5) / scale - 0.5;
    }
}

}  // namespace wvs
