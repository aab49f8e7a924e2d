// Classification of segments into vertical and non-vertical (paper §4.1): the vanishing point is voted by
// the non-vertical ones, the wall/floor boundaries are found at the bottom ends of the vertical ones (§4.2).
#pragma once
#include <vector>

#include "wheelchair_vs/perception/line_segment.hpp"

namespace wvs {

struct ClassifiedSegments {
    std::vector<LineSegment> vertical;      // |angle to the image v axis| < tolerance
    std::vector<LineSegment> non_vertical;  // the others
};

// Throws wvs::Error unless 0 < vertical_tolerance_rad < π/2.
ClassifiedSegments classify_segments(const std::vector<LineSegment>& segments, double vertical_tolerance_rad);

}  // namespace wvs
