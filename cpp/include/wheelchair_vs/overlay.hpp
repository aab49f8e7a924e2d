// The paper's feature overlay (Figs. 10, 15, 16), drawn on a BGR image in input pixels: the vanishing point
// cross and the median line, green when their activation weight is 0 (h_xf for the cross, h_θm for the line)
// and blue when it is > 0; the wall/floor boundaries in magenta; the θ_m limit lines (θ_m⁻, θ_m⁺ through the
// vanishing point) dashed in red; the x_f limits as short ticks at the top; a status line when not valid.
#pragma once
#include <string>

#include <opencv2/core.hpp>

#include "wheelchair_vs/corridor_features.hpp"
#include "wheelchair_vs/interval.hpp"
#include "wheelchair_vs/rectifier.hpp"

namespace wvs {

struct OverlayInput {
    CorridorFeatures features;    // vp and boundaries in input pixels
    double h_xf = 0.0;            // activation weight of x_f, in [0, 1]
    double h_theta = 0.0;         // activation weight of θ_m, in [0, 1]
    Interval xf_interval;         // normalized
    Interval theta_interval;      // in [rad]
    bool draw_limits = true;
    std::string status;           // printed in red when not empty
};

// Draws on `bgr` (CV_8UC3, the input image size of the rectifier's camera).
void draw_overlay(cv::Mat& bgr, const OverlayInput& in, const Rectifier& rectifier);

}  // namespace wvs
