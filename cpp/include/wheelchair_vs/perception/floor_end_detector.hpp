// Far end of the floor (the base of the wall that closes the corridor, or of an obstacle across it): the
// highest image row below the vanishing point where near-horizontal segments — grouped when their middles
// lie within `row_tolerance_px` of each other — cover at least `min_coverage` of the floor wedge between
// the wall/floor boundaries (an image side stands in for a missing boundary). Every segment of a group lies
// inside the wedge (within `margin_px`), so a line crossing the walls (a door's top, a ceiling tile) never
// counts. Used to bound the floor region (e.g. the CMU floor IoU); NaN when the floor runs to the
// vanishing point.
#pragma once
#include <vector>

#include <opencv2/core.hpp>

#include "wheelchair_vs/perception/boundary_detector.hpp"
#include "wheelchair_vs/camera_model.hpp"
#include "wheelchair_vs/perception/line_segment.hpp"

namespace wvs {

struct FloorEndParams {
    double max_angle_from_horizontal_rad = 12.0 * M_PI / 180.0;  // "near-horizontal", in [rad]
    double min_coverage = 0.6;      // share of the wedge width the group must cover, in (0, 1]
    double row_tolerance_px = 4.0;  // grouping of segments by the row of their middle, in [px]
    double margin_px = 12.0;        // how far a segment may stick out of the wedge, in [px]
    double min_below_vp_px = 8.0;   // rows just under the vanishing point are ignored, in [px]
    double min_wedge_px = 24.0;     // narrower wedges are ignored, in [px]
    double contrast = 15.0;         // above vs below mean intensity, in gray levels
    double band_px = 8.0;           // height of the bands compared above and below, in [px]

    void validate() const;  // throws wvs::Error naming the first bad field
};

// Row (rectified [px]) where the floor ends, or NaN. (vp_u, vp_v): vanishing point, rectified [px]; gray:
// the rectified image, full size or downscaled.
double detect_floor_end(const std::vector<LineSegment>& segments, double vp_u, double vp_v, const Boundaries& b,
                        const CameraModel& camera, const FloorEndParams& params = {}, const cv::Mat* gray = nullptr);

}  // namespace wvs
