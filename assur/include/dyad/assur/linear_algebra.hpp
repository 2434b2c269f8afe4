// Dense linear algebra of the numeric group solves without allocation: Eigen's LU solves
// and condition estimate allocate their work vectors on each call, and a sweep step must
// not allocate (docs/numerics.md, "No allocation in a step").
#pragma once

#include <Eigen/Dense>

namespace dyad {

/// Work vectors of reciprocalCondition and solveWith for one caller (e.g. one numeric
/// group's workspace): sized at the first use for a given matrix size, reused after.
struct LinearScratch {
    Eigen::VectorXd v, w, sign, oldSign, y;
};

/// The reciprocal condition number of `lu`, the factorisation of `matrix`, by the same
/// estimate as Eigen's PartialPivLU::rcond() (Hager/Higham 1-norm estimator,
/// Core/ConditionEstimator.h) but without allocating after the first call for a given
/// size: Eigen's rcond() allocates its work vectors on every call. The work vectors are
/// the caller's (each workspace owns its scratch: two threads with their own never share
/// memory). Equal to lu.rcond() up to round-off (tests/test_linear_algebra.cpp).
double reciprocalCondition(const Eigen::PartialPivLU<Eigen::MatrixXd>& lu, const Eigen::MatrixXd& matrix,
                           LinearScratch& scratch);

/// x = A⁻¹ b (`transposed`: A⁻ᵀ b) with the factorisation `lu` of A, without allocating:
/// x must not alias b, and both must have A's size. Eigen's lu.solve(b) allocates when
/// x aliases b, and lu.transpose().solve(b) allocates always (the inverse permutation).
/// `scratch` holds the transposed solve's work vector (the direct solve uses none).
void solveWith(const Eigen::PartialPivLU<Eigen::MatrixXd>& lu, const Eigen::VectorXd& b, Eigen::VectorXd& x,
               LinearScratch& scratch, bool transposed = false);

}  // namespace dyad
