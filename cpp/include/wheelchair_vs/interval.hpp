// Activation interval and weight of eq (9):
//   h(x) = (1 - cos(π (x - s⁻)/(m⁻ - s⁻)))/2  for m⁻ <= x <= s⁻
//        = 0                                 for s⁻ <  x <  s⁺
//        = (1 - cos(π (x - s⁺)/(m⁺ - s⁺)))/2  for s⁺ <= x <= m⁺
//        = 1                                 otherwise (beyond the tolerated limits)
// with tolerated limits [m⁻, m⁺] and safe interval [s⁻, s⁺], m⁻ < s⁻ < s⁺ < m⁺.
#pragma once
#include <string>

namespace wvs {

struct Interval {
    double min = -1.0;       // tolerated lower limit m⁻
    double safe_min = -0.5;  // safe lower bound s⁻
    double safe_max = 0.5;   // safe upper bound s⁺
    double max = 1.0;        // tolerated upper limit m⁺

    // Throws wvs::Error naming `name` and all four bounds unless finite and strictly ordered.
    void validate(const std::string& name) const;

    // Activation weight h(x) of eq (9), in [0, 1]. x must be finite.
    double weight(double x) const;
};

}  // namespace wvs
