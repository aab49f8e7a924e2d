#include "wheelchair_vs/interval.hpp"

#include <cmath>
#include <sstream>

#include "wheelchair_vs/error.hpp"

namespace wvs {

void Interval::validate(const std::string& name) const {
    const bool finite = std::isfinite(min) && std::isfinite(safe_min) && std::isfinite(safe_max) && std::isfinite(max);
    if (!finite || !(min < safe_min && safe_min < safe_max && safe_max < max)) {
        std::ostringstream os;
        os << name << " interval must be finite and ordered " << name << "_min < " << name << "_safe_min < " << name
           << "_safe_max < " << name << "_max, got " << name << "_min = " << min << ", " << name
           << "_safe_min = " << safe_min << ", " << name << "_safe_max = " << safe_max << ", " << name
           << "_max = " << max;
        throw Error(os.str());
    }
}

double Interval::weight(double x) const {
    require_finite("feature value", x);
    // eq (9): cosine ramps from the safe bounds out to the tolerated limits.
    if (x <= min || x >= max) return 1.0;
    if (x < safe_min) return 0.5 * (1.0 - std::cos(M_PI * (x - safe_min) / (min - safe_min)));
    if (x > safe_max) return 0.5 * (1.0 - std::cos(M_PI * (x - safe_max) / (max - safe_max)));
    return 0.0;
}

}  // namespace wvs
