#include "wheelchair_vs/perception/vanishing_point_estimator.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "wheelchair_vs/error.hpp"

namespace wvs {

void VanishingPointParams::validate() const {
    require_in_range("vp bin_rad", bin_rad, 1e-4, 0.1);
    require_in_range("vp search_margin", search_margin, 0.0, 5.0);
    require_in_range("vp horizon_sigma_rad", horizon_sigma_rad, 0.0, M_PI);
    require_in_range("vp vertical_inlier_rad", vertical_inlier_rad, 1e-5, 0.5);
    require_in_range("vp max_tilt_rad", max_tilt_rad, 0.0, M_PI / 2);
    require_in_range("vp inlier_rad", inlier_rad, 1e-5, 0.5);
    require_in_range("vp refine_iterations", refine_iterations, 0, 100);
    require_in_range("vp min_inliers", min_inliers, 2, 1e6);
    require_in_range("vp min_confidence", min_confidence, 0.0, 1.0);
    require_in_range("vp min_distinct_directions", min_distinct_directions, 0, 1e6);
    require_in_range("vp distinct_direction_rad", distinct_direction_rad, 0.0, 0.5);
    require_in_range("vp alpha_f", alpha_f, 0.0, 0.999);
    require_in_range("vp gate_rad", gate_rad, 0.0, M_PI);
    require_in_range("vp outside_gate_weight", outside_gate_weight, 1e-6, 1.0);
    require_in_range("vp outside_image_weight", outside_image_weight, 1e-6, 1.0);
    require_in_range("vp max_held_frames", max_held_frames, 0, 1e6);
    require_in_range("vp min_confirmed_frames", min_confirmed_frames, 1, 1e6);
    frame.validate();
}

namespace {

struct GreatCircle {
    Eigen::Vector3d n;  // unit normal of the plane through the camera centre and the segment
    double w;           // weight: length, in [px]
    size_t index;       // of the segment it comes from
};

std::vector<GreatCircle> great_circles(const std::vector<LineSegment>& segs, const CameraModel& cam) {
    std::vector<GreatCircle> out;
    out.reserve(segs.size());
    for (size_t i = 0; i < segs.size(); ++i) {
        const LineSegment& s = segs[i];
        const Eigen::Vector3d p1(cam.x_of_u(s.u1), cam.y_of_v(s.v1), 1.0);
        const Eigen::Vector3d p2(cam.x_of_u(s.u2), cam.y_of_v(s.v2), 1.0);
        Eigen::Vector3d n = p1.cross(p2);
        const double nn = n.norm();
        if (nn < 1e-12) continue;
        out.push_back({n / nn, s.length(), i});
    }
    return out;
}

// d minimizing Σ w (n·d)² over the circles with |n·d| < sin(band), iterated from d0.
Eigen::Vector3d refine(const std::vector<GreatCircle>& circles, Eigen::Vector3d d, double band, int iterations,
                       std::vector<bool>* inlier, int* count) {
    const double s = std::sin(band);
    for (int it = 0; it < std::max(iterations, 1); ++it) {
        Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
        int k = 0;
        for (const auto& c : circles) {
            if (std::abs(c.n.dot(d)) < s) {
                M += c.w * c.n * c.n.transpose();
                ++k;
            }
        }
        if (k < 2 || iterations == 0) break;
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M);
        Eigen::Vector3d dn = es.eigenvectors().col(0);
        if (dn.dot(d) < 0) dn = -dn;
        d = dn.normalized();
    }
    if (inlier) inlier->assign(circles.size(), false);
    int k = 0;
    for (size_t i = 0; i < circles.size(); ++i) {
        if (std::abs(circles[i].n.dot(d)) < s) {
            if (inlier) (*inlier)[i] = true;
            ++k;
        }
    }
    if (count) *count = k;
    return d;
}

}  // namespace

