// The paper's feature overlay (Figs. 10, 15, 16), drawn on a BGR image in input pixels: the vanishing point
// cross and the median line, green when their activation weight is 0 (h_xf for the cross, h_θm for the line)
// and blue when it is > 0; the wall/floor boundaries in magenta; the θ_m limit lines (θ_m⁻, θ_m⁺ through the
// vanishing point) dashed in red; the x_f limits as short ticks at the top; a status line when not valid.
// A panel at the top left gives the numbers (x_f, θ_m and their weights h, then the caller's lines: command,
// force, safety state) and a legend at the bottom right says what each colour means. In the simulator, the
// ground truth of the same frame (its vanishing point and boundaries) is drawn in orange beside the measurement.
#pragma once
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "wheelchair_vs/perception/corridor_features.hpp"
#include "wheelchair_vs/interval.hpp"
#include "wheelchair_vs/perception/rectifier.hpp"

namespace wvs {

struct OverlayInput {
    CorridorFeatures features;    // vp and boundaries in input pixels
    double h_xf = 0.0;            // activation weight of x_f, in [0, 1]
    double h_theta = 0.0;         // activation weight of θ_m, in [0, 1]
    Interval xf_interval;         // normalized
    Interval theta_interval;      // in [rad]
    bool draw_limits = true;
    std::string status;           // printed in red when not empty
    std::vector<std::string> lines;  // the caller's numbers (u, ω, force, safety state), one per line
    bool legend = true;
    std::optional<CorridorFeatures> truth;  // the simulator's exact features of the frame, input pixels; none on a chair
};

// What the chair's loop knows beyond the perception: the weights h the supervisor's law used (the perception
// alone reports none), lines of text for the panel, and the simulator's ground truth. NaN weights: the result's own.
struct OverlayExtras {
    double h_xf = std::numeric_limits<double>::quiet_NaN();
    double h_theta = std::numeric_limits<double>::quiet_NaN();
    std::vector<std::string> lines;
    std::optional<CorridorFeatures> truth;  // drawn in orange (vanishing point, boundaries); none on a chair
    // W_cor the supervisor's law used (SafetyOutput.corridor_width_m), in [m]: the θ_m limits are drawn at it;
    // NaN: at the pipeline's own controller's width.
    double corridor_width_m = std::numeric_limits<double>::quiet_NaN();
};

// Draws on `bgr` (CV_8UC3, the input image size of the rectifier's camera).
void draw_overlay(cv::Mat& bgr, const OverlayInput& in, const Rectifier& rectifier);

// A BGR copy of `image` (8-bit gray or BGR, the size of the rectifier's camera) with the overlay drawn.
// Throws wvs::Error naming the image's size, type or channels when it does not fit.
cv::Mat overlay_copy(const cv::Mat& image, const OverlayInput& in, const Rectifier& rectifier);

}  // namespace wvs
