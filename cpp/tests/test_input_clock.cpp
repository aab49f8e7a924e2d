// InputClock (input_clock.hpp): freshness on the loop's clock, stamps that lie make a stream stale.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "wheelchair_vs/safety/input_clock.hpp"

using namespace wvs;

namespace {
constexpr double kDt = 1.0 / 15.0;
// Feeds `n` messages at the frame rate from t, stamp = receipt + offset; returns the last verdict.
InputFreshness feed(InputClock& c, double& t, int n, double offset) {
    InputFreshness v = InputFreshness::NoMessage;
    for (int k = 0; k < n; ++k, t += kDt) v = c.update(t, t, t + offset);
    return v;
}
}  // namespace

TEST(InputClock, FreshWhileMessagesArriveThenOldAfterTheTimeoutOfReceipt) {
    InputClock c(0.3, 2.0);
    EXPECT_EQ(c.update(0.0, -INFINITY, std::nullopt), InputFreshness::NoMessage);
    double t = 0.0;
    EXPECT_EQ(feed(c, t, 10, 100.0), InputFreshness::Fresh);  // any constant offset between the clocks is fine
    const double last = t - kDt;
    EXPECT_EQ(c.update(last + 0.29, last, last + 100.0), InputFreshness::Fresh);
    EXPECT_EQ(c.update(last + 0.31, last, last + 100.0), InputFreshness::Old);
}

TEST(InputClock, AStampInTheFutureFollowedBySilenceIsStaleAtTheReceiptTimeout) {
    // The stamp claims the message is 1e6 s newer; only the receipt time counts for age.
    InputClock c(0.2, 2.0);
    double t = 0.0;
    feed(c, t, 5, 0.0);
    EXPECT_EQ(c.update(t, t, t + 1e6), InputFreshness::StampAhead);
    const double last = t;
    for (double now = last; now < last + 5.0; now += 0.05) EXPECT_FALSE(c.fresh() && now - last > 0.2);
    EXPECT_NE(c.update(last + 0.25, last, last + 1e6), InputFreshness::Fresh);
}

TEST(InputClock, StampsThatJumpBackAreStaleUntilTheyReturnOrHoldStillForTheReanchorTime) {
    InputClock c(0.3, 2.0);
    double t = 0.0;
    feed(c, t, 10, 0.0);
    EXPECT_EQ(c.update(t, t, t - 10.0), InputFreshness::StampBackwards);
    t += kDt;
    EXPECT_EQ(feed(c, t, 10, -10.0), InputFreshness::StampBehind);  // 0.67 s of stamps 10 s back
    EXPECT_EQ(feed(c, t, 3, 0.0), InputFreshness::Fresh);            // back on the anchor: fresh at once
    // A jump that stays (a camera driver restarted on another clock): trusted after 2 s of steady stamps.
    feed(c, t, 1, -10.0);
    int stale_frames = 0;
    while (c.update(t, t, t - 10.0) != InputFreshness::Fresh) {
        ++stale_frames;
        t += kDt;
        ASSERT_LT(stale_frames, 100);
    }
    EXPECT_NEAR(stale_frames * kDt, 2.0, 2 * kDt);
    EXPECT_NEAR(c.offset(), -10.0, 1e-9);
}

TEST(InputClock, StampsThatJumpAheadOrSkewByASecondAreStale) {
    for (double jump : {1e6, 1.0, -1.0}) {
        InputClock c(0.2, 2.0);
        double t = 0.0;
        feed(c, t, 10, 3.0);
        EXPECT_NE(feed(c, t, 5, 3.0 + jump), InputFreshness::Fresh) << jump;
        EXPECT_EQ(feed(c, t, 2, 3.0), InputFreshness::Fresh) << jump;
    }
}

TEST(InputClock, ANonFiniteStampIsStaleAndNeverAnchors) {
    InputClock c(0.3, 2.0);
    double t = 0.0;
    for (int k = 0; k < 60; ++k, t += kDt) {
        EXPECT_EQ(c.update(t, t, std::numeric_limits<double>::quiet_NaN()), InputFreshness::BadStamp);
    }
    EXPECT_EQ(c.update(t, t, t), InputFreshness::Fresh);
}

TEST(InputClock, AStampedStreamThatLosesItsStampsIsStaleButAnUnstampedOneIsJudgedByReceipt) {
    InputClock c(0.3, 2.0);
    double t = 0.0;
    feed(c, t, 5, 0.0);
    EXPECT_EQ(c.update(t, t, std::nullopt), InputFreshness::BadStamp);
    t += kDt;
    EXPECT_EQ(c.update(t, t, t), InputFreshness::Fresh);
    InputClock u(0.3, 2.0);
    for (int k = 0; k < 5; ++k) EXPECT_EQ(u.update(k * kDt, k * kDt, std::nullopt), InputFreshness::Fresh);
}

TEST(InputClock, AReceiptTimeAheadOfTheLoopClockIsNeverFresh) {
    InputClock c(0.3, 2.0);
    EXPECT_EQ(c.update(1.0, 5.0, std::nullopt), InputFreshness::BadStamp);
    EXPECT_EQ(c.update(1.0, 1.0, std::nullopt), InputFreshness::Fresh);
}