VanishingPointEstimator::VanishingPointEstimator(const CameraModel& camera, const VanishingPointParams& params)
    : camera_(camera), params_(params) {
    camera_.validate();
    params_.validate();
    const double mw = params_.search_margin * camera_.width, mh = params_.search_margin * camera_.height;
    a_min_ = std::atan(camera_.x_of_u(-mw));
    const double a_max = std::atan(camera_.x_of_u(camera_.width + mw));
    b_min_ = std::atan(camera_.y_of_v(-mh));
    const double b_max = std::atan(camera_.y_of_v(camera_.height + mh));
    n_a_ = static_cast<int>((a_max - a_min_) / params_.bin_rad) + 1;
    n_b_ = static_cast<int>((b_max - b_min_) / params_.bin_rad) + 1;
    for (int j = 0; j < n_a_; ++j) col_tan_.push_back(std::tan(a_min_ + j * params_.bin_rad));
    for (int i = 0; i < n_b_; ++i) row_tan_.push_back(std::tan(b_min_ + i * params_.bin_rad));
    for (int j = 0; j <= n_a_; ++j) col_edges_.push_back(std::tan(a_min_ + (j - 0.5) * params_.bin_rad));
    for (int i = 0; i <= n_b_; ++i) row_edges_.push_back(std::tan(b_min_ + (i - 0.5) * params_.bin_rad));
    bin_dirs_.resize(static_cast<size_t>(n_a_) * n_b_);
    in_image_.resize(bin_dirs_.size());
    for (int i = 0; i < n_b_; ++i)
        for (int j = 0; j < n_a_; ++j) {
            const double u = camera_.u_of_x(col_tan_[j]), v = camera_.v_of_y(row_tan_[i]);
            in_image_[static_cast<size_t>(i) * n_a_ + j] = u >= 0 && u <= camera_.width && v >= 0 && v <= camera_.height;
        }
    for (int i = 0; i < n_b_; ++i)
        for (int j = 0; j < n_a_; ++j)
            bin_dirs_[static_cast<size_t>(i) * n_a_ + j] =
                Eigen::Vector3d(std::tan(a_min_ + j * params_.bin_rad), std::tan(b_min_ + i * params_.bin_rad), 1.0)
                    .normalized();
}

VanishingPointMeasurement VanishingPointEstimator::measure(const std::vector<LineSegment>& non_vertical,
                                                           const std::vector<LineSegment>& vertical,
                                                           const Eigen::Vector3d* prior, double prior_gate_rad) const {
    VanishingPointMeasurement m;
    // Vertical direction (for the Manhattan prior): least squares over the vertical segments' circles.
    const auto vcircles = great_circles(vertical, camera_);
    if (vcircles.size() >= 2) {
        int k = 0;
        m.vertical = refine(vcircles, Eigen::Vector3d(0, 1, 0), params_.vertical_inlier_rad, 5, nullptr, &k);
        m.vertical_found = k >= 2;
        if (m.vertical.y() < 0) m.vertical = -m.vertical;
    }
    const auto circles = great_circles(non_vertical, camera_);
    m.inlier.assign(non_vertical.size(), false);
    if (circles.size() < 2) return m;

    // Voting along each great circle: for every column (atan x) the row it crosses, or for every row the
    // column, whichever is denser, so that each circle leaves a connected trail.
    cv::Mat acc = cv::Mat::zeros(n_b_, n_a_, CV_32F);
    // Bin of a value: edges[k] = tan(min + (k - ½) bin), so lround((atan(v) - min) / bin) is the k with
    // edges[k] <= v < edges[k + 1], found by bisection (no transcendental per vote).
    auto bin_of = [](const std::vector<double>& edges, double v) {
        return static_cast<int>(std::upper_bound(edges.begin(), edges.end(), v) - edges.begin()) - 1;
    };
    for (const auto& c : circles) {
        const double a = c.n.x(), b = c.n.y(), cc = c.n.z();  // a x + b y + c = 0 (z = 1)
        const float w = static_cast<float>(c.w);
        if (std::abs(b) >= std::abs(a)) {
            for (int j = 0; j < n_a_; ++j) {
                const double y = -(a * col_tan_[j] + cc) / b;
                const int i = bin_of(row_edges_, y);
                if (i >= 0 && i < n_b_) acc.at<float>(i, j) += w;
            }
        } else {
            for (int i = 0; i < n_b_; ++i) {
                const double x = -(b * row_tan_[i] + cc) / a;
                const int j = bin_of(col_edges_, x);
                if (j >= 0 && j < n_a_) acc.at<float>(i, j) += w;
            }
        }
    }
    cv::GaussianBlur(acc, acc, cv::Size(5, 5), 1.0);

    // Priors: perpendicular to the vertical; near the held point when tracking.
    const bool level_prior =
        params_.level_camera_prior &&
        (!m.vertical_found || std::acos(std::min(1.0, std::abs(m.vertical.y()))) > params_.max_tilt_rad);
    const Eigen::Vector3d up_down = level_prior ? Eigen::Vector3d(0, 1, 0) : m.vertical;
    const bool manhattan = (m.vertical_found || level_prior) && params_.horizon_sigma_rad > 0;
    m.prior_vertical = up_down;
    const bool tracking = state_.valid || prior != nullptr;
    const Eigen::Vector3d held = prior ? prior->normalized() : Eigen::Vector3d(state_.x, state_.y, 1.0).normalized();
    const double cos_gate = std::cos(prior ? prior_gate_rad : params_.gate_rad);
    float best = 0.0f;
    int bi = -1, bj = -1;
    for (int i = 0; i < n_b_; ++i) {
        float* row = acc.ptr<float>(i);
        for (int j = 0; j < n_a_; ++j) {
            double v = row[j];
            if (v <= best) continue;  // priors only lower a bin
            const Eigen::Vector3d& d = bin_dirs_[static_cast<size_t>(i) * n_a_ + j];
            if (manhattan) {
                const double dev = std::asin(std::min(1.0, std::abs(d.dot(up_down)))) / params_.horizon_sigma_rad;
                v *= std::exp(-0.5 * dev * dev);
            }
            if (tracking && std::abs(d.dot(held)) < cos_gate) v *= params_.outside_gate_weight;
            if (!in_image_[static_cast<size_t>(i) * n_a_ + j]) v *= params_.outside_image_weight;
            if (v > best) {
                best = static_cast<float>(v);
                bi = i;
                bj = j;
            }
        }
    }
    if (bi < 0) return m;
    Eigen::Vector3d d = bin_dirs_[static_cast<size_t>(bi) * n_a_ + bj];
    std::vector<bool> inl;
    int count = 0;
    d = refine(circles, d, params_.inlier_rad, params_.refine_iterations, &inl, &count);
    if (d.z() <= 1e-6) return m;  // refined behind or onto the image plane: degenerate
    m.vote_direction = d;
    if (params_.frame.enabled && m.vertical_found) {
        // The Manhattan frame: forward, vertical and lateral jointly, from all the segments.
        std::vector<LineSegment> all;
        all.reserve(non_vertical.size() + vertical.size());
        all.insert(all.end(), non_vertical.begin(), non_vertical.end());
        all.insert(all.end(), vertical.begin(), vertical.end());
        const ManhattanFrame fr = refine_manhattan_frame(all, camera_, d, m.vertical, params_.frame);
        if (fr.found) {
            d = fr.forward;
            m.frame_refined = true;
            m.frame_vertical = fr.vertical;
        }
    }

    double total = 0.0, support = 0.0;
    for (size_t k = 0; k < circles.size(); ++k) {
        total += circles[k].w;
        if (inl[k]) support += circles[k].w;
    }
    // great_circles() drops degenerate segments; map the flags back to the input order.
    for (size_t k = 0; k < circles.size(); ++k) m.inlier[circles[k].index] = inl[k];
    // Distinct lines among the inliers: orientations in [0, π), sorted, split at gaps.
    std::vector<double> orient;
    for (size_t k = 0; k < circles.size(); ++k)
        if (inl[k]) orient.push_back(non_vertical[circles[k].index].orientation());
    m.directions = distinct_directions(std::move(orient), params_.distinct_direction_rad);
    m.direction = d;
    m.x = d.x() / d.z();
    m.y = d.y() / d.z();
    m.inliers = count;
    m.confidence = total > 0 ? support / total : 0.0;
    m.found = count >= params_.min_inliers && m.confidence >= params_.min_confidence &&
              m.directions >= params_.min_distinct_directions;
    return m;
}

