// A compiled program: a plan turned once into a flat list of per-group kernels with every
// operand resolved (body and joint indices, local vectors, link lengths, masses, branch),
// evaluated by one forward pass (positions, velocities, accelerations) and one backward
// pass (each group's equilibrium: its joint reactions and its actuators' efforts). See
// docs/program.md.
//
//   const dyad::Program program = dyad::compile(mechanism, plan);   // immutable, shareable
//   dyad::ProgramState state(program);                              // one per thread
//   dyad::Outcome ok = dyad::evaluate(program, state, x, xd, xdd);
//   state.body(link).omega; state.reaction(joint).force; state.efforts()[0];
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dyad/assur/data.hpp"
#include "dyad/assur/kinematics.hpp"
#include "dyad/assur/plan.hpp"
#include "dyad/core/status.hpp"
#include "dyad/dynamics/kinetostatics.hpp"

namespace dyad {

/// What a program computes. The default is everything `analyze` writes: every body's
/// pose (with its unwrapped angle), velocity and acceleration, every joint reaction and
/// every actuator's effort. A program runs only the groups and stages the requested
/// outputs depend on (the Assur order tells which) and unwraps angles only where asked.
struct Outputs {
    bool allMotion = true;             ///< every body's motion (else only `motionOf`)
    std::vector<LinkId> motionOf;      ///< bodies whose pose, velocity, acceleration are wanted
    bool angles = true;                ///< the unwrapped angle phi of those bodies
    bool allReactions = true;          ///< every joint's reaction (else only `reactionsAt`)
    std::vector<JointId> reactionsAt;  ///< joints whose reaction is wanted
    bool efforts = true;               ///< the efforts of the plan's actuators
    /// The force analysis mode (default: the mechanism's). `kinematic` computes no forces.
    std::optional<AnalysisMode> mode;

    /// Everything analyze writes (the default).
    static Outputs everything() { return {}; }
    /// Positions, velocities, accelerations and angles of every body; no forces.
    static Outputs kinematics();
    /// Only the efforts of the plan's actuators.
    static Outputs effortsOnly();
    /// Only the reactions at the given joints.
    static Outputs reactions(std::vector<JointId> joints);
    /// Only the motion of the given points (each on the first moving link that lists it,
    /// as analyze reports it; a point only on ground needs nothing): no angles, no forces.
    static Outputs motionOfPoints(const Mechanism& mechanism, std::span<const PointId> points);
};

/// The kernel a group runs in a program: one closed-form kernel per pattern (fused forward
/// and backward passes, docs/program.md), the triad's, else the local Newton solve. The
/// kernels of the group kinds crank … triad are those kinds (same values and spellings as
/// GroupKind, dyad/assur/plan.hpp); drivenDyad, cylinderRRR, cylinderDyad and numeric are
/// kernels that are no group kind. A group runs its kind's kernel when it has one and the kernel takes the group; a
/// generic group holding a driver's row may run drivenDyad, cylinderRRR or cylinderDyad;
/// any other group runs numeric.
enum class KernelKind {
    crank = static_cast<int>(GroupKind::crank),
    slider = static_cast<int>(GroupKind::slider),
    revoluteDistance = static_cast<int>(GroupKind::revoluteDistance),
    revoluteSlot = static_cast<int>(GroupKind::revoluteSlot),
    prismaticSlot = static_cast<int>(GroupKind::prismaticSlot),
    RRR = static_cast<int>(GroupKind::RRR),
    RRP = static_cast<int>(GroupKind::RRP),
    RPR = static_cast<int>(GroupKind::RPR),
    PRP = static_cast<int>(GroupKind::PRP),
    RPP = static_cast<int>(GroupKind::RPP),
    triad = static_cast<int>(GroupKind::triad),  ///< class-III triad: warm-started Newton on its closure f(θ1)
    drivenDyad,    ///< two bodies holding a driver's row (the ping-pong table's {bar, wing})
    cylinderRRR,   ///< three bodies on four revolutes, a distance driver across the middle pin
    cylinderDyad,  ///< two bodies on two revolutes, a distance driver across their pin, a slot
    numeric,       ///< local Newton solve (generic groups; configurations the kernels decline)
};
/// The kernel's name: its group kind's ("crank", "revoluteSlot", "RRP", "triad"),
/// "drivenDyad", "cylinderRRR", "cylinderDyad" or "numeric".
std::string_view toString(KernelKind kind);

namespace detail {
struct ProgramData;
}

/// An immutable compiled plan. Copies share the compiled data (cheap); a program may be
/// evaluated by several threads at once, each with its own ProgramState. It keeps its own
/// copy of the mechanism and the plan, so it stays valid after they are destroyed.
class Program {
public:
    /// A number no other compile() gave (copies share it).
    [[nodiscard]] std::uint64_t id() const;
    /// "program #7 (four-bar: motor)": its id, the mechanism's name and the plan's actuators.
    [[nodiscard]] const std::string& name() const;
    [[nodiscard]] const Mechanism& mechanism() const;
    [[nodiscard]] const Plan& plan() const;
    [[nodiscard]] const Outputs& outputs() const;
    /// By plan group: the kernel the group runs.
    [[nodiscard]] KernelKind kernel(std::size_t group) const;
    /// By plan group: whether the forward (kinematic) pass runs it, and the backward pass.
    [[nodiscard]] bool runsForward(std::size_t group) const;
    [[nodiscard]] bool runsBackward(std::size_t group) const;
    /// Whether the program computes forces at all (an output asks for one and the mode is
    /// not kinematic).
    [[nodiscard]] bool computesForces() const;

private:
    friend Program compile(const Mechanism&, const Plan&, const Outputs&);
    friend class ProgramState;
    friend const detail::ProgramData& programData(const Program& program);
    std::shared_ptr<const detail::ProgramData> data_;
};

/// Compiles `plan` (decomposed from `mechanism`) for `outputs`. Throws std::invalid_argument
/// when the plan was not decomposed from this mechanism (its rows differ from the
/// mechanism's constraint rows for the plan's actuators) or an output names a link or joint
/// the mechanism does not have.
Program compile(const Mechanism& mechanism, const Plan& plan, const Outputs& outputs = Outputs::everything());

/// The evaluation state of one program: every body's state (by LinkId; bodies start at the
/// drawn configuration), the driver values last solved, the reactions (by JointId) and
/// efforts (by plan actuator), and every numeric workspace with its own scratch. Built from
/// a program and usable only with it: evaluating it with another program throws.
class ProgramState {
public:
    explicit ProgramState(const Program& program);

