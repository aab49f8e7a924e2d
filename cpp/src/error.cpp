#include "wheelchair_vs/error.hpp"

#include <cmath>

namespace wvs {

void require_finite(const char* name, double value) {
    if (!std::isfinite(value)) {
        std::ostringstream os;
        os << name << " = " << value << " must be finite";
        throw Error(os.str());
    }
}

void require_in_range(const char* name, double value, double lo, double hi) {
    require_finite(name, value);
    if (value < lo || value > hi) {
        std::ostringstream os;
        os << name << " = " << value << " must lie in [" << lo << ", " << hi << "]";
        throw Error(os.str());
    }
}

void require_positive(const char* name, double value) {
    require_finite(name, value);
    if (!(value > 0.0)) {
        std::ostringstream os;
        os << name << " = " << value << " must be > 0";
        throw Error(os.str());
    }
}

}  // namespace wvs