const VanishingPointState& VanishingPointEstimator::update(const VanishingPointMeasurement& m) {
    if (m.found && !state_.valid && params_.min_confirmed_frames > 1) {
        // Not yet valid: count consecutive measurements that agree (within the gate) before trusting one.
        const Eigen::Vector3d a = Eigen::Vector3d(m.x, m.y, 1.0).normalized();
        const Eigen::Vector3d b = Eigen::Vector3d(state_.cand_x, state_.cand_y, 1.0).normalized();
        const bool agrees = state_.confirmations > 0 && a.dot(b) >= std::cos(params_.gate_rad);
        state_.confirmations = agrees ? state_.confirmations + 1 : 1;
        state_.cand_x = m.x;
        state_.cand_y = m.y;
        if (state_.confirmations < params_.min_confirmed_frames) {
            state_.confidence = m.confidence;
            return state_;
        }
    }
    if (m.found) {
        if (state_.valid) {
            // §4.1: f_t = α_f f_{t-1} + (1 - α_f) f_measured
            state_.x = params_.alpha_f * state_.x + (1.0 - params_.alpha_f) * m.x;
            state_.y = params_.alpha_f * state_.y + (1.0 - params_.alpha_f) * m.y;
        } else {
            state_.x = m.x;
            state_.y = m.y;
        }
        state_.valid = true;
        state_.confidence = m.confidence;
        state_.held_frames = 0;
    } else if (state_.valid && state_.held_frames < params_.max_held_frames) {
        ++state_.held_frames;
        state_.confidence *= 0.5;
    } else {
        state_ = VanishingPointState{};
    }
    return state_;
}

int distinct_directions(std::vector<double> orient, double gap_rad) {
    std::sort(orient.begin(), orient.end());
    int directions = orient.empty() ? 0 : 1;
    for (size_t k = 1; k < orient.size(); ++k)
        if (orient[k] - orient[k - 1] > gap_rad) ++directions;
    if (directions > 1 && orient.front() + M_PI - orient.back() <= gap_rad) --directions;
    return directions;
}

}  // namespace wvs
