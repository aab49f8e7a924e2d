#include "wheelchair_vs/control/theta_intervals.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "wheelchair_vs/error.hpp"

namespace wvs {

double theta_m_at(double W, double h, double d_r) { return std::atan((W - 2.0 * d_r) / (2.0 * h)); }

double activation_band(double W, double ml, double mr, double ma) {
    return std::min(ma, 0.4 * (W - ml - mr));
}

Interval theta_intervals(double W, double h, double ml, double mr, double ma_paper) {
    require_positive("corridor_width", W);
    require_positive("h", h);
    require_positive("margin_l", ml);
    require_positive("margin_r", mr);
    require_positive("margin_act", ma_paper);
    if (!(W - ml - mr > 0.0)) {
        std::ostringstream os;
        os << "the chair cannot pass: corridor_width = " << W << " m leaves no room between the hard margins "
           << "margin_l + margin_r = " << ml << " + " << mr << " = " << (ml + mr) << " m (the chair's width plus its "
           << "wall clearance)";
        throw Error(os.str());
    }
    const double ma = activation_band(W, ml, mr, ma_paper);
    Interval iv;
    iv.max = theta_m_at(W, h, mr);              // eq (17), corrected
    iv.safe_max = theta_m_at(W, h, mr + ma);
    iv.min = std::atan((2.0 * ml - W) / (2.0 * h));  // eq (18), corrected
    iv.safe_min = std::atan((2.0 * (ml + ma) - W) / (2.0 * h));
    if (!(iv.min < iv.safe_min && iv.safe_min < iv.safe_max && iv.safe_max < iv.max)) {
        std::ostringstream os;
        os << "theta_m intervals cannot be ordered: corridor_width = " << W << " m must exceed margin_l + margin_r + "
           << "2 margin_act = " << ml << " + " << mr << " + 2*" << ma << " = " << (ml + mr + 2 * ma)
           << " m (theta_m_min = " << iv.min << ", theta_m_safe_min = " << iv.safe_min
           << ", theta_m_safe_max = " << iv.safe_max << ", theta_m_max = " << iv.max << " rad)";
        throw Error(os.str());
    }
    return iv;
}

double theta_star(double w, double h) {
    require_finite("w", w);
    require_positive("h", h);
    return std::atan(-w / h);
}

}  // namespace wvs
