// Activation weights of eq (9) and the corrected θ_m intervals of eq (17)-(18).
#include <gtest/gtest.h>

#include <cmath>

#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/interval.hpp"
#include "wheelchair_vs/control/theta_intervals.hpp"

using namespace wvs;

TEST(ActivationWeight, ZeroInsideSafeOneAtLimitsCosineBetween) {
    const Interval iv{-0.9, -0.3, 0.3, 0.9};
    EXPECT_EQ(iv.weight(0.0), 0.0);
    EXPECT_EQ(iv.weight(0.3), 0.0);
    EXPECT_EQ(iv.weight(-0.3), 0.0);
    EXPECT_NEAR(iv.weight(0.6), 0.5, 1e-15);   // halfway: (1 - cos(π/2))/2
    EXPECT_NEAR(iv.weight(-0.6), 0.5, 1e-15);
    EXPECT_EQ(iv.weight(0.9), 1.0);
    EXPECT_EQ(iv.weight(5.0), 1.0);
    EXPECT_EQ(iv.weight(-5.0), 1.0);
    EXPECT_NEAR(iv.weight(0.45), (1 - std::cos(M_PI * 0.25)) / 2, 1e-15);
}

TEST(ActivationWeight, ContinuousAndMonotoneAcrossEveryBorder) {
    const Interval iv{-0.9, -0.3, 0.3, 0.9};
    double prev = iv.weight(0.0);
    for (double x = 0.0; x <= 1.2; x += 1e-4) {
        const double v = iv.weight(x);
        EXPECT_GE(v, prev - 1e-15);
        EXPECT_LE(std::abs(v - prev), M_PI / 2 / 0.6 * 1e-4 + 1e-12);  // |h'| <= π/(2 (m - s))
        prev = v;
    }
}

TEST(ActivationWeight, UnorderedIntervalNamesAllBounds) {
    // The paper's §6.2 listing, taken literally (paper-notes item 1).
    const Interval bad{-0.55, -0.8, -0.2, 0.3};
    try {
        bad.validate("theta_m");
        FAIL() << "expected wvs::Error";
    } catch (const Error& e) {
        const std::string msg = e.what();
        for (const char* s : {"theta_m_min = -0.55", "theta_m_safe_min = -0.8", "theta_m_safe_max = -0.2",
                              "theta_m_max = 0.3"})
            EXPECT_NE(msg.find(s), std::string::npos) << msg;
    }
}

TEST(ThetaIntervals, BoundsAreTheThetaOfACameraAtTheMargins) {
    const double W = 1.8, h = 0.8, ml = 0.15, mr = 0.6, ma = 0.3;
    const Interval iv = theta_intervals(W, h, ml, mr, ma);
    // Recompute from eq (5) with boundary angles of an aligned camera: tan θ_l = d_l/h, tan θ_r = -d_r/h.
    auto theta_m = [&](double d_l) {
        const double d_r = W - d_l;
        return std::atan((d_l / h + (-d_r / h)) / 2.0);
    };
    EXPECT_NEAR(iv.max, theta_m(W - mr), 1e-12);
    EXPECT_NEAR(iv.safe_max, theta_m(W - mr - ma), 1e-12);
    EXPECT_NEAR(iv.min, theta_m(ml), 1e-12);
    EXPECT_NEAR(iv.safe_min, theta_m(ml + ma), 1e-12);
    EXPECT_LT(iv.min, iv.safe_min);
    EXPECT_LT(iv.safe_min, iv.safe_max);
    EXPECT_LT(iv.safe_max, iv.max);
}

TEST(ThetaIntervals, NarrowCorridorsNarrowTheBandAndKeepTheSafeIntervalOnTheCentreLine) {
    // The 0.65 m chair's footprint margins (camera 0.32 m left of centre, 5 cm clearance).
    const double h = 0.8, w = 0.32, ml = 0.055, mr = 0.695, ma = 0.3;
    for (double W : {0.8, 1.0, 1.2, 1.34}) {
        const Interval iv = theta_intervals(W, h, ml, mr, ma);
        EXPECT_LT(iv.min, iv.safe_min) << W;
        EXPECT_LT(iv.safe_min, iv.safe_max) << W;
        EXPECT_LT(iv.safe_max, iv.max) << W;
        const double band = activation_band(W, ml, mr, ma);
        EXPECT_NEAR(band, 0.4 * (W - ml - mr), 1e-12) << W;
        // Tolerated limits stay at the hard margins (an independent eq (5) computation).
        EXPECT_NEAR(iv.max, std::atan((W - 2 * mr) / (2 * h)), 1e-12);
        EXPECT_NEAR(iv.min, std::atan((2 * ml - W) / (2 * h)), 1e-12);
        // The safe interval keeps a fifth of the free travel and contains theta* (the chair centred).
        const double d_r_safe_lo = mr + band, d_r_safe_hi = W - ml - band;
        EXPECT_NEAR(d_r_safe_hi - d_r_safe_lo, 0.2 * (W - ml - mr), 1e-12) << W;
        EXPECT_LT(iv.safe_min, theta_star(w, h) + 1e-12) << W;
        EXPECT_GT(iv.safe_max, theta_star(w, h) - 1e-12) << W;
    }
    // At the paper's widths the band is the paper's.
    EXPECT_DOUBLE_EQ(activation_band(1.5, ml, mr, ma), ma);
    const Interval wide = theta_intervals(1.8, h, ml, mr, ma);
    EXPECT_NEAR(wide.safe_max, std::atan((1.8 - 2 * (mr + ma)) / (2 * h)), 1e-12);
}

TEST(ThetaIntervals, ThetaStarCentresTheChairNotTheCamera) {
    const double W = 1.8, h = 0.8, w = 0.32;
    // Chair centred: camera w to its left -> d_l = W/2 - w.
    const double d_l = W / 2 - w, d_r = W / 2 + w;
    EXPECT_NEAR(theta_star(w, h), std::atan((d_l - d_r) / (2 * h)), 1e-12);
    EXPECT_NEAR(theta_star(w, h), -0.3805, 1e-4);
}

TEST(ThetaIntervals, ACorridorTheChairCannotPassIsAnErrorNamingWidthAndMargins) {
    try {
        theta_intervals(0.74, 0.8, 0.15, 0.6, 0.3);
        FAIL() << "expected wvs::Error";
    } catch (const Error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("corridor_width = 0.74"), std::string::npos) << msg;
        EXPECT_NE(msg.find("margin_l + margin_r"), std::string::npos) << msg;
    }
    EXPECT_THROW(theta_intervals(std::nan(""), 0.8, 0.15, 0.6, 0.3), Error);
    EXPECT_THROW(theta_intervals(1.8, -0.8, 0.15, 0.6, 0.3), Error);
}
