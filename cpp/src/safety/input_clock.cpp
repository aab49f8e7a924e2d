#include "wheelchair_vs/safety/input_clock.hpp"

#include <cmath>

#include "wheelchair_vs/error.hpp"

namespace wvs {

const char* to_string(InputFreshness f) {
    switch (f) {
        case InputFreshness::Fresh: return "fresh";
        case InputFreshness::NoMessage: return "no_message";
        case InputFreshness::Old: return "old";
        case InputFreshness::BadStamp: return "bad_stamp";
        case InputFreshness::StampBackwards: return "stamp_backwards";
        case InputFreshness::StampAhead: return "stamp_ahead";
        case InputFreshness::StampBehind: return "stamp_behind";
    }
    return "?";
}

InputClock::InputClock(double timeout, double reanchor_time) : timeout_(timeout), reanchor_time_(reanchor_time) {
    require_positive("timeout", timeout);
    require_positive("reanchor_time", reanchor_time);
}

void InputClock::reset() {
    have_msg_ = have_stamp_ = anchored_ = have_candidate_ = false;
    fault_ = InputFreshness::Fresh;
    last_ = InputFreshness::NoMessage;
}

InputFreshness InputClock::update(double now, double received, std::optional<double> stamp) {
    // A receipt time the loop's clock has not reached yet is a clock fault of the loop: never fresh.
    if (std::isfinite(received) && std::isfinite(now) && received > now + 1e-9) return last_ = InputFreshness::BadStamp;
    const bool is_new = std::isfinite(received) && (!have_msg_ || received > last_received_);
    if (is_new) {
        have_msg_ = true;
        last_received_ = received;
        if (!stamp.has_value() && (have_stamp_ || fault_ == InputFreshness::BadStamp)) {
            // A stream that carried stamps and stops carrying them (a zero ROS stamp) lies as much as a NaN.
            fault_ = InputFreshness::BadStamp;
            have_candidate_ = false;
        } else if (stamp.has_value()) {
            const double s = *stamp;
            InputFreshness verdict = InputFreshness::Fresh;
            const double o = s - received;  // the source clock's offset to the loop's, plus the latency
            if (!std::isfinite(s)) {
                verdict = InputFreshness::BadStamp;
            } else if (have_stamp_ && s < last_stamp_) {
                verdict = InputFreshness::StampBackwards;
            } else if (!anchored_) {
                anchored_ = true;
                ref_offset_ = o;
            } else if (o - ref_offset_ > timeout_) {
                verdict = InputFreshness::StampAhead;
            } else if (o - ref_offset_ < -timeout_) {
                verdict = InputFreshness::StampBehind;
            }
            if (std::isfinite(s)) {
                have_stamp_ = true;
                last_stamp_ = s;
            }
            if (verdict == InputFreshness::Fresh) {
                fault_ = InputFreshness::Fresh;  // consistent with the anchor (again)
                have_candidate_ = false;
            } else {
                fault_ = verdict;
                // Re-anchoring: an offset that holds still, with stamps moving forward, for reanchor_time.
                const bool steady = verdict != InputFreshness::BadStamp && verdict != InputFreshness::StampBackwards &&
                                    have_candidate_ && std::abs(o - candidate_offset_) <= timeout_;
                if (!steady) {
                    have_candidate_ = verdict != InputFreshness::BadStamp;
                    candidate_offset_ = o;
                    candidate_since_ = received;
                } else if (received - candidate_since_ >= reanchor_time_) {
                    ref_offset_ = candidate_offset_;
                    fault_ = InputFreshness::Fresh;
                    have_candidate_ = false;
                }
            }
        }
    }
    if (fault_ != InputFreshness::Fresh) return last_ = fault_;
    if (!have_msg_) return last_ = InputFreshness::NoMessage;
    if (!std::isfinite(now) || now - last_received_ > timeout_) return last_ = InputFreshness::Old;
    return last_ = InputFreshness::Fresh;
}

}  // namespace wvs
