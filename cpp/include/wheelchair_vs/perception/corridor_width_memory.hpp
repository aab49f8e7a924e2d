// The corridor's width as the last frames measured it, to infer a boundary that is hidden (paper §6.1: "the
// width of the corridor W_cor can be estimated online during the feature extraction process").
//
// A frame with both boundaries measures the width (paper-notes item 2, a level camera turned by ψ, x_f = tan ψ):
//   w = h |tan θ_l - tan θ_r| cos ψ                                                     in [m]
// A frame with one boundary infers the other from a width W (feature_extractor.hpp):
//   tan θ_r = tan θ_l - W / (h cos ψ)   (or tan θ_l = tan θ_r + W / (h cos ψ))
// and θ_m (eq 5) follows from both. Until 2026-12-24 W was always the configured W_cor. A chair drives through
// corridors of other widths than the one configured (the width check lets |w - W_cor| reach width_tolerance
// W_cor = 0.9 m at the defaults), and with W_cor off by ΔW a one-boundary frame puts the chair ΔW / 2 off the
// centre it measured on the frame before with both boundaries: on a frame where a person hides one wall, θ_m
// jumps and the law acts on the jump. With the memory W is the median width of the valid two-boundary frames of
// the last `window_s` seconds, when there are at least `min_frames` of them, and the configured W_cor
// otherwise (at start, after a reset, after window_s without both boundaries).
//
// Only the inference uses it: the integrity width check (corridor_check.hpp) always compares with the configured
// W_cor, so a frame is valid, or not, exactly as without the memory, and a remembered width is one the check
// accepted (when it is on). Frames are observed in time order; a time that goes back (a new sequence, a replayed
// file) clears the memory, as it resets the temporal filter.
#pragma once
#include <deque>
#include <utility>

namespace wvs {

struct CorridorWidthMemoryParams {
    double window_s = 3.0;  // how long a measured width is remembered, in [s]; 0: off (always W_cor)
    int min_frames = 3;     // two-boundary frames within the window needed to use their median, >= 1

    void validate() const;  // throws wvs::Error naming the bad field
};

class CorridorWidthMemory {
public:
    explicit CorridorWidthMemory(const CorridorWidthMemoryParams& params = {});

    // A valid frame with both boundaries at time t [s] measured width_m [m]. A non-finite t or width, or a
    // width <= 0, is not remembered; a t before the last one observed clears the memory first.
    void observe(double t, double width_m);
    // The median of the widths observed in [t - window_s, t], in [m]; NaN when fewer than min_frames (or off,
    // or t not finite). A t before the last observed one sees nothing (NaN).
    double width(double t) const;
    // Frames within the window at t (for reports and tests).
    int frames(double t) const;
    void reset() { samples_.clear(); }

    const CorridorWidthMemoryParams& params() const { return params_; }

private:
    CorridorWidthMemoryParams params_;
    std::deque<std::pair<double, double>> samples_;  // (t [s], width [m]), oldest first
};

}  // namespace wvs
