// Sub-pixel re-localization of line segments on a finer image (after merging, before the vote).
//
// Why: LSD runs on the image downscaled by `processing_scale` (0.5) and smooths it again by its own
// `lsd_scale` (0.8), so a segment's line is the axis of a support region at 0.4 of the full resolution,
// good to about a pixel there: 2-3 px at full resolution, extrapolated over the hundreds of pixels from a
// segment to the vanishing point. Measured on YUD's in-frame photographs: LSD at full resolution lowered the
// forward error (median over the images left ok) from 0.98° to 0.66°, at more than twice the LSD time;
// re-fitting the half-resolution segments on the full-resolution gradient gives most of that for a fraction
// of a millisecond.
//
// Method: along the segment (from 10 % to 90 % of its length, every `step_px` of the refinement image), the
// intensity profile across it is sampled (bilinear) at integer offsets in [-half_width_px - 1,
// half_width_px + 1]; its central difference, signed by the segment's edge polarity (the sign of the summed
// differences at offset 0), peaks at the edge; a parabola through the peak and its neighbours gives the
// sub-pixel offset. The line is the total-least-squares fit of these edge points, the extremities the
// projections of the old ones on it. A segment keeps its old position when fewer than `min_samples` points
// peak inside the window or an extremity would move more than `max_move_px` (of the refinement image).
#pragma once
#include <vector>

#include <opencv2/core.hpp>

#include "wheelchair_vs/perception/line_segment.hpp"

namespace wvs {

struct SegmentRefinerParams {
    bool enabled = true;
    double half_width_px = 2.0;  // search across the segment, ± in refinement-image [px]
    double step_px = 3.0;        // sample spacing along the segment, in refinement-image [px]
    double max_move_px = 2.0;    // larger extremity moves keep the old segment, in refinement-image [px]
    int min_samples = 3;         // edge points needed for a fit

    void validate() const;  // throws wvs::Error naming the first bad field
};

// segments: in full-resolution rectified [px], refined in place. image: 8-bit gray, the rectified image at
// `scale` times the full resolution (1: full; 0.5: the processing image), pixel centres at integers.
void refine_segments(std::vector<LineSegment>& segments, const cv::Mat& image, double scale,
                     const SegmentRefinerParams& params = {});

}  // namespace wvs
