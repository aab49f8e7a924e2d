#include "wheelchair_vs/sim/corridor_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "wheelchair_vs/error.hpp"

namespace wvs::sim {

void RenderSettings::validate() const {
    require_positive("render exposure", exposure);
    require_positive("render gamma", gamma);
    require_in_range("render vignetting", vignetting, 0.0, 0.99);
    require_in_range("render noise_sigma", noise_sigma, 0.0, 100.0);
    if (shading_step != 1 && shading_step != 2)
        throw Error("render shading_step = " + std::to_string(shading_step) + " must be 1 or 2");
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The two in-plane axes (a, b) of a quad whose normal is `axis`.
constexpr int kA[3] = {1, 0, 0};
constexpr int kB[3] = {2, 2, 1};

inline std::uint64_t splitmix(std::uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

// Uniform in [0, 1) from integer cell coordinates and a seed.
inline double hash01(std::int64_t i, std::int64_t j, std::uint32_t seed) {
    const std::uint64_t h = splitmix(static_cast<std::uint64_t>(i) * 0x100000001B3ull ^
                                     splitmix(static_cast<std::uint64_t>(j) ^ (static_cast<std::uint64_t>(seed) << 32)));
    return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

// std::floor without the libm call (it runs several times per pixel): exact for |x| < 2^63.
inline double fast_floor(double x) {
    const double t = static_cast<double>(static_cast<std::int64_t>(x));
    return t > x ? t - 1.0 : t;
}

// hash01 of every cell of size `cell` over one quad's [a0, a1] x [b0, b1], built once per frame, so that a pixel
// reads its cell's value instead of hashing it (several hashes per pixel were a third of the shading); a cell
// outside the table (none, for a hit on the quad) is hashed as before. Same values as hash01: same images.
class CellTable {
public:
    CellTable() = default;
    CellTable(double a0, double a1, double b0, double b1, double cell, std::uint32_t seed) : seed_(seed) {
        i0_ = static_cast<std::int64_t>(std::floor(a0 / cell));
        j0_ = static_cast<std::int64_t>(std::floor(b0 / cell));
        ni_ = static_cast<std::int64_t>(std::floor(a1 / cell)) - i0_ + 1;
        nj_ = static_cast<std::int64_t>(std::floor(b1 / cell)) - j0_ + 1;
        if (ni_ <= 0 || nj_ <= 0 || ni_ * nj_ > 4'000'000) { ni_ = nj_ = 0; return; }
        v_.resize(static_cast<std::size_t>(ni_ * nj_));
        for (std::int64_t i = 0; i < ni_; ++i)
            for (std::int64_t j = 0; j < nj_; ++j) v_[static_cast<std::size_t>(i * nj_ + j)] = hash01(i0_ + i, j0_ + j, seed);
    }
    double at(std::int64_t i, std::int64_t j) const {
        const std::int64_t di = i - i0_, dj = j - j0_;
        if (di >= 0 && di < ni_ && dj >= 0 && dj < nj_) return v_[static_cast<std::size_t>(di * nj_ + dj)];
        return hash01(i, j, seed_);
    }

private:
    std::int64_t i0_ = 0, j0_ = 0, ni_ = 0, nj_ = 0;
    std::uint32_t seed_ = 0;
    std::vector<double> v_;
};

// The cell tables of one quad: tiles and speckle (floor), speckle (walls, ceiling).
struct QuadCells {
    CellTable tile, speckle;
};

// Share of a pixel footprint `fp` (in [m]) covered by lines of half-width `hw` repeated every `period`.
inline double line_cover(double coord, double period, double hw, double fp) {
    if (fp >= period) return 2.0 * hw / period;
    const double f = coord / period;
    const double d = std::abs(f - fast_floor(f + 0.5)) * period;  // distance to the nearest line
    return std::clamp((hw + 0.5 * fp - d) / fp, 0.0, 1.0);
}

// Value noise of cell size `cell`, amplitude fading once the footprint exceeds the cell.
inline double speckle(double a, double b, double cell, double amp, double fp, const CellTable& cells) {
    if (fp > 2.0 * cell) return 0.0;
    const double fade = fp > cell ? (2.0 - fp / cell) : 1.0;
    const auto i = static_cast<std::int64_t>(fast_floor(a / cell));
    const auto j = static_cast<std::int64_t>(fast_floor(b / cell));
    return amp * fade * (cells.at(i, j) - 0.5);
}

// Smooth step across an edge at `edge` seen with footprint fp: 0 well below, 1 well above.
inline double step(double v, double edge, double fp) { return std::clamp((v - edge) / fp + 0.5, 0.0, 1.0); }

// 1 inside [lo, hi], 0 outside, antialiased over the footprint.
inline double box(double v, double lo, double hi, double fp) { return step(v, lo, fp) * (1.0 - step(v, hi, fp)); }

// Texture cell sizes, in [m].
constexpr double kFloorTile = 0.6, kFloorSpeckle = 0.04, kWallSpeckle = 0.05, kCeilingSpeckle = 0.3;

QuadCells make_cells(const Quad& q) {
    QuadCells c;
    switch (q.surface) {
        case Surface::Floor:
            c.tile = CellTable(q.a0, q.a1, q.b0, q.b1, kFloorTile, q.seed);
            c.speckle = CellTable(q.a0, q.a1, q.b0, q.b1, kFloorSpeckle, q.seed + 1);
            break;
        case Surface::Wall: c.speckle = CellTable(q.a0, q.a1, q.b0, q.b1, kWallSpeckle, q.seed); break;
        case Surface::Ceiling: c.speckle = CellTable(q.a0, q.a1, q.b0, q.b1, kCeilingSpeckle, q.seed); break;
        case Surface::Person: break;
    }
    return c;
}

double floor_albedo(const Quad& q, const QuadCells& cells, double a, double b, double fp) {
    const double tile = kFloorTile;
    const auto ti = static_cast<std::int64_t>(fast_floor(a / tile));
    const auto tj = static_cast<std::int64_t>(fast_floor(b / tile));
    double v = q.albedo + 0.08 * (cells.tile.at(ti, tj) - 0.5);
    v += speckle(a, b, kFloorSpeckle, 0.08, fp, cells.speckle);
    const double grout = std::max(line_cover(a, tile, 0.006, fp), line_cover(b, tile, 0.006, fp));
    return v * (1.0 - grout) + 0.22 * grout;
}

double decal_albedo(const Decal& d, double a, double b, double fp, double base) {
    const double m = box(a, d.a0, d.a1, fp) * box(b, d.b0, d.b1, fp);
    if (m <= 0) return base;
    double v;
    if (d.kind == Decal::Kind::Door) {
        const double frame = 0.06;
        const double inner = box(a, d.a0 + frame, d.a1 - frame, fp) * box(b, d.b0, d.b1 - frame, fp);
        const double ha = d.a0 + 0.82 * (d.a1 - d.a0);
        const double handle = box(a, ha, ha + 0.12, fp) * box(b, 0.98, 1.04, fp);
        v = 0.18 * (1 - inner) + inner * d.albedo;
        v = v * (1 - handle) + 0.08 * handle;
    } else {
        const double border = 0.03;
        const double inner = box(a, d.a0 + border, d.a1 - border, fp) * box(b, d.b0 + border, d.b1 - border, fp);
        // Blocks of colour inside the poster, 0.12 m rows and 0.2 m columns.
        const auto i = static_cast<std::int64_t>(fast_floor((a - d.a0) / 0.2));
        const auto j = static_cast<std::int64_t>(fast_floor((b - d.b0) / 0.12));
        const double block = fp < 0.12 ? 0.6 * hash01(i, j, d.seed) + 0.2 : 0.5;
        v = 0.9 * (1 - inner) + inner * (0.5 * d.albedo + 0.5 * block);
    }
    return base * (1 - m) + v * m;
}

double wall_albedo(const Quad& q, const QuadCells& cells, double a, double b, double fp, double skirting) {
    double v = q.albedo + speckle(a, b, kWallSpeckle, 0.04, fp, cells.speckle);
    // Decals come as runs of one kind (doors, then posters), each run in increasing a0 (place_decals): past the
    // first decal of a run that starts beyond a + fp, the rest of that run does too.
    const std::size_t n = q.decals.size();
    for (std::size_t k = 0; k < n; ++k) {
        const Decal& d = q.decals[k];
        if (a < d.a0 - fp) {
            while (k + 1 < n && q.decals[k + 1].kind == d.kind) ++k;
            continue;
        }
        if (a > d.a1 + fp) continue;
        v = decal_albedo(d, a, b, fp, v);
    }
    if (skirting > 0) {
        const double sk = 1.0 - step(b, skirting, fp);
        v = v * (1 - sk) + 0.16 * sk;
    }
    return v;
}

double ceiling_radiance(const Quad& q, const QuadCells& cells, const CorridorWorld& world, double x, double y,
                        double fp, double illum) {
    const double base = q.albedo * q.shade * illum + speckle(x, y, kCeilingSpeckle, 0.02, fp, cells.speckle);
    // Light panels 1.2 m x 0.6 m on the centre line of each leg.
    const bool second = world.in_second_leg(x, y);
    const auto& lights = world.lights(second ? 1 : 0);
    if (lights.empty()) return base;
    const double s = second ? std::abs(y) : x;
    const double across = second ? x - world.second_leg().x : y;
    const double spacing = world.spec().light_spacing;
    const double k = std::round((s - lights.front().s) / spacing);
    if (k < 0 || k >= static_cast<double>(lights.size())) return base;
    const auto& l = lights[static_cast<std::size_t>(k)];
    const double m = box(s, l.s - 0.6, l.s + 0.6, fp) * box(across, -0.3, 0.3, fp);
    if (m <= 0) return base;
    const double panel = l.on ? 1.4 * world.spec().lighting : 0.35 * illum;
    return base * (1 - m) + panel * m;
}

// Alpha mask and albedo of a walker billboard: legs, torso, head.
bool person_albedo(const Quad& q, double a, double b, double* albedo) {
    const double H = q.b1 - q.b0, Wd = q.a1 - q.a0;
    const double u = (a - q.a0) / Wd, v = (b - q.b0) / H;  // u across, v up
    if (v < 0.46) {
        const bool leg = (u > 0.12 && u < 0.44) || (u > 0.56 && u < 0.88);
        if (!leg) return false;
        *albedo = 0.12;
        return true;
    }
    if (v < 0.84) {
        if (u < 0.02 || u > 0.98) return false;
        *albedo = q.albedo;
        return true;
    }
    const double du = (u - 0.5) * Wd, dv = (v - 0.92) * H;
    if (du * du + dv * dv > 0.11 * 0.11) return false;
    *albedo = 0.5;
    return true;
}

struct Hit {
    double t = kInf;
    const Quad* quad = nullptr;
    double a = 0, b = 0;
    double albedo = 0;  // people only
};

// inv_d: 1 / d per axis (infinite for a zero component, which then never hits).
inline void intersect(const Quad& q, const double o[3], const double d[3], const double inv_d[3], Hit& best) {
    const double t = (q.c - o[q.axis]) * inv_d[q.axis];
    if (!(t > 1e-6) || t >= best.t) return;
    const double a = o[kA[q.axis]] + t * d[kA[q.axis]];
    if (a < q.a0 || a > q.a1) return;
    const double b = o[kB[q.axis]] + t * d[kB[q.axis]];
    if (b < q.b0 || b > q.b1) return;
    if (q.surface == Surface::Person) {
        double alb = 0;
        if (!person_albedo(q, a, b, &alb)) return;
        best.albedo = alb;
    }
    best.t = t;
    best.quad = &q;
    best.a = a;
    best.b = b;
}

double shade_hit(const CorridorWorld& world, const std::vector<QuadCells>& cells, const Hit& h, const double o[3],
                 const double d[3], double pix) {
    if (!h.quad) return 0.0;
    const Quad& q = *h.quad;
    static const QuadCells kNone;
    const std::ptrdiff_t qi = h.quad - world.quads().data();
    const QuadCells& c = qi >= 0 && qi < static_cast<std::ptrdiff_t>(cells.size()) ? cells[static_cast<std::size_t>(qi)]
                                                                                    : kNone;
    const double x = o[0] + h.t * d[0], y = o[1] + h.t * d[1];
    const double fp = std::min(h.t * pix / std::max(std::abs(d[q.axis]), 0.05), 5.0);
    const double illum = world.illumination(x, y);
    switch (q.surface) {
        case Surface::Floor: return floor_albedo(q, c, h.a, h.b, fp) * q.shade * illum;
        case Surface::Wall: return wall_albedo(q, c, h.a, h.b, fp, world.spec().skirting_height) * q.shade * illum;
        case Surface::Ceiling: return ceiling_radiance(q, c, world, x, y, fp, illum);
        case Surface::Person: return h.albedo * q.shade * illum;
    }
    return 0.0;
}

}  // namespace

namespace {

// Unit camera-frame rays (x, y, z interleaved) looking through the pixel positions `px` of `camera`'s
// distorted image: cv::undistortPoints of the camera's own model, then normalized.
std::vector<float> unit_rays(const CameraModel& camera, const std::vector<cv::Point2f>& px) {
    std::vector<cv::Point2f> und;
    if (camera.has_distortion()) {
        const cv::Matx33d K(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
        const cv::Mat D(1, camera.distortion_count(), CV_64F, const_cast<double*>(camera.dist.data()));
        const cv::TermCriteria stop(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 40, 1e-10);
        if (camera.fisheye)
            cv::fisheye::undistortPoints(px, und, K, D, cv::noArray(), cv::noArray(), stop);
        else
            cv::undistortPoints(px, und, K, D, cv::noArray(), cv::noArray(), stop);
    } else {
        und.resize(px.size());
        for (std::size_t i = 0; i < px.size(); ++i)
            und[i] = cv::Point2f(static_cast<float>(camera.x_of_u(px[i].x)), static_cast<float>(camera.y_of_v(px[i].y)));
    }
    std::vector<float> rays(3 * px.size());
    for (std::size_t i = 0; i < px.size(); ++i) {
        const double x = und[i].x, y = und[i].y;
        const double norm = std::sqrt(x * x + y * y + 1.0);
        rays[3 * i] = static_cast<float>(x / norm);
        rays[3 * i + 1] = static_cast<float>(y / norm);
        rays[3 * i + 2] = static_cast<float>(1.0 / norm);
    }
    return rays;
}

}  // namespace

CorridorRenderer::CorridorRenderer(const CameraModel& camera) : camera_(camera) {
    camera_.validate();
    const int W = camera_.width, H = camera_.height;
    const std::size_t n = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
    std::vector<cv::Point2f> px(n);
    for (int v = 0; v < H; ++v)
        for (int u = 0; u < W; ++u)
            px[static_cast<std::size_t>(v) * W + u] = cv::Point2f(static_cast<float>(u), static_cast<float>(v));
    rays_ = unit_rays(camera_, px);
    // Rays through the centres of the 2x2 blocks, (2i + 0.5, 2j + 0.5) in pixels, for shading_step 2.
    const int W2 = W / 2, H2 = H / 2;
    std::vector<cv::Point2f> px2(static_cast<std::size_t>(W2) * H2);
    for (int v = 0; v < H2; ++v)
        for (int u = 0; u < W2; ++u)
            px2[static_cast<std::size_t>(v) * W2 + u] =
                cv::Point2f(static_cast<float>(2 * u) + 0.5f, static_cast<float>(2 * v) + 0.5f);
    rays2_ = unit_rays(camera_, px2);
    vignette_.resize(n);
    const double rmax2 = 0.25 * (double(W) * W + double(H) * H);
    for (std::size_t i = 0; i < n; ++i) {
        const double du = px[i].x - camera_.cx, dv = px[i].y - camera_.cy;
        vignette_[i] = static_cast<float>(1.0 - (du * du + dv * dv) / rmax2);
    }
}

double CorridorRenderer::radiance(const CorridorWorld& world, const std::vector<Quad>& people, const CameraPose& pose,
                                  const Eigen::Vector3d& ray_cam, double* depth) const {
    const Eigen::Vector3d dw = pose.world_R_cam * ray_cam.normalized();
    const double o[3] = {pose.position.x(), pose.position.y(), pose.position.z()};
    const double d[3] = {dw.x(), dw.y(), dw.z()};
    const double inv_d[3] = {1.0 / d[0], 1.0 / d[1], 1.0 / d[2]};
    Hit h;
    for (const auto& q : world.quads()) intersect(q, o, d, inv_d, h);
    for (const auto& q : people) intersect(q, o, d, inv_d, h);
    if (depth) *depth = h.t;
    std::vector<QuadCells> cells;
    cells.reserve(world.quads().size());
    for (const auto& q : world.quads()) cells.push_back(make_cells(q));
    return shade_hit(world, cells, h, o, d, 1.0 / camera_.fx);
}

cv::Mat CorridorRenderer::render(const CorridorWorld& world, const std::vector<CameraPose>& poses, double t,
                                 const RenderSettings& settings) const {
    settings.validate();
    require_finite("render t", t);
    if (poses.empty()) throw Error("render: poses must not be empty");
    for (const auto& p : poses) {
        for (int i = 0; i < 3; ++i) require_finite("camera position", p.position[i]);
        for (int i = 0; i < 9; ++i) require_finite("camera rotation", p.world_R_cam.data()[i]);
    }
    const int W = camera_.width, H = camera_.height;
    const std::size_t n = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
    const std::vector<Quad> people = world.people_at(t);
    std::vector<const Quad*> all;
    for (const auto& q : world.quads()) all.push_back(&q);
    for (const auto& q : people) all.push_back(&q);

    std::vector<QuadCells> cells;
    cells.reserve(world.quads().size());
    for (const auto& q : world.quads()) cells.push_back(make_cells(q));

    // shading_step 2: shade the (W/2 x H/2) block centres, then interpolate the radiance to every pixel.
    const int step = settings.shading_step;
    const int SW = step == 2 ? W / 2 : W, SH = step == 2 ? H / 2 : H;
    const std::vector<float>& rays = step == 2 ? rays2_ : rays_;
    const std::size_t ns = static_cast<std::size_t>(SW) * static_cast<std::size_t>(SH);
    std::vector<float> acc(ns, 0.0f);
    const double pix = static_cast<double>(step) / camera_.fx;  // footprint of one shading sample
    for (const auto& pose : poses) {
        const Eigen::Matrix3d& R = pose.world_R_cam;
        const double o[3] = {pose.position.x(), pose.position.y(), pose.position.z()};
        // Rows in parallel over OpenCV's worker threads (cv::setNumThreads; 1 = this thread only).
        // Every pixel's value depends on its index only, so the frame is the same for any thread count.
        cv::parallel_for_(cv::Range(0, SH), [&](const cv::Range& rows) {
        const std::size_t i0 = static_cast<std::size_t>(rows.start) * static_cast<std::size_t>(SW);
        const std::size_t i1 = static_cast<std::size_t>(rows.end) * static_cast<std::size_t>(SW);
        for (std::size_t i = i0; i < i1; ++i) {
            const double cx = rays[3 * i], cy = rays[3 * i + 1], cz = rays[3 * i + 2];
            const double d[3] = {R(0, 0) * cx + R(0, 1) * cy + R(0, 2) * cz, R(1, 0) * cx + R(1, 1) * cy + R(1, 2) * cz,
                                 R(2, 0) * cx + R(2, 1) * cy + R(2, 2) * cz};
            const double inv_d[3] = {1.0 / d[0], 1.0 / d[1], 1.0 / d[2]};
            Hit h;
            for (const Quad* q : all) intersect(*q, o, d, inv_d, h);
            acc[i] += static_cast<float>(shade_hit(world, cells, h, o, d, pix));
        }
        }, 8);
    }

    if (step == 2) {
        // Block centre i sits at pixel 2i + 0.5, where cv::resize's bilinear INTER_LINEAR puts it too.
        cv::Mat small(SH, SW, CV_32F, acc.data()), full;
        cv::resize(small, full, cv::Size(W, H), 0, 0, cv::INTER_LINEAR);
        acc.assign(full.ptr<float>(), full.ptr<float>() + n);
    }

    // Tone map through a look-up table: 255 (gain L)^gamma, then noise.
    constexpr int kLut = 4096;
    static thread_local std::vector<float> lut;
    lut.resize(kLut + 1);
    for (int k = 0; k <= kLut; ++k) lut[k] = static_cast<float>(255.0 * std::pow(double(k) / kLut, settings.gamma));
    const double gain = settings.exposure / static_cast<double>(poses.size());
    std::uint64_t seed = splitmix(settings.noise_seed ^ splitmix(static_cast<std::uint64_t>(std::llround(t * 1e6))) ^
                                  splitmix(static_cast<std::uint64_t>(std::llround(poses.back().position.x() * 1e6))));
    cv::Mat out(H, W, CV_8UC1);
    const double sigma = settings.noise_sigma;
    const double vig = settings.vignetting;
    for (std::size_t i = 0; i < n; ++i) {
        const double v = gain * acc[i] * (1.0 - vig * (1.0 - vignette_[i]));
        const int k = static_cast<int>(std::clamp(v, 0.0, 1.0) * kLut);
        double g = lut[static_cast<std::size_t>(k)];
        if (sigma > 0) {
            // Irwin-Hall approximation of a unit Gaussian from four 16-bit uniforms.
            const std::uint64_t r = splitmix(seed + i);
            const double s = double(r & 0xFFFF) + double((r >> 16) & 0xFFFF) + double((r >> 32) & 0xFFFF) +
                             double((r >> 48) & 0xFFFF);
            g += sigma * (s / 65535.0 - 2.0) * 1.7320508075688772;
        }
        out.data[i] = static_cast<std::uint8_t>(g <= 0.0 ? 0 : (g >= 255.0 ? 255 : static_cast<int>(g + 0.5)));
    }
    return out;
}

}  // namespace wvs::sim
