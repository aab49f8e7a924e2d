// The simulated corridor: axis-aligned textured rectangles (floor, ceiling, walls, end walls) with
// skirting boards, doors and posters painted on the walls (real vertical edges), ceiling lights with a
// seeded share of them off (uneven lighting), an optional L-turn at the end of the first leg, and people
// walking through as occluding billboards (upright rectangles facing along the corridor, alpha-masked to a
// torso and a head).
//
// World frame (camera_pose.hpp): the first leg runs along +x from x = `start` (a back wall) to x = `length`;
// its walls are y = +width/2 (left) and y = -width/2 (right), its centre line y = 0. Without a turn the
// end wall is x = length. With a turn the first leg's outer wall continues to x = length + width (the end
// wall) and a second leg of `turn_length` leaves to the left (+y) or the right (-y), centre line
// x = length + width/2.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace wvs::sim {

enum class Turn { None, Left, Right };
const char* to_string(Turn t);
Turn turn_from_string(const std::string& s);

// What a rectangle is made of; selects its procedural texture.
enum class Surface : std::uint8_t { Floor, Ceiling, Wall, Person };

// A painted rectangle on a wall, in the wall's (a, b) coordinates (see Quad).
struct Decal {
    enum class Kind : std::uint8_t { Door, Poster } kind = Kind::Poster;
    double a0 = 0, a1 = 0;   // extent along the wall, in [m]
    double b0 = 0, b1 = 0;   // extent in height, in [m]
    double albedo = 0.5;     // base reflectance, in [0, 1]
    std::uint32_t seed = 0;  // texture variation
};

// An axis-aligned rectangle: the plane p[axis] = c, bounded along the two other axes (a, b):
//   axis 0 (x = c): a = y, b = z;  axis 1 (y = c): a = x, b = z;  axis 2 (z = c): a = x, b = y.
struct Quad {
    int axis = 2;
    double c = 0;                // plane coordinate, in [m]
    double a0 = 0, a1 = 0;       // bounds along a, in [m]
    double b0 = 0, b1 = 0;       // bounds along b, in [m]
    Surface surface = Surface::Floor;
    double albedo = 0.5;         // base reflectance, in [0, 1]
    double shade = 1.0;          // share of the ceiling light this orientation receives, in [0, 1]
    std::uint32_t seed = 0;      // texture variation
    std::vector<Decal> decals;   // doors and posters (walls only)
};

// One person walking in the first leg: bounces between its walls (y); along x walks on and is gone once
// past the end wall or the back wall (never turns back through the chair).
struct Walker {
    double x = 5.0;        // initial position along the first leg, in [m]
    double y = 0.0;        // initial lateral position, in [m]
    double vx = 1.2;       // walking velocity along x, in [m/s]
    double vy = 0.0;       // walking velocity along y, in [m/s]
    double width = 0.5;    // shoulder width, in [m]
    double height = 1.75;  // in [m]
    double albedo = 0.25;  // clothing reflectance, in [0, 1]
};

struct CorridorSpec {
    double width = 1.5;           // wall to wall, in [m]; validated in [1.0, 4.0]
    double length = 25.0;         // first leg, from x = 0 to the end wall or the turn, in [m]
    double start = -3.0;          // back wall behind the start, x, in [m]
    double height = 2.5;          // floor to ceiling, in [m]
    Turn turn = Turn::None;       // optional L-turn at the end of the first leg
    double turn_length = 8.0;     // second leg, in [m]
    double door_spacing = 7.0;    // mean distance between doors along a wall (0 = none), in [m]
    double poster_spacing = 5.0;  // mean distance between posters along a wall (0 = none), in [m]
    double skirting_height = 0.10;  // dark skirting board at the foot of the walls, in [m]
    double light_spacing = 3.0;   // ceiling lights along the centre line, in [m]
    double lights_off = 0.2;      // share of ceiling lights that are off, in [0, 1]
    double lighting = 1.0;        // overall light level (1 = nominal), > 0
    std::uint32_t seed = 1;       // door/poster/light placement and textures
    std::vector<Walker> walkers;  // people

    // Throws wvs::Error naming the first bad field.
    void validate() const;
};

// The centre line of one corridor leg: a point on it, its direction and the wall-to-wall width.
struct CorridorAxis {
    double x = 0.0;        // a point on the centre line, in [m]
    double y = 0.0;
    double heading = 0.0;  // direction of travel along the leg, in [rad]
    double width = 1.5;    // in [m]
    double end = 0.0;      // distance from (x, y) to the leg's far wall along heading, in [m]
};

class CorridorWorld {
public:
    explicit CorridorWorld(const CorridorSpec& spec);

    const CorridorSpec& spec() const { return spec_; }
    // Static geometry (floor, ceiling, walls with their decals).
    const std::vector<Quad>& quads() const { return quads_; }
    // The walkers' billboards at time t, in [s].
    std::vector<Quad> people_at(double t) const;
    // Relative illumination at a floor point (ceiling lights, some off), times spec.lighting.
    double illumination(double x, double y) const {
        if (in_second_leg(x, y)) return spec_.lighting * profile(profile2_, s0_2_, y < 0 ? -y : y);
        return spec_.lighting * profile(profile1_, s0_1_, x);
    }

    // The leg a floor point belongs to (the second leg once past the turn's inner corner).
    CorridorAxis axis_at(double x, double y) const;
    // The first leg's axis, and the second's (only with a turn).
    CorridorAxis first_leg() const;
    CorridorAxis second_leg() const;

    // Signed distance from a floor point to the nearest wall, in [m]: > 0 inside the corridor,
    // <= 0 on or beyond a wall (ignores people).
    double wall_distance(double x, double y) const;

    // Walls as floor-plan segments (x0, y0, x1, y1), for top-down maps.
    std::vector<std::array<double, 4>> wall_segments() const;

private:
    void build();
    CorridorSpec spec_;
    std::vector<Quad> quads_;
public:
    // A ceiling light of one leg: position along the leg's axis coordinate and whether it is on.
    struct Light {
        double s = 0.0;   // x (first leg) or |y| (second leg), in [m]
        bool on = true;
    };
    const std::vector<Light>& lights(int leg) const { return leg == 0 ? lights1_ : lights2_; }
    // Whether (x, y) lies in the second leg's floor area.
    bool in_second_leg(double x, double y) const {
        if (spec_.turn == Turn::None) return false;
        const double sy = spec_.turn == Turn::Left ? y : -y;
        return x >= spec_.length && x <= spec_.length + spec_.width && sy > spec_.width / 2;
    }

private:
    // Linear interpolation in an illumination table (inline: it runs once per pixel).
    double profile(const std::vector<double>& table, double s0, double s) const {
        if (table.empty()) return 1.0;
        double f = (s - s0) / light_step_;
        const double last = static_cast<double>(table.size() - 1);
        f = f < 0.0 ? 0.0 : (f > last ? last : f);
        const auto i = static_cast<std::size_t>(f);
        const std::size_t j = i + 1 < table.size() ? i + 1 : i;
        const double r = f - static_cast<double>(i);
        return table[i] * (1 - r) + table[j] * r;
    }
    std::vector<Light> lights1_, lights2_;
    std::vector<double> profile1_, profile2_;  // illumination profile along each leg, every light_step_
    double s0_1_ = 0.0, s0_2_ = 0.0;          // coordinate of the first sample of each profile, in [m]
    double light_step_ = 0.05;                // in [m]
    std::vector<std::array<double, 4>> walls_;
};

}  // namespace wvs::sim
