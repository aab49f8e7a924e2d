#include "wheelchair_vs/perception/corridor_width_memory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "wheelchair_vs/error.hpp"

namespace wvs {

void CorridorWidthMemoryParams::validate() const {
    require_in_range("width_memory_s", window_s, 0.0, 600.0);
    if (min_frames < 1 || min_frames > 10000)
        throw Error("width_memory_min_frames = " + std::to_string(min_frames) + " must be in [1, 10000]");
}

CorridorWidthMemory::CorridorWidthMemory(const CorridorWidthMemoryParams& params) : params_(params) {
    params_.validate();
}

void CorridorWidthMemory::observe(double t, double width_m) {
    if (params_.window_s <= 0.0 || !std::isfinite(t) || !std::isfinite(width_m) || width_m <= 0.0) return;
    if (!samples_.empty() && t < samples_.back().first) samples_.clear();  // time went back: a new sequence
    samples_.emplace_back(t, width_m);
    while (samples_.front().first < t - params_.window_s) samples_.pop_front();
}

int CorridorWidthMemory::frames(double t) const {
    if (params_.window_s <= 0.0 || !std::isfinite(t) || samples_.empty() || t < samples_.back().first) return 0;
    return static_cast<int>(std::count_if(samples_.begin(), samples_.end(),
                                          [&](const auto& s) { return s.first >= t - params_.window_s; }));
}

double CorridorWidthMemory::width(double t) const {
    const int n = frames(t);
    if (n < params_.min_frames) return std::numeric_limits<double>::quiet_NaN();
    std::vector<double> w;
    w.reserve(n);
    for (const auto& s : samples_)
        if (s.first >= t - params_.window_s) w.push_back(s.second);
    // Median (the mean of the two middle values for an even count).
    std::sort(w.begin(), w.end());
    const size_t m = w.size() / 2;
    return w.size() % 2 ? w[m] : 0.5 * (w[m - 1] + w[m]);
}

}  // namespace wvs
