#include "wheelchair_vs/sim/corridor_world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "wheelchair_vs/error.hpp"

namespace wvs::sim {

const char* to_string(Turn t) {
    switch (t) {
        case Turn::None: return "none";
        case Turn::Left: return "left";
        case Turn::Right: return "right";
    }
    return "?";
}

Turn turn_from_string(const std::string& s) {
    if (s == "none") return Turn::None;
    if (s == "left") return Turn::Left;
    if (s == "right") return Turn::Right;
    throw Error("turn = '" + s + "' must be one of none, left, right");
}

void CorridorSpec::validate() const {
    require_in_range("corridor width", width, 0.5, 4.0);
    require_in_range("corridor length", length, 2.0, 500.0);
    require_in_range("corridor start", start, -50.0, -0.5);
    require_in_range("corridor height", height, 1.9, 6.0);
    if (turn != Turn::None) require_in_range("corridor turn_length", turn_length, 1.0, 500.0);
    require_in_range("corridor door_spacing", door_spacing, 0.0, 1000.0);
    require_in_range("corridor poster_spacing", poster_spacing, 0.0, 1000.0);
    require_in_range("corridor skirting_height", skirting_height, 0.0, 0.5);
    require_in_range("corridor light_spacing", light_spacing, 0.5, 50.0);
    require_in_range("corridor lights_off", lights_off, 0.0, 1.0);
    require_positive("corridor lighting", lighting);
    for (const auto& w : walkers) {
        require_finite("walker x", w.x);
        require_finite("walker y", w.y);
        require_finite("walker vx", w.vx);
        require_finite("walker vy", w.vy);
        require_in_range("walker width", w.width, 0.1, 1.5);
        require_in_range("walker height", w.height, 0.3, 2.4);
        require_in_range("walker albedo", w.albedo, 0.0, 1.0);
    }
}

namespace {

// Doors and posters along one wall of length [a0, a1], seeded.
std::vector<Decal> place_decals(double a0, double a1, const CorridorSpec& spec, std::mt19937& rng) {
    std::vector<Decal> out;
    std::uniform_real_distribution<double> U(0.0, 1.0);
    if (spec.door_spacing > 0) {
        double a = a0 + 0.5 + spec.door_spacing * U(rng);
        while (a + 1.0 < a1 - 0.3) {
            Decal d;
            d.kind = Decal::Kind::Door;
            d.a0 = a;
            d.a1 = a + 0.9 + 0.2 * U(rng);
            d.b0 = 0.0;
            d.b1 = 2.05;
            d.albedo = 0.25 + 0.3 * U(rng);
            d.seed = static_cast<std::uint32_t>(rng());
            out.push_back(d);
            a = d.a1 + spec.door_spacing * (0.5 + U(rng));
        }
    }
    if (spec.poster_spacing > 0) {
        double a = a0 + 0.3 + spec.poster_spacing * U(rng);
        while (a + 1.0 < a1) {
            Decal d;
            d.kind = Decal::Kind::Poster;
            d.a0 = a;
            d.a1 = a + 0.5 + 0.4 * U(rng);
            d.b0 = 1.05 + 0.35 * U(rng);
            d.b1 = d.b0 + 0.6 + 0.4 * U(rng);
            d.albedo = 0.1 + 0.8 * U(rng);
            d.seed = static_cast<std::uint32_t>(rng());
            bool overlaps = false;
            for (const auto& o : out)
                if (o.kind == Decal::Kind::Door && d.a0 < o.a1 + 0.15 && o.a0 - 0.15 < d.a1) overlaps = true;
            if (!overlaps) out.push_back(d);
            a = d.a1 + spec.poster_spacing * (0.5 + U(rng));
        }
    }
    return out;
}

double reflect(double v, double lo, double hi) {
    const double range = hi - lo;
    if (range <= 0) return lo;
    double p = std::fmod(v - lo, 2.0 * range);
    if (p < 0) p += 2.0 * range;
    if (p > range) p = 2.0 * range - p;
    return lo + p;
}

double segment_distance(const std::array<double, 4>& s, double x, double y) {
    const double dx = s[2] - s[0], dy = s[3] - s[1];
    const double len2 = dx * dx + dy * dy;
    double t = len2 > 0 ? ((x - s[0]) * dx + (y - s[1]) * dy) / len2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    return std::hypot(x - (s[0] + t * dx), y - (s[1] + t * dy));
}

}  // namespace

CorridorWorld::CorridorWorld(const CorridorSpec& spec) : spec_(spec) {
    spec_.validate();
    build();
}

void CorridorWorld::build() {
    const CorridorSpec& s = spec_;
    std::mt19937 rng(s.seed);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    const double W = s.width, hw = W / 2, L = s.length, H = s.height;
    const bool turn = s.turn != Turn::None;
    const double sgn = s.turn == Turn::Right ? -1.0 : 1.0;  // side of the second leg
    const double Lend = turn ? L + W : L;                      // far end of the first leg's floor
    const double T = s.turn_length;

    auto wall_y = [&](double y, double x0, double x1, double shade) {
        Quad q;
        q.axis = 1; q.c = y; q.a0 = x0; q.a1 = x1; q.b0 = 0; q.b1 = H;
        q.surface = Surface::Wall; q.albedo = 0.72; q.shade = shade;
        q.seed = static_cast<std::uint32_t>(rng());
        q.decals = place_decals(x0, x1, s, rng);
        quads_.push_back(q);
        walls_.push_back({x0, y, x1, y});
    };
    auto wall_x = [&](double x, double y0, double y1, double shade, bool decals) {
        Quad q;
        q.axis = 0; q.c = x; q.a0 = std::min(y0, y1); q.a1 = std::max(y0, y1); q.b0 = 0; q.b1 = H;
        q.surface = Surface::Wall; q.albedo = 0.66; q.shade = shade;
        q.seed = static_cast<std::uint32_t>(rng());
        if (decals) q.decals = place_decals(q.a0, q.a1, s, rng);
        quads_.push_back(q);
        walls_.push_back({x, y0, x, y1});
    };
    auto flat = [&](Surface surf, double z, double x0, double x1, double y0, double y1) {
        Quad q;
        q.axis = 2; q.c = z; q.a0 = x0; q.a1 = x1; q.b0 = std::min(y0, y1); q.b1 = std::max(y0, y1);
        q.surface = surf; q.albedo = surf == Surface::Floor ? 0.42 : 0.85; q.shade = surf == Surface::Floor ? 1.0 : 0.45;
        q.seed = static_cast<std::uint32_t>(rng());
        quads_.push_back(q);
    };

    // First leg.
    flat(Surface::Floor, 0.0, s.start, Lend, -hw, hw);
    flat(Surface::Ceiling, H, s.start, Lend, -hw, hw);
    wall_y(-sgn * hw, s.start, Lend, 0.80);        // outer wall (right wall without a turn or for a left turn)
    wall_y(sgn * hw, s.start, L, 0.80);            // inner wall (stops at the turn)
    wall_x(s.start, -hw, hw, 0.65, false);          // back wall
    if (!turn) {
        wall_x(L, -hw, hw, 0.65, true);             // end wall, with a door
    } else {
        wall_x(L + W, -sgn * hw, sgn * (hw + T), 0.65, true);   // end wall of the first leg = outer wall of the second
        wall_x(L, sgn * hw, sgn * (hw + T), 0.65, true);        // inner wall of the second leg
        flat(Surface::Floor, 0.0, L, L + W, sgn * hw, sgn * (hw + T));
        flat(Surface::Ceiling, H, L, L + W, sgn * hw, sgn * (hw + T));
        wall_y(sgn * (hw + T), L, L + W, 0.80);      // far end of the second leg
    }
    if (turn) {
        // The inner wall segment of the first leg stops at x = L; nothing closes the opening.
    }

    // Ceiling lights and the illumination profile along each leg.
    auto make_lights = [&](double s_lo, double s_hi, std::vector<Light>& lights, std::vector<double>& prof,
                           double& s0) {
        for (double p = s_lo + s.light_spacing / 2; p < s_hi; p += s.light_spacing)
            lights.push_back({p, U(rng) >= s.lights_off});
        const double sigma = 0.5 * s.light_spacing;
        const double norm = sigma * std::sqrt(2.0 * M_PI) / s.light_spacing;  // sum of all-on Gaussians
        s0 = s_lo - 1.0;
        const int n = static_cast<int>((s_hi - s_lo + 2.0) / light_step_) + 2;
        prof.assign(static_cast<std::size_t>(n), 0.0);
        for (int i = 0; i < n; ++i) {
            const double p = s0 + i * light_step_;
            double sum = 0;
            for (const auto& l : lights)
                if (l.on) sum += std::exp(-0.5 * (p - l.s) * (p - l.s) / (sigma * sigma));
            prof[static_cast<std::size_t>(i)] = 0.3 + 0.7 * sum / norm;
        }
    };
    make_lights(s.start, Lend, lights1_, profile1_, s0_1_);
    if (turn) make_lights(hw, hw + T, lights2_, profile2_, s0_2_);
}

std::vector<Quad> CorridorWorld::people_at(double t) const {
    std::vector<Quad> out;
    const double hw = spec_.width / 2;
    for (std::size_t i = 0; i < spec_.walkers.size(); ++i) {
        const Walker& w = spec_.walkers[i];
        // Walk along x and leave the corridor at its ends (through a door at the end wall, say):
        // bouncing back would walk them through the chair.
        const double x = w.x + w.vx * t;
        if (x < spec_.start + 0.3 || x > spec_.length - 0.05) continue;
        Quad q;
        q.axis = 0;
        q.c = x;
        const double half = std::min(w.width / 2, hw - 0.05);
        const double y = reflect(w.y + w.vy * t, -hw + half, hw - half);
        q.a0 = y - half; q.a1 = y + half; q.b0 = 0; q.b1 = w.height;
        q.surface = Surface::Person;
        q.albedo = w.albedo;
        q.shade = 0.8;
        q.seed = static_cast<std::uint32_t>(i * 7919u + 17u);
        out.push_back(q);
    }
    return out;
}

CorridorAxis CorridorWorld::first_leg() const {
    CorridorAxis a;
    a.x = 0; a.y = 0; a.heading = 0; a.width = spec_.width;
    a.end = spec_.turn == Turn::None ? spec_.length : spec_.length + spec_.width;
    return a;
}

CorridorAxis CorridorWorld::second_leg() const {
    if (spec_.turn == Turn::None) throw Error("second_leg: the corridor has no turn");
    const double sgn = spec_.turn == Turn::Left ? 1.0 : -1.0;
    CorridorAxis a;
    a.x = spec_.length + spec_.width / 2;
    a.y = 0;
    a.heading = sgn * M_PI / 2;
    a.width = spec_.width;
    a.end = spec_.width / 2 + spec_.turn_length;
    return a;
}

CorridorAxis CorridorWorld::axis_at(double x, double y) const {
    return in_second_leg(x, y) ? second_leg() : first_leg();
}

double CorridorWorld::wall_distance(double x, double y) const {
    double d = std::numeric_limits<double>::infinity();
    for (const auto& s : walls_) d = std::min(d, segment_distance(s, x, y));
    const double hw = spec_.width / 2;
    const double x_end = spec_.turn == Turn::None ? spec_.length : spec_.length + spec_.width;
    const bool inside = (x > spec_.start && x < x_end && std::abs(y) < hw) ||
                        (in_second_leg(x, y) && std::abs(y) < hw + spec_.turn_length);
    return inside ? d : -d;
}

std::vector<std::array<double, 4>> CorridorWorld::wall_segments() const { return walls_; }

}  // namespace wvs::sim
