// The analysis' record of every step (StepRecord): its views, its bounds and what the
// force blocks hold.
#include <doctest/doctest.h>

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dyad/core/load.hpp"
#include "dyad/dynamics/analysis.hpp"

using namespace dyad;

namespace {

/// Two sets of one actuator each, 1 DOF, ground and one body, two joints.
StepRecord::Shape smallShape() { return StepRecord::Shape(1, 2, 2, {1, 1}); }

std::vector<BodyState> bodiesAt(double x)
{
    std::vector<BodyState> bodies(2);
    bodies[1].r = Vec2(x, 2 * x);
    bodies[1].setAngle(x);
    return bodies;
}

const Outcome kCannotAssemble{StepStatus::cannotAssemble, "RRR{coupler, rocker}", "position", "discriminant", -0.5};

}  // namespace

TEST_CASE("a step record: the shape's offsets, appended steps read back through views")
{
    const StepRecord::Shape shape(2, 3, 4, {2, 2, 1});
    CHECK(shape.sets() == 3);
    CHECK(shape.effortAt == std::vector<std::size_t>{0, 2, 4});
    CHECK(shape.effortWidth == 5);
    CHECK(shape.rateAt == std::vector<std::size_t>{0, 4, 8});
    CHECK(shape.rateWidth == 10);

    const std::size_t steps = StepRecord::kBlockSteps + 3;  // two blocks
    StepRecord record(smallShape(), steps, true);
    CHECK(record.empty());
    for (std::size_t k = 0; k < steps; ++k) {
        const double x = static_cast<double>(k);
        record.append(std::vector<double>{x}, k == 5 ? kCannotAssemble : Outcome::success(), bodiesAt(x));
    }
    REQUIRE(record.size() == steps);
    std::size_t seen = 0;
    for (const AnalysisStep& step : record) {
        CHECK(step.index == seen);
        REQUIRE(step.coordinates.size() == 1);
        CHECK(step.coordinates[0] == static_cast<double>(seen));
        REQUIRE(step.bodies.size() == 2);
        CHECK(step.bodies[1].r.x() == static_cast<double>(seen));
        CHECK(step.bodies[1].phi == static_cast<double>(seen));
        ++seen;
    }
    CHECK(seen == steps);
    // A failed step keeps its outcome and has no forces; a solved one has one per set.
    CHECK(describe(record[5].kinematics) == describe(kCannotAssemble));
    CHECK(record[5].forces.empty());
    CHECK(record[4].kinematics.ok());
    CHECK(record[4].forces.size() == 2);
    CHECK(record[steps - 1].bodies[1].r.y() == 2.0 * static_cast<double>(steps - 1));
}

TEST_CASE("a step record: misuse throws with the exact message, never reads past its arrays")
{
    StepRecord record(smallShape(), 2, true);
    record.append(std::vector<double>{0.0}, Outcome::success(), bodiesAt(0.0));
    CHECK_THROWS_WITH_AS((void)record[1], "StepRecord: step 1 of a record of 1 steps", std::out_of_range);
    CHECK_THROWS_WITH_AS((void)record[0].forces[2], "StepRecord: set 2 of a step with 2 sets", std::out_of_range);
    CHECK_THROWS_WITH_AS(record.append(std::vector<double>{0.0, 1.0}, Outcome::success(), bodiesAt(0.0)),
                         "StepRecord: a step of 2 coordinates and 2 bodies for a record of 1 and 2", std::logic_error);
    record.append(std::vector<double>{1.0}, Outcome::success(), bodiesAt(1.0));
    CHECK_THROWS_WITH_AS(record.append(std::vector<double>{2.0}, Outcome::success(), bodiesAt(2.0)),
                         "StepRecord: step 2 appended to a record of 2 steps", std::logic_error);
    CHECK_THROWS_WITH_AS((void)record.bodiesOf(2), "StepRecord: the bodies of step 2 of a record of 2 steps",
                         std::out_of_range);
    CHECK_THROWS_WITH_AS((void)record.forces(1), "StepRecord: the forces of block 1 of a record of 1 blocks",
                         std::out_of_range);
    StepRecord kinematic(smallShape(), 2, false);
    CHECK_THROWS_WITH_AS((void)kinematic.forces(0),
                         "StepRecord: the forces of block 0 of a record of 1 blocks without forces", std::out_of_range);
    kinematic.append(std::vector<double>{0.0}, Outcome::success(), bodiesAt(0.0));
    CHECK(kinematic[0].forces.empty());
}

TEST_CASE("a force block: outcomes, rates only where solved, the rate ratio of one DOF, edits seen by views")
{
    const StepRecord::Shape shape = smallShape();
    StepRecord record(shape, 1, true);
    record.append(std::vector<double>{0.0}, Outcome::success(), bodiesAt(0.0));
    StepRecord::ForceBlock& block = record.forces(0);
    block.resize(shape, 1);
    block.ratesSolved = {1, 0};
    block.rates = {0.25, 9.0};
    block.efforts = {3.0, std::nullopt};
    block.setOutcome(shape, 0, 1, kCannotAssemble);
    const AnalysisStep step = record[0];
    const ForceStep motion = step.forces[0];
    CHECK(motion.outcome.ok());
    REQUIRE(motion.rates.size() == 1);
    CHECK(motion.rates[0] == 0.25);
    REQUIRE(motion.rateRatios.size() == 1);  // one DOF: the rates are the rate ratios
    CHECK(motion.rateRatios[0] == 0.25);
    CHECK(motion.efforts[0] == 3.0);
    CHECK(motion.reactions.size() == 2);
    const ForceStep other = step.forces[1];
    CHECK(describe(other.outcome) == describe(kCannotAssemble));
    CHECK(other.rates.empty());  // the unit-rate solve failed: no rates, never zeros
    CHECK(other.rateRatios.empty());
    CHECK_FALSE(other.efforts[0].has_value());

    const BasicAnalysisStep<true> edited = record.edit(0);
    edited.bodies[1].omega = 7.0;
    edited.forces[0].efforts[0] = -1.0;
    edited.forces[0].virtualPowerResidual = 1e-12;
    CHECK(record[0].bodies[1].omega == 7.0);
    CHECK(record[0].forces[0].efforts[0] == -1.0);
    CHECK(record[0].forces[0].virtualPowerResidual == 1e-12);
    // Resized again, the block's outcomes are solved and its failures gone.
    block.resize(shape, 1);
    CHECK(record[0].forces[1].outcome.ok());
    CHECK(block.failures.empty());
}

TEST_CASE("analyze's record: a view per step, its index, forces by set where the kinematics solved")
{
    const Mechanism m = loadMechanism(std::string(DYAD_SAMPLES_DIR) + "/fourbar.yaml");
    const Analysis analysis = analyze(m);
    REQUIRE(analysis.steps.size() == static_cast<std::size_t>(m.motion().steps));
    REQUIRE(analysis.sets.size() == 2);
    for (std::size_t k = 0; k < analysis.steps.size(); ++k) {
        const AnalysisStep step = analysis.steps[k];
        CHECK(step.index == k);
        CHECK(step.coordinates[0] == m.motion().coordinate(0, static_cast<int>(k)));
        CHECK(step.bodies.size() == m.links().size());
        REQUIRE(step.forces.size() == (step.kinematics.ok() ? 2u : 0u));
        for (const ForceStep& f : step.forces) {
            CHECK(f.reactions.size() == m.joints().size());
            CHECK(f.efforts.size() == 1);
            if (f.outcome.ok()) CHECK(std::isfinite(*f.efforts[0]));
        }
    }
}
