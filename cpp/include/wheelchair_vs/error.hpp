// The one library exception. Every validation failure names the offending value.
#pragma once
#include <sstream>
#include <stdexcept>
#include <string>

namespace wvs {

// Raised for invalid parameters, non-finite inputs and degenerate geometry.
// Bound in Python as wheelchair_vs.WheelchairVsError, a subclass of ValueError.
class Error : public std::invalid_argument {
public:
    explicit Error(const std::string& what) : std::invalid_argument(what) {}
};

// Throws Error("<name> = <value> must be finite") unless value is finite.
void require_finite(const char* name, double value);

// Throws Error naming `name` and `value` unless lo <= value <= hi.
void require_in_range(const char* name, double value, double lo, double hi);

// Throws Error naming `name` and `value` unless value > 0 (and finite).
void require_positive(const char* name, double value);

}  // namespace wvs
