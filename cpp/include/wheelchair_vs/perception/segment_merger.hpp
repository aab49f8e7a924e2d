// Merging of LSD segments that belong to one straight line (paper §4.1, after [Sekkal 2013]): LSD breaks a
// line where the gradient changes (a door, a shadow); two segments are merged when their slopes agree
// and their extremities are close: angle difference <= max_angle_rad, each extremity of the shorter within
// max_offset_px of the longer's line, and a gap between the facing extremities <= max_gap_px. The merged
// segment spans the two farthest extremities, projected onto the longer segment's line.
#pragma once
#include <vector>

#include "wheelchair_vs/perception/line_segment.hpp"

namespace wvs {

struct SegmentMergerParams {
    double max_angle_rad = 0.035;  // slope tolerance, in [rad] (~2°)
    double max_offset_px = 2.0;    // extremity-to-line distance, in [px]
    double max_gap_px = 20.0;      // gap between the facing extremities along the line, in [px]

    void validate() const;  // throws wvs::Error naming the first bad field
};

// Merges until no pair qualifies. Output order: longest first.
std::vector<LineSegment> merge_segments(const std::vector<LineSegment>& segments,
                                        const SegmentMergerParams& params = {});

}  // namespace wvs
