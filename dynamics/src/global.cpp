// The global reference solver (docs/numerics.md). Independent of the
// plan machinery on purpose: its own unknown ordering (body l ↦ columns 3(l−1)…), its own
// loads in centre-of-mass coordinates, full-pivoting LU.
#include "dyad/dynamics/global.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "dyad/assur/equations.hpp"

namespace dyad {

namespace {

struct Indexed {
    std::vector<Row> rows;
    std::vector<int> driver;  ///< by row: index into the actuators, or −1
};

Indexed indexRows(const Mechanism& mechanism, std::span<const ActuatorId> actuators)
{
    Indexed out{constraintRows(mechanism, actuators), {}};
    for (const Row& row : out.rows) {
        int k = -1;
        if (row.actuator)
            for (std::size_t a = 0; a < actuators.size(); ++a)
                if (actuators[a] == *row.actuator) k = static_cast<int>(a);
        out.driver.push_back(k);
    }
    const std::size_t unknowns = 3 * mechanism.movingLinkCount();
    if (out.rows.size() != unknowns)
        throw std::invalid_argument(
            fmt::format("global solver: {} constraint rows for {} unknowns", out.rows.size(), unknowns));
    return out;
}

/// Residual, Jacobian (frame-origin coordinates) and quadratic terms of all rows.
void evaluateAll(const Mechanism& mechanism, const Indexed& system, std::span<const BodyState> bodies,
                 std::span<const double> x, Eigen::VectorXd* residual, Eigen::MatrixXd* jacobian,
                 Eigen::VectorXd* quadratic)
{
    const auto n = static_cast<Eigen::Index>(system.rows.size());
    if (residual) residual->setZero(n);
    if (jacobian) jacobian->setZero(n, n);
    if (quadratic) quadratic->setZero(n);
    for (Eigen::Index i = 0; i < n; ++i) {
        const Row& row = system.rows[static_cast<std::size_t>(i)];
        const int k = system.driver[static_cast<std::size_t>(i)];
        const double value = k >= 0 && static_cast<std::size_t>(k) < x.size() ? x[static_cast<std::size_t>(k)] : 0.0;
        const RowTerms terms = evaluateRow(mechanism, row, bodies, value);
        if (residual) (*residual)[i] = terms.residual;
        if (quadratic) (*quadratic)[i] = terms.quadratic;
        if (!jacobian) continue;
        for (int side = 0; side < 2; ++side) {
            const LinkId link = row.links[side];
            if (link == kGround) continue;
            const auto column = static_cast<Eigen::Index>(3 * (link.index() - 1));
            const auto& d = side == 0 ? terms.d0 : terms.d1;
            for (int c = 0; c < 3; ++c) (*jacobian)(i, column + c) += d[static_cast<std::size_t>(c)];
        }
    }
}

void applyStep(std::span<BodyState> bodies, const std::vector<BodyState>& base, const Eigen::VectorXd& step,
               double lambda)
{
    for (std::size_t l = 1; l < bodies.size(); ++l) {
        const auto c = static_cast<Eigen::Index>(3 * (l - 1));
        bodies[l].r = base[l].r + lambda * Vec2(step[c], step[c + 1]);
        bodies[l].setAngle(base[l].phi + lambda * step[c + 2]);
    }
}

Outcome fail(StepStatus status, const char* stage, std::string_view name, double measure)
{
    return Outcome{status, "global", stage, name, measure};
}

}  // namespace

Outcome globalPositions(const Mechanism& mechanism, std::span<const ActuatorId> actuators, std::span<BodyState> bodies,
                        std::span<const double> x)
{
    const Indexed system = indexRows(mechanism, actuators);
    double scale = mechanism.lengthScale();
    for (const Point& p : mechanism.points()) scale = std::max(scale, p.position.cwiseAbs().maxCoeff());
    Eigen::VectorXd residual;
    Eigen::MatrixXd jacobian;
    evaluateAll(mechanism, system, bodies, x, &residual, &jacobian, nullptr);
    // Angle rows are measured in length units (× L) for the convergence test.
    const auto norm = [&](const Eigen::VectorXd& f) {
        double sum = 0.0;
        for (Eigen::Index i = 0; i < f.size(); ++i) {
            const double v =
                system.rows[static_cast<std::size_t>(i)].angleType() ? f[i] * mechanism.lengthScale() : f[i];
            sum += v * v;
        }
        return std::sqrt(sum);
    };
    double f = norm(residual);
    double best = f;
    for (int iteration = 0; iteration < 60; ++iteration) {
        if (f <= 1e-13 * scale) return Outcome::success();
        const Eigen::FullPivLU<Eigen::MatrixXd> lu(jacobian);
        const Eigen::VectorXd step = -lu.solve(residual);
        const std::vector<BodyState> base(bodies.begin(), bodies.end());
        bool accepted = false;
        double lambda = 1.0;
        for (int h = 0; h < 30 && !accepted && step.allFinite(); ++h, lambda *= 0.5) {
            applyStep(bodies, base, step, lambda);
            evaluateAll(mechanism, system, bodies, x, &residual, nullptr, nullptr);
            const double trial = norm(residual);
            if (trial < f) {
                f = trial;
                accepted = true;
            }
        }
        if (!accepted) {
            std::copy(base.begin(), base.end(), bodies.begin());
            evaluateAll(mechanism, system, bodies, x, &residual, nullptr, nullptr);
            if (norm(residual) <= 1e-10 * scale) return Outcome::success();
            return fail(StepStatus::cannotAssemble, "position", kNewtonResidual, best);
        }
        best = std::min(best, f);
        evaluateAll(mechanism, system, bodies, x, &residual, &jacobian, nullptr);
    }
    if (f <= 1e-10 * scale) return Outcome::success();
    return fail(StepStatus::noConvergence, "position", kNewtonResidual, best);
}

Outcome globalKinematics(const Mechanism& mechanism, std::span<const ActuatorId> actuators, std::span<BodyState> bodies,
                         std::span<const double> x, std::span<const double> xd, std::span<const double> xdd)
{
    Outcome outcome = globalPositions(mechanism, actuators, bodies, x);
    if (!outcome.ok()) return outcome;
    const Indexed system = indexRows(mechanism, actuators);
    Eigen::MatrixXd jacobian;
    evaluateAll(mechanism, system, bodies, x, nullptr, &jacobian, nullptr);
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(jacobian);
    if (!lu.isInvertible()) return fail(StepStatus::singular, "velocity", "rank", static_cast<double>(lu.rank()));
    const auto n = static_cast<Eigen::Index>(system.rows.size());

    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n);
    for (Eigen::Index i = 0; i < n; ++i) {
        const int k = system.driver[static_cast<std::size_t>(i)];
        if (k >= 0) rhs[i] = xd[static_cast<std::size_t>(k)];
    }
    const Eigen::VectorXd qd = lu.solve(rhs);
    for (std::size_t l = 1; l < bodies.size(); ++l) {
        const auto c = static_cast<Eigen::Index>(3 * (l - 1));
        bodies[l].v = Vec2(qd[c], qd[c + 1]);
        bodies[l].omega = qd[c + 2];
    }

