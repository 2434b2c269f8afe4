// The allocation-free LU solves and condition estimate against Eigen's own.
#include <doctest/doctest.h>

#include <random>

#include "dyad/assur/linear_algebra.hpp"
#include "support/allocation_counter.hpp"

using namespace dyad;

TEST_CASE("reciprocalCondition and solveWith: Eigen's rcond and solves, without allocating")
{
    std::mt19937 random(3);
    std::uniform_real_distribution<double> entry(-1.0, 1.0);
    for (int n : {1, 2, 3, 6, 9, 12}) {
        for (int trial = 0; trial < 20; ++trial) {
            CAPTURE(n);
            CAPTURE(trial);
            Eigen::MatrixXd a(n, n);
            for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = entry(random);
            if (trial % 4 == 1 && n > 1) a.col(0) = a.col(n - 1) + 1e-6 * a.col(0);  // nearly singular
            if (trial % 4 == 2) a.row(0) *= 1e-6;                                    // badly scaled
            Eigen::VectorXd b(n), x(n), y(n);
            for (Eigen::Index i = 0; i < n; ++i) b[i] = entry(random);
            const Eigen::PartialPivLU<Eigen::MatrixXd> lu(a);
            const double reference = lu.rcond();
            LinearScratch scratch;
            (void)reciprocalCondition(lu, a, scratch);  // warm-up of the scratch vectors
            solveWith(lu, b, x, scratch, true);
            double ours = 0.0;
            const long allocations = allocationsIn([&] {
                ours = reciprocalCondition(lu, a, scratch);
                solveWith(lu, b, x, scratch);
                solveWith(lu, b, y, scratch, true);
            });
            CHECK(allocations == 0);
            CHECK(ours == doctest::Approx(reference).epsilon(1e-10));
            const Eigen::VectorXd ex = lu.solve(b), ey = lu.transpose().solve(b);
            CHECK((x - ex).norm() <= 1e-9 * (1.0 + ex.norm()));
            CHECK((y - ey).norm() <= 1e-9 * (1.0 + ey.norm()));
            CHECK((a * x - b).norm() <= 1e-12 * (1.0 + a.norm() * x.norm()));
        }
    }
}
