// Per-evaluation state (Pinocchio's Model/Data split): the pose, velocity and
// acceleration of every body plus every buffer a plan's evaluation needs, allocated
// once when the Data is built so that a sweep step allocates nothing.
#pragma once

#include <Eigen/Dense>
#include <string_view>
#include <vector>

#include "dyad/assur/linear_algebra.hpp"
#include "dyad/assur/plan.hpp"
#include "dyad/core/mechanism.hpp"

namespace dyad {

/// The state of one body frame (see mechanism.hpp "Frames").
struct BodyState {
    // The three (16-byte aligned) vectors first, then the scalars: 96 bytes without padding
    // (interleaved, the alignment made it 112).
    Vec2 r{0.0, 0.0};  ///< origin position
    Vec2 v{0.0, 0.0};  ///< origin velocity
    Vec2 a{0.0, 0.0};  ///< origin acceleration
    double phi = 0.0;  ///< rotation from the drawn configuration (unwrapped)
    double c = 1.0;    ///< cos(phi)
    double s = 0.0;    ///< sin(phi)
    double omega = 0.0;
    double alpha = 0.0;

    void setAngle(double angle);
    /// Global position of a body-fixed vector / point given in local coordinates.
    [[nodiscard]] Vec2 turn(const Vec2& local) const { return rotate(local, c, s); }
    [[nodiscard]] Vec2 position(const Vec2& local) const { return r + turn(local); }
    [[nodiscard]] Vec2 velocity(const Vec2& local) const { return v + omega * perp(turn(local)); }
    [[nodiscard]] Vec2 acceleration(const Vec2& local) const
    {
        const Vec2 d = turn(local);
        return a + alpha * perp(d) - omega * omega * d;
    }
};

/// Workspace of one group's numeric solve.
struct GroupWorkspace {
    Eigen::MatrixXd jacobian;  ///< rows × 3·bodies
    Eigen::VectorXd residual, step, rhs;
    Eigen::PartialPivLU<Eigen::MatrixXd> lu;
    LinearScratch scratch;  ///< work vectors of the condition estimate and transposed solves
};

class Data {
public:
    /// Buffers for evaluating `plan`; bodies start at the drawn configuration.
    Data(const Mechanism& mechanism, const Plan& plan);

    std::vector<BodyState> bodies;       ///< by LinkId index; bodies[0] is ground (fixed)
    std::vector<double> x, xd, xdd;      ///< the plan's driver coordinates and their rates
    std::vector<GroupWorkspace> groups;  ///< by group index

    [[nodiscard]] const BodyState& body(LinkId id) const { return bodies[id.index()]; }
    [[nodiscard]] BodyState& body(LinkId id) { return bodies[id.index()]; }
};

/// Throws std::invalid_argument unless `data` has the sizes a Data built for `plan` of
/// `mechanism` has: one body state per link, one driver value per plan actuator, one
/// workspace per group sized for its rows and unknowns (O(groups) size compares). Every
/// public function taking a plan and a Data calls it, so that a Data of another plan is
/// refused instead of written out of bounds, e.g. "solveKinematics: the Data was not built
/// for this plan: group 1 (triad{ternary, l1, l2, l3}) has 12 rows and 12 unknowns, its
/// workspace is 9×9".
void checkData(const Mechanism& mechanism, const Plan& plan, const Data& data, std::string_view function);

}  // namespace dyad
