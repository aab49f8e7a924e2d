#include "wheelchair_vs/perception/segment_classifier.hpp"

#include <cmath>

#include "wheelchair_vs/error.hpp"

namespace wvs {

ClassifiedSegments classify_segments(const std::vector<LineSegment>& segments, double vertical_tolerance_rad) {
    require_in_range("vertical_tolerance_rad", vertical_tolerance_rad, 1e-6, M_PI / 2 - 1e-6);
    ClassifiedSegments out;
    for (const auto& s : segments) {
        if (s.angle_from_vertical() < vertical_tolerance_rad)
            out.vertical.push_back(s);
        else
            out.non_vertical.push_back(s);
    }
    return out;
}

}  // namespace wvs
