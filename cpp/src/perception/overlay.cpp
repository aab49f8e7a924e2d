#include "wheelchair_vs/perception/overlay.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "wheelchair_vs/error.hpp"

namespace wvs {

namespace {

const cv::Scalar kGreen(0, 200, 0), kBlue(255, 64, 0), kMagenta(255, 0, 255), kRed(0, 0, 255), kYellow(0, 220, 255),
    kOrange(0, 140, 255);

// Points of the line of normal angle θ through the normalized point (x0, y0), from it down to the image
// border, sampled in rectified pixels and mapped to input pixels (a straight line bends with distortion).
std::vector<cv::Point> median_like_line(double x0, double y0, double theta, const Rectifier& r) {
    const CameraModel& c = r.camera();
    const double u0 = c.u_of_x(x0), v0 = c.v_of_y(y0);
    const double du = -std::sin(theta) * c.fx, dv = std::cos(theta) * c.fy;  // direction, pointing down
    const double n = std::hypot(du, dv);
    double t = 4.0 * (c.width + c.height);  // far enough, then clip by sampling
    std::vector<cv::Point> pts;
    const int samples = 24;
    for (int k = 0; k <= samples; ++k) {
        const double s = t * k / samples;
        const cv::Point2d p = r.to_input({u0 + s * du / n, v0 + s * dv / n});
        if (p.y > c.height * 2 || p.x < -c.width || p.x > 2 * c.width) {
            pts.emplace_back(cvRound(p.x), cvRound(p.y));
            break;
        }
        pts.emplace_back(cvRound(p.x), cvRound(p.y));
    }
    return pts;
}

void dashed(cv::Mat& img, const std::vector<cv::Point>& pts, const cv::Scalar& color) {
    for (size_t i = 0; i + 1 < pts.size(); ++i) {
        const cv::Point2d a = pts[i], b = pts[i + 1];
        const double len = cv::norm(b - a);
        const int dashes = std::max(1, static_cast<int>(len / 10.0));
        for (int k = 0; k < dashes; k += 2) {
            const cv::Point2d p = a + (b - a) * (static_cast<double>(k) / dashes);
            const cv::Point2d q = a + (b - a) * (static_cast<double>(k + 1) / dashes);
            cv::line(img, p, q, color, 1, cv::LINE_AA);
        }
    }
}

std::string fixed(double v, int digits) {
    if (!std::isfinite(v)) return "-";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%+.*f", digits, v);
    return buf;
}

// A dark box behind text lines at (x, y), the top-left corner, scale s.
void text_box(cv::Mat& img, const std::vector<std::pair<std::string, cv::Scalar>>& lines, cv::Point at, double s) {
    if (lines.empty()) return;
    int w = 0, h = 0, base = 0;
    for (const auto& l : lines) {
        const cv::Size sz = cv::getTextSize(l.first, cv::FONT_HERSHEY_SIMPLEX, s, 1, &base);
        w = std::max(w, sz.width);
        h = std::max(h, sz.height + base);
    }
    const int pad = 4, step = h + 2;
    cv::Rect box(at.x, at.y, w + 2 * pad, step * static_cast<int>(lines.size()) + pad);
    box &= cv::Rect(0, 0, img.cols, img.rows);
    cv::Mat roi = img(box);
    roi.convertTo(roi, -1, 0.35, 0.0);  // darken what is behind the text
    for (size_t i = 0; i < lines.size(); ++i)
        cv::putText(img, lines[i].first, cv::Point(at.x + pad, at.y + pad + step * static_cast<int>(i) + h - base),
                    cv::FONT_HERSHEY_SIMPLEX, s, lines[i].second, 1, cv::LINE_AA);
}

// The numbers (top left) and the legend (bottom right).
void draw_panel(cv::Mat& bgr, const OverlayInput& in) {
    const cv::Scalar kWhite(235, 235, 235);
    const CorridorFeatures& f = in.features;
    std::vector<std::pair<std::string, cv::Scalar>> numbers = {
        {"x_f " + (f.valid_vp ? fixed(f.x_f, 3) : std::string("-")) + "   h_xf " + fixed(in.h_xf, 2),
         in.h_xf > 0 ? kBlue : kGreen},
        {"theta_m " + (f.valid_vp ? fixed(f.theta_m, 3) : std::string("-")) + " rad   h_th " + fixed(in.h_theta, 2),
         in.h_theta > 0 ? kBlue : kGreen},
    };
    for (const auto& l : in.lines) numbers.emplace_back(l, kWhite);
    const double s = bgr.cols >= 480 ? 0.45 : 0.35;
    text_box(bgr, numbers, cv::Point(4, 16), s);
    if (!in.legend) return;
    std::vector<std::pair<std::string, cv::Scalar>> legend = {
        {"green: feature safe (h = 0)", kGreen}, {"blue: assisting (h > 0)", kBlue},
        {"magenta: wall/floor boundary", kMagenta}, {"red: x_f ticks, theta_m limits", kRed}};
    if (in.truth) legend.emplace_back("orange: ground truth", kOrange);
    int w = 0, base = 0, h = 0;
    for (const auto& l : legend) {
        const cv::Size sz = cv::getTextSize(l.first, cv::FONT_HERSHEY_SIMPLEX, s, 1, &base);
        w = std::max(w, sz.width);
        h = std::max(h, sz.height + base);
    }
    const int rows = static_cast<int>(legend.size());
    text_box(bgr, legend, cv::Point(bgr.cols - w - 12, bgr.rows - rows * (h + 2) - 30), s);
}

// A boundary segment (x1, y1, x2, y2) in input pixels: straight in the rectified image, so sampled there and
// drawn bent by the lens.
void draw_boundary(cv::Mat& bgr, const std::array<double, 4>& s, const Rectifier& rectifier, const cv::Scalar& colour,
                   int thickness) {
    const cv::Point2d a = rectifier.to_rectified({s[0], s[1]}), b = rectifier.to_rectified({s[2], s[3]});
    std::vector<cv::Point> pts;
    const int samples = rectifier.is_identity() ? 1 : 24;
    for (int k = 0; k <= samples; ++k) {
        const cv::Point2d p = rectifier.to_input(a + (b - a) * (static_cast<double>(k) / samples));
        pts.emplace_back(cvRound(p.x), cvRound(p.y));
    }
    cv::polylines(bgr, pts, false, colour, thickness, cv::LINE_AA);
}

// A vanishing-point cross, 24 px wide, at `at` in input pixels.
void draw_cross(cv::Mat& bgr, const cv::Point2d& at, const cv::Scalar& colour, int thickness) {
    cv::line(bgr, at + cv::Point2d(-12, 0), at + cv::Point2d(12, 0), colour, thickness, cv::LINE_AA);
    cv::line(bgr, at + cv::Point2d(0, -12), at + cv::Point2d(0, 12), colour, thickness, cv::LINE_AA);
}

}  // namespace

void draw_overlay(cv::Mat& bgr, const OverlayInput& in, const Rectifier& rectifier) {
    if (bgr.empty() || bgr.type() != CV_8UC3) throw Error("overlay: image must be a non-empty 8-bit BGR image");
    const CorridorFeatures& f = in.features;
    const CameraModel& c = rectifier.camera();
    if (in.truth) {  // under the measurement: where they agree, the measurement is what shows
        const CorridorFeatures& t = *in.truth;
        if (t.valid_left) draw_boundary(bgr, t.left_boundary, rectifier, kOrange, 1);
        if (t.valid_right) draw_boundary(bgr, t.right_boundary, rectifier, kOrange, 1);
        if (t.valid_vp) draw_cross(bgr, {t.vp_u, t.vp_v}, kOrange, 1);
    }
    if (f.valid_left) draw_boundary(bgr, f.left_boundary, rectifier, kMagenta, 2);
    if (f.valid_right) draw_boundary(bgr, f.right_boundary, rectifier, kMagenta, 2);

    if (f.valid_vp) {
        if (in.draw_limits) {
            // x_f limits: ticks at the top of the image (rectified x = const, mapped).
            for (double x : {in.xf_interval.min, in.xf_interval.max}) {
                const cv::Point2d p = rectifier.to_input({c.u_of_x(x), 0.0});
                cv::line(bgr, cv::Point2d(p.x, 0), cv::Point2d(p.x, 12), kRed, 2);
            }
            if (std::isfinite(f.theta_m)) {
                for (double th : {in.theta_interval.min, in.theta_interval.max})
                    dashed(bgr, median_like_line(f.x_f, f.y_f, th, rectifier), kRed);
            }
        }
        if (std::isfinite(f.theta_m)) {
            const auto pts = median_like_line(f.x_f, f.y_f, f.theta_m, rectifier);
            cv::polylines(bgr, pts, false, in.h_theta > 0 ? kBlue : kGreen, 2, cv::LINE_AA);
        }
        draw_cross(bgr, {f.vp_u, f.vp_v}, in.h_xf > 0 ? kBlue : kGreen, 2);
    }
    if (!in.status.empty())
        cv::putText(bgr, in.status, cv::Point(8, bgr.rows - 10), cv::FONT_HERSHEY_SIMPLEX, 0.5, kYellow, 1,
                    cv::LINE_AA);
    draw_panel(bgr, in);
}

cv::Mat overlay_copy(const cv::Mat& image, const OverlayInput& in, const Rectifier& rectifier) {
    if (image.empty()) throw Error("image is empty");
    if (image.depth() != CV_8U) throw Error("overlay: image type " + std::to_string(image.type()) + " is not 8-bit");
    const CameraModel& cam = rectifier.camera();
    cam.require_image_size(image.cols, image.rows, "overlay: ");
    cv::Mat bgr;
    if (image.channels() == 1)
        cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
    else if (image.channels() == 3)
        bgr = image.clone();
    else
        throw Error("overlay: image must have 1 or 3 channels, not " + std::to_string(image.channels()));
    draw_overlay(bgr, in, rectifier);
    return bgr;
}

}  // namespace wvs
