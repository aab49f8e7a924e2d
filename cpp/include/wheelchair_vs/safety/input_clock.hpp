// Freshness of one input stream (the camera, or the joystick), judged on the loop's own monotonic clock.
//
// Each tick the loop says when (on its clock) it received the stream's newest message, and the stamp the
// source put on it (the capture time of a frame, the header stamp of a Joy message), if any. The verdict:
//
//   fresh  <=>  now - received <= timeout                                  (receipt age, loop clock)
//          and  every message since the stream was (re)anchored had a consistent stamp.
//
// A stamp is consistent when it is finite, not earlier than the previous one, and its offset to the receipt
// time, o = stamp - received, has not moved from the stream's anchor o_ref by more than the timeout:
//
//   |o - o_ref| <= timeout.
//
// o - o_ref > timeout is a stamp running ahead of receipt (a clock jumped forward); o - o_ref < -timeout a
// message older than it looks (a latency spike, or a clock jumped back). The anchor is the first message's
// offset. Only the receipt time advances braking: a stamp can make an input stale, never fresh. A stream
// that carried stamps and then sends a message without one (a zero ROS stamp) is a bad stamp too.
//
// After an inconsistent stamp the stream stays stale until its offset has held still (within the timeout)
// for `reanchor_time` of receipt time, with stamps moving forward; then that offset is the new anchor (a
// camera driver restarted on another clock). The supervisor re-arms only after that and a neutral stick.
#pragma once
#include <optional>

namespace wvs {

enum class InputFreshness : int {
    Fresh = 0,
    NoMessage = 1,         // nothing received yet
    Old = 2,               // newest message received longer ago than the timeout
    BadStamp = 3,          // a non-finite stamp, or a receipt time that is not finite / in the future
    StampBackwards = 4,    // a stamp earlier than the one before
    StampAhead = 5,        // stamp - receipt grew by more than the timeout
    StampBehind = 6,       // stamp - receipt shrank by more than the timeout (an old message)
};

const char* to_string(InputFreshness f);

class InputClock {
public:
    // timeout, reanchor_time in [s] (> 0).
    InputClock(double timeout, double reanchor_time);

    // One tick. now, received: loop clock [s]; received may be non-finite (-inf: nothing received yet).
    // stamp: the source's stamp of that message [s], std::nullopt when the source gives none.
    // A message counts as new when `received` is later than the last one seen.
    InputFreshness update(double now, double received, std::optional<double> stamp);

    bool fresh() const { return last_ == InputFreshness::Fresh; }
    InputFreshness verdict() const { return last_; }
    // The anchor offset stamp - received, in [s] (0 before the first stamped message).
    double offset() const { return ref_offset_; }
    void reset();

private:
    double timeout_, reanchor_time_;
    bool have_msg_ = false;
    double last_received_ = 0.0;
    bool have_stamp_ = false;
    double last_stamp_ = 0.0;
    bool anchored_ = false;
    double ref_offset_ = 0.0;
    InputFreshness fault_ = InputFreshness::Fresh;  // the stamp fault that holds the stream stale, if any
    bool have_candidate_ = false;
    double candidate_offset_ = 0.0, candidate_since_ = 0.0;
    InputFreshness last_ = InputFreshness::NoMessage;
};

}  // namespace wvs