    Eigen::VectorXd quadratic;
    evaluateAll(mechanism, system, bodies, x, nullptr, nullptr, &quadratic);
    rhs = -quadratic;
    for (Eigen::Index i = 0; i < n; ++i) {
        const int k = system.driver[static_cast<std::size_t>(i)];
        if (k >= 0) rhs[i] += xdd[static_cast<std::size_t>(k)];
    }
    const Eigen::VectorXd qdd = lu.solve(rhs);
    for (std::size_t l = 1; l < bodies.size(); ++l) {
        const auto c = static_cast<Eigen::Index>(3 * (l - 1));
        bodies[l].a = Vec2(qdd[c], qdd[c + 1]);
        bodies[l].alpha = qdd[c + 2];
    }
    if (!qd.allFinite() || !qdd.allFinite()) return fail(StepStatus::singular, "velocity", "rank", 0.0);
    return Outcome::success();
}

Outcome globalMultipliers(const Mechanism& mechanism, std::span<const ActuatorId> actuators,
                          std::span<const BodyState> bodies, AnalysisMode mode, GlobalSolution& out)
{
    const Indexed system = indexRows(mechanism, actuators);
    const auto n = static_cast<Eigen::Index>(system.rows.size());
    out.rows = system.rows;
    out.multipliers = Eigen::VectorXd::Zero(n);
    out.efforts.assign(actuators.size(), 0.0);
    out.reactions.assign(mechanism.joints().size(), JointReaction{});

    // Centre-of-mass offsets d_G = R s_G (massless links: the frame origin).
    std::vector<Vec2> comOffset(bodies.size(), Vec2::Zero());
    for (std::size_t l = 1; l < bodies.size(); ++l) {
        const Link& link = mechanism.links()[l];
        if (link.mass) comOffset[l] = bodies[l].turn(link.mass->com - link.origin);
    }

    // Φ_q in centre-of-mass coordinates: r_O = r_G − d_G, so ∂Φ/∂phi|_G = ∂Φ/∂phi|_O − ∂Φ/∂r · d_G⊥.
    Eigen::MatrixXd jacobian;
    evaluateAll(mechanism, system, bodies, {}, nullptr, &jacobian, nullptr);
    for (std::size_t l = 1; l < bodies.size(); ++l) {
        const auto c = static_cast<Eigen::Index>(3 * (l - 1));
        const Vec2 t = perp(comOffset[l]);
        jacobian.col(c + 2) -= t.x() * jacobian.col(c) + t.y() * jacobian.col(c + 1);
    }

    // Q − M q̈ in centre-of-mass coordinates.
    Eigen::VectorXd generalized = Eigen::VectorXd::Zero(n);
    const auto addForce = [&](LinkId link, const Vec2& at, const Vec2& force) {
        if (link == kGround) return;
        const auto c = static_cast<Eigen::Index>(3 * (link.index() - 1));
        const Vec2 com = bodies[link.index()].r + comOffset[link.index()];
        generalized[c] += force.x();
        generalized[c + 1] += force.y();
        generalized[c + 2] += cross(at - com, force);
    };
    if (mode != AnalysisMode::kinematic) {
        for (std::size_t l = 1; l < bodies.size(); ++l) {
            const Link& link = mechanism.links()[l];
            if (!link.mass) continue;
            const BodyState& b = bodies[l];
            const Vec2 com = b.r + comOffset[l];
            const auto c = static_cast<Eigen::Index>(3 * (l - 1));
            addForce(LinkId{static_cast<std::uint32_t>(l)}, com, link.mass->mass * mechanism.gravity());
            if (mode == AnalysisMode::kinetostatic) {
                const Vec2 accelerationG = b.a + b.alpha * perp(comOffset[l]) - b.omega * b.omega * comOffset[l];
                generalized[c] -= link.mass->mass * accelerationG.x();
                generalized[c + 1] -= link.mass->mass * accelerationG.y();
                generalized[c + 2] -= link.mass->inertia * b.alpha;
            }
        }
        for (const Load& load : mechanism.loads()) {
            if (load.type == LoadType::force) {
                const BodyState& b = bodies[load.link.index()];
                const Vec2 force = load.followsLink ? b.turn(load.value) : load.value;
                addForce(load.link, b.position(mechanism.local(load.link, load.at)), force);
            }
            else if (load.type == LoadType::torque) {
                generalized[static_cast<Eigen::Index>(3 * (load.link.index() - 1) + 2)] += load.torque;
            }
            else {
                const BodyState& b0 = bodies[load.links[0].index()];
                const BodyState& b1 = bodies[load.links[1].index()];
                const Vec2 s0 = mechanism.local(load.links[0], load.points[0]);
                const Vec2 s1 = mechanism.local(load.links[1], load.points[1]);
                const Vec2 d = b1.position(s1) - b0.position(s0);
                const double length = d.norm();
                if (!(length > 0.0)) continue;
                const Vec2 e = d / length;
                const double tension = load.stiffness * (length - load.restLength) +
                                       load.damping * e.dot(b1.velocity(s1) - b0.velocity(s0));
                addForce(load.links[0], b0.position(s0), tension * e);
                addForce(load.links[1], b1.position(s1), -tension * e);
            }
        }
    }

    // Φ_qᵀ λ = Q − M q̈.
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(jacobian.transpose());
    if (!lu.isInvertible()) {
        std::vector<Eigen::Index> jointRows;
        for (Eigen::Index i = 0; i < n; ++i)
            if (system.rows[static_cast<std::size_t>(i)].joint) jointRows.push_back(i);
        const Eigen::MatrixXd joints = jacobian(jointRows, Eigen::all);
        const bool jointsRegular = Eigen::FullPivLU<Eigen::MatrixXd>(joints).rank() == joints.rows();
        return fail(jointsRegular ? StepStatus::deadPoint : StepStatus::singular, "reactions", "rank",
                    static_cast<double>(lu.rank()));
    }
    out.multipliers = lu.solve(generalized);
    if (!out.multipliers.allFinite()) {
        out.multipliers.setZero();
        return fail(StepStatus::singular, "reactions", "rank", 0.0);
    }

    for (Eigen::Index i = 0; i < n; ++i) {
        const Row& row = system.rows[static_cast<std::size_t>(i)];
        const double lambda = out.multipliers[i];
        const int k = system.driver[static_cast<std::size_t>(i)];
        if (k >= 0) out.efforts[static_cast<std::size_t>(k)] = -lambda;
        if (!row.joint) continue;
        const Joint& joint = mechanism.joint(*row.joint);
        const Vec2 at = bodies[joint.links[1].index()].position(mechanism.local(joint.links[1], joint.at));
        const LinkId on = joint.links[1] != kGround ? joint.links[1] : joint.links[0];
        const double sign = joint.links[1] != kGround ? 1.0 : -1.0;
        const auto c = static_cast<Eigen::Index>(3 * (on.index() - 1));
        const Vec2 force = -lambda * Vec2(jacobian(i, c), jacobian(i, c + 1));
        const double momentG = -lambda * jacobian(i, c + 2);
        const Vec2 com = bodies[on.index()].r + comOffset[on.index()];
        JointReaction& reaction = out.reactions[row.joint->index()];
        reaction.force += sign * force;
        if (joint.type == JointType::prismatic) reaction.moment += sign * (momentG - cross(at - com, force));
    }
    for (std::size_t j = 0; j < mechanism.joints().size(); ++j) {
        const Joint& joint = mechanism.joints()[j];
        if (joint.type == JointType::revolute) continue;
        out.reactions[j].normal = out.reactions[j].force.dot(bodies[joint.links[0].index()].turn(perp(joint.axis)));
    }
    return Outcome::success();
}

}  // namespace dyad