    [[nodiscard]] std::uint64_t programId() const { return programId_; }
    [[nodiscard]] const std::string& programName() const { return programName_; }
    [[nodiscard]] std::span<const BodyState> bodies() const { return bodies_; }
    [[nodiscard]] const BodyState& body(LinkId link) const { return bodies_.at(link.index()); }
    /// By JointId: exerted by the joint's links[0] on links[1] (zero where not computed).
    [[nodiscard]] std::span<const JointReaction> reactions() const { return reactions_; }
    [[nodiscard]] const JointReaction& reaction(JointId joint) const { return reactions_.at(joint.index()); }
    /// By plan actuator (Plan::actuators order).
    [[nodiscard]] std::span<const double> efforts() const { return efforts_; }
    /// The driver coordinates, rates and accelerations of the last stages solved everywhere.
    [[nodiscard]] std::span<const double> x() const { return x_; }
    [[nodiscard]] std::span<const double> xd() const { return xd_; }
    [[nodiscard]] std::span<const double> xdd() const { return xdd_; }
    /// Puts every body back at the drawn configuration (e.g. before a new sweep).
    void reset();

private:
    friend struct StateAccess;
    friend struct BatchStateAccess;  ///< batch.cpp: the unwrapped angles after a parallel batch
    std::uint64_t programId_ = 0;
    std::string programName_;
    std::vector<BodyState> bodies_, drawn_;
    std::vector<double> x_, xd_, xdd_;
    std::vector<GroupWorkspace> workspaces_;  ///< by plan group (numeric solves, closed-form fallbacks)
    Eigen::VectorXd multipliers_;             ///< by plan row (groups solved through their rows)
    std::vector<Wrench> effective_;           ///< by LinkId: loads, masses and the later groups' reactions
    std::vector<JointReaction> reactions_;
    std::vector<double> efforts_;
};

/// Positions, velocities and accelerations of the program's forward groups for the driver
/// values (one per plan actuator), from the state's previous configuration. Failures as
/// solveKinematics: the first stage that fails is reported, every earlier stage completed.
/// Throws std::invalid_argument for a state of another program ("solveMotion: the state
/// was built for program #3 (...), not for program #4 (...)") or wrong driver values.
Outcome solveMotion(const Program& program, ProgramState& state, std::span<const double> x, std::span<const double> xd,
                    std::span<const double> xdd);

/// The stage a failure of the backward pass names (solveForces, evaluate): the motion solved.
inline constexpr std::string_view kReactionsStage = "reactions";

/// Whether the motion of an evaluate() outcome solved: it is ok, or only its forces failed.
[[nodiscard]] inline bool motionSolved(const Outcome& outcome)
{
    return outcome.ok() || outcome.stage == kReactionsStage;
}

/// The backward pass in the state's own bodies: reactions and efforts (zero on failure).
Outcome solveForces(const Program& program, ProgramState& state);

/// The backward pass in another kinematic state of the same mechanism (e.g. the motion
/// program's state, for the forces under another actuator): `motion` holds one body state
/// per link.
Outcome solveForces(const Program& program, ProgramState& state, std::span<const BodyState> motion);

/// solveMotion, then (if it succeeded and the program computes forces) solveForces.
Outcome evaluate(const Program& program, ProgramState& state, std::span<const double> x, std::span<const double> xd,
                 std::span<const double> xdd);

}  // namespace dyad
