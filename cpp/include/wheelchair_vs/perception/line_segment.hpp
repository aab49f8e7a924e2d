// A straight image segment between two extremities, in rectified full-resolution pixels.
// "Vertical" is measured against the image v axis: a camera rolled and pitched little (a wheelchair
// camera) sees the vertical edges of the corridor (door frames, wall corners) nearly parallel to it.
#pragma once
#include <cmath>

namespace wvs {

struct LineSegment {
    double u1 = 0.0, v1 = 0.0;  // first extremity, in [px]
    double u2 = 0.0, v2 = 0.0;  // second extremity, in [px]

    double length() const { return std::hypot(u2 - u1, v2 - v1); }  // in [px]
    // Unsigned angle between the segment and the image v axis, in [rad], in [0, π/2].
    double angle_from_vertical() const { return std::atan2(std::abs(u2 - u1), std::abs(v2 - v1)); }
    // Undirected orientation in the image, in [rad], in [0, π).
    double orientation() const {
        double o = std::atan2(v2 - v1, u2 - u1);
        if (o < 0) o += M_PI;
        return o >= M_PI ? o - M_PI : o;
    }
    double mid_u() const { return 0.5 * (u1 + u2); }  // in [px]
    double mid_v() const { return 0.5 * (v1 + v2); }  // in [px]
    // The extremity lower in the image (larger v), in [px].
    double bottom_u() const { return v2 > v1 ? u2 : u1; }
    double bottom_v() const { return v2 > v1 ? v2 : v1; }
    // Distance from (u, v) to the infinite line through the segment, in [px].
    double line_distance(double u, double v) const {
        const double len = length();
        if (len <= 0.0) return std::hypot(u - u1, v - v1);
        return std::abs((u2 - u1) * (v1 - v) - (u1 - u) * (v2 - v1)) / len;
    }
};

}  // namespace wvs
