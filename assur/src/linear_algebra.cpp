// Allocation-free LU solves and condition estimate (dyad/assur/linear_algebra.hpp).
#include "dyad/assur/linear_algebra.hpp"

#include <algorithm>

namespace dyad {

namespace {

/// The scratch resized for an n×n matrix (allocates only when the size changes).
LinearScratch& sized(LinearScratch& s, Eigen::Index n)
{
    if (s.v.size() != n || s.y.size() != n) {
        for (Eigen::VectorXd* vector : {&s.v, &s.w, &s.sign, &s.oldSign, &s.y}) vector->resize(n);
    }
    return s;
}

}  // namespace

void solveWith(const Eigen::PartialPivLU<Eigen::MatrixXd>& lu, const Eigen::VectorXd& b, Eigen::VectorXd& x,
               LinearScratch& scratch, bool transposed)
{
    // A = P⁻¹ L U: A x = b ⇔ L U x = P b; Aᵀ x = b ⇔ Uᵀ Lᵀ (P x) = b.
    const auto& indices = lu.permutationP().indices();
    const Eigen::Index n = b.size();
    if (!transposed) {
        for (Eigen::Index i = 0; i < n; ++i) x[indices[i]] = b[i];
        lu.matrixLU().triangularView<Eigen::UnitLower>().solveInPlace(x);
        lu.matrixLU().triangularView<Eigen::Upper>().solveInPlace(x);
        return;
    }
    Eigen::VectorXd& y = sized(scratch, n).y;
    y = b;
    lu.matrixLU().transpose().triangularView<Eigen::Lower>().solveInPlace(y);
    lu.matrixLU().transpose().triangularView<Eigen::UnitUpper>().solveInPlace(y);
    for (Eigen::Index i = 0; i < n; ++i) x[i] = y[indices[i]];
}

double reciprocalCondition(const Eigen::PartialPivLU<Eigen::MatrixXd>& lu, const Eigen::MatrixXd& matrix,
                           LinearScratch& outer)
{
    // Eigen's rcond_estimate_helper / rcond_invmatrix_L1_norm_estimate, step by step, with
    // the work vectors kept.
    const Eigen::Index n = matrix.rows();
    if (n == 0) return 1.0;
    double norm = 0.0;  // ‖A‖₁: the largest column sum
    for (Eigen::Index c = 0; c < n; ++c) norm = std::max(norm, matrix.col(c).cwiseAbs().sum());
    if (norm == 0.0) return 0.0;
    LinearScratch& scratch = sized(outer, n);
    Eigen::VectorXd &v = scratch.v, &w = scratch.w, &sign = scratch.sign, &oldSign = scratch.oldSign;
    w.setConstant(1.0 / static_cast<double>(n));
    solveWith(lu, w, v, scratch, false);
    double lower = v.lpNorm<1>();
    if (n == 1) return lower == 0.0 ? 0.0 : 1.0 / (lower * norm);
    const auto signs = [&](const Eigen::VectorXd& of, Eigen::VectorXd& into) {
        for (Eigen::Index i = 0; i < n; ++i) into[i] = of[i] >= 0.0 ? 1.0 : -1.0;
    };
    double oldLower = lower;
    signs(v, sign);
    oldSign = sign;
    Eigen::Index index = -1, oldIndex = -1;
    for (int k = 0; k < 4; ++k) {
        solveWith(lu, sign, v, scratch, true);
        v.cwiseAbs().maxCoeff(&index);
        if (index == oldIndex) break;
        w.setZero();
        w[index] = 1.0;
        solveWith(lu, w, v, scratch, false);
        lower = v.lpNorm<1>();
        if (lower <= oldLower) break;
        signs(v, sign);
        if (sign == oldSign) break;
        oldSign = sign;
        oldIndex = index;
        oldLower = lower;
    }
    // The alternating-sign vector guards against the estimator's worst cases.
    double alternating = 1.0;
    for (Eigen::Index i = 0; i < n; ++i) {
        w[i] = alternating * (1.0 + static_cast<double>(i) / static_cast<double>(n - 1));
        alternating = -alternating;
    }
    solveWith(lu, w, v, scratch, false);
    const double alternate = 2.0 * v.lpNorm<1>() / (3.0 * static_cast<double>(n));
    const double estimate = std::max(lower, alternate);
    return estimate == 0.0 ? 0.0 : (1.0 / estimate) / norm;
}

}  // namespace dyad
