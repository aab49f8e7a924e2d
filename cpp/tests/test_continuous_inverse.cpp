// eq (10) for any k, eq (11) for k = 2, and the properties the paper relies on.
#include <gtest/gtest.h>

#include <random>

#include "wheelchair_vs/control/continuous_inverse.hpp"
#include "wheelchair_vs/error.hpp"

using namespace wvs;

namespace {
Eigen::MatrixXd random_matrix(std::mt19937& rng, int r, int c) {
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    Eigen::MatrixXd M(r, c);
    for (int i = 0; i < r; ++i)
        for (int j = 0; j < c; ++j) M(i, j) = U(rng);
    return M;
}
}  // namespace

TEST(ContinuousInverse, KEquals2ClosedFormMatchesGeneralSum) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> U01(0.0, 1.0);
    for (int k = 0; k < 500; ++k) {
        const Eigen::Matrix2d J = random_matrix(rng, 2, 2);
        const double h1 = U01(rng), h2 = U01(rng);
        const Eigen::MatrixXd a = continuous_inverse(J, Eigen::Vector2d(h1, h2));
        const Eigen::Matrix2d b = continuous_inverse_2(J, h1, h2);
        ASSERT_LT((a - b).cwiseAbs().maxCoeff(), 1e-12);
    }
}

TEST(ContinuousInverse, EqualsWeightedPseudoInverseForBinaryWeights) {
    std::mt19937 rng(2);
    for (int k = 1; k <= 4; ++k) {
        for (int trial = 0; trial < 20; ++trial) {
            const Eigen::MatrixXd J = random_matrix(rng, k, 3);
            for (unsigned mask = 0; mask < (1u << k); ++mask) {
                Eigen::VectorXd h(k);
                for (int i = 0; i < k; ++i) h(i) = (mask >> i) & 1u ? 1.0 : 0.0;
                const Eigen::MatrixXd H = h.asDiagonal();
                const Eigen::MatrixXd expected = pseudo_inverse(H * J) * H;  // (HJ)^+ H
                ASSERT_LT((continuous_inverse(J, h) - expected).cwiseAbs().maxCoeff(), 1e-10)
                    << "k = " << k << ", mask = " << mask;
            }
        }
    }
}

TEST(ContinuousInverse, IsContinuousInTheWeightsWhereThePseudoInverseJumps) {
    // (HJ)^+ H jumps from 0 to J_1^+ as h_1 leaves 0; J^⊕H grows linearly instead.
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> U01(0.0, 1.0);
    for (int trial = 0; trial < 200; ++trial) {
        const Eigen::MatrixXd J = random_matrix(rng, 3, 2);
        Eigen::VectorXd h(3);
        for (int i = 0; i < 3; ++i) h(i) = trial % 2 ? U01(rng) : 0.0;
        const double d = 1e-7;
        for (int i = 0; i < 3; ++i) {
            Eigen::VectorXd h2 = h;
            h2(i) = std::min(1.0, h(i) + d);
            const double step = (continuous_inverse(J, h2) - continuous_inverse(J, h)).norm();
            // Lipschitz: bounded by d times the sum of the subset pseudo-inverse norms (2^k terms).
            double bound = 0.0;
            for (unsigned mask = 1; mask < 8; ++mask) {
                Eigen::MatrixXd JP = J;
                for (int r = 0; r < 3; ++r)
                    if (!((mask >> r) & 1u)) JP.row(r).setZero();
                bound += pseudo_inverse(JP).norm();
            }
            ASSERT_LE(step, 2.0 * d * bound + 1e-12);
        }
    }
}

TEST(ContinuousInverse, AllWeightsZeroGivesZero) {
    std::mt19937 rng(4);
    const Eigen::MatrixXd J = random_matrix(rng, 2, 2);
    EXPECT_EQ(continuous_inverse(J, Eigen::Vector2d::Zero()).norm(), 0.0);
}

TEST(ContinuousInverse, RejectsWeightsOutsideUnitIntervalAndWrongSizes) {
    const Eigen::Matrix2d J = Eigen::Matrix2d::Identity();
    EXPECT_THROW(continuous_inverse(J, Eigen::Vector2d(1.5, 0.0)), Error);
    EXPECT_THROW(continuous_inverse(J, Eigen::Vector3d(0.0, 0.0, 0.0)), Error);
    EXPECT_THROW(continuous_inverse_2(J, std::nan(""), 0.0), Error);
    try {
        continuous_inverse_2(J, 0.2, -0.1);
        FAIL() << "expected wvs::Error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("h_thetam"), std::string::npos) << e.what();
    }
}
