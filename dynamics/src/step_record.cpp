// The analysis' record of every step: flat arrays and the views that read them.
#include <fmt/format.h>

#include <algorithm>
#include <utility>

#include "dyad/dynamics/analysis.hpp"

namespace dyad {

namespace {

/// The outcome of every step that solved (what a view of a solved step refers to).
const Outcome& solvedOutcome()
{
    static const Outcome solved = Outcome::success();
    return solved;
}

/// `apply(array, length)` for every array of a force block of `steps` steps of `shape`.
template <class Apply>
void forEachArray(StepRecord::ForceBlock& block, const StepRecord::Shape& shape, std::size_t steps, const Apply& apply)
{
    const std::size_t sets = shape.sets();
    apply(block.outcome, steps * sets);
    apply(block.efforts, steps * shape.effortWidth);
    apply(block.convertedEfforts, steps * shape.effortWidth);
    apply(block.rates, steps * shape.rateWidth);
    apply(block.ratesSolved, steps * sets);
    apply(block.rateConditioning, steps * sets);
    apply(block.virtualPowerResidual, steps * sets);
    apply(block.reactions, steps * sets * shape.joints);
}

}  // namespace

StepRecord::Shape::Shape(std::size_t dofCount, std::size_t linkCount, std::size_t jointCount,
                         std::vector<std::size_t> setActuators)
    : dof(dofCount), links(linkCount), joints(jointCount), actuators(std::move(setActuators))
{
    for (std::size_t n : actuators) {
        effortAt.push_back(effortWidth);
        effortWidth += n;
        rateAt.push_back(rateWidth);
        rateWidth += n * dof;
    }
}

void StepRecord::ForceBlock::reserve(const Shape& shape, std::size_t steps)
{
    forEachArray(*this, shape, steps, [](auto& array, std::size_t length) { array.reserve(length); });
}

void StepRecord::ForceBlock::resize(const Shape& shape, std::size_t steps)
{
    forEachArray(*this, shape, steps, [](auto& array, std::size_t length) { array.resize(length); });
    std::fill(outcome.begin(), outcome.end(), kSolved);
    failures.clear();
}

const Outcome& StepRecord::ForceBlock::outcomeOf(const Shape& shape, std::size_t step, std::size_t set) const
{
    const std::uint32_t index = outcome[step * shape.sets() + set];
    return index == kSolved ? solvedOutcome() : failures[index];
}

void StepRecord::ForceBlock::setOutcome(const Shape& shape, std::size_t step, std::size_t set, const Outcome& solved)
{
    std::uint32_t& index = outcome[step * shape.sets() + set];
    if (solved.ok()) {
        index = kSolved;
        return;
    }
    index = static_cast<std::uint32_t>(failures.size());
    failures.push_back(solved);
}

template <bool Mutable>
BasicForceStep<Mutable> StepRecord::ForceBlock::view(const Shape& shape, std::size_t step, std::size_t set) const
{
    // A mutable view is made from a non-const record only (StepRecord::edit).
    auto& self = const_cast<ForceBlock&>(*this);
    using Block = std::conditional_t<Mutable, ForceBlock, const ForceBlock>;
    Block& block = self;
    const std::size_t n = shape.actuators[set], at = step * shape.sets() + set;
    const bool solved = block.ratesSolved[at] != 0;
    const auto rateSpan =
        std::span(block.rates).subspan(step * shape.rateWidth + shape.rateAt[set], solved ? n * shape.dof : 0);
    const std::size_t effortAt = step * shape.effortWidth + shape.effortAt[set];
    return BasicForceStep<Mutable>{
        .outcome = outcomeOf(shape, step, set),
        .efforts = std::span(block.efforts).subspan(effortAt, n),
        .rateRatios = shape.dof == 1 ? rateSpan : rateSpan.subspan(0, 0),
        .rates = rateSpan,
        .rateConditioning = block.rateConditioning[at],
        .convertedEfforts = std::span(block.convertedEfforts).subspan(effortAt, n),
        .reactions = std::span(block.reactions).subspan(at * shape.joints, shape.joints),
        .virtualPowerResidual = block.virtualPowerResidual[at],
    };
}

template BasicForceStep<false> StepRecord::ForceBlock::view<false>(const Shape&, std::size_t, std::size_t) const;
template BasicForceStep<true> StepRecord::ForceBlock::view<true>(const Shape&, std::size_t, std::size_t) const;

StepRecord::StepRecord(Shape shape, std::size_t steps, bool forces)
    : shape_(std::move(shape)), steps_(steps), forces_(forces), blocks_((steps + kBlockSteps - 1) / kBlockSteps)
{
    // Every array is allocated here, on the constructing thread, and filled (its memory
    // first touched) by the thread that records or solves its steps: no thread allocates
    // while the sweep runs, and the memory comes back from the allocator where the thread
    // that frees it can reuse it.
    for (std::size_t b = 0; b < blocks_.size(); ++b) {
        Block& block = blocks_[b];
        const std::size_t blockSteps = std::min(kBlockSteps, steps - b * kBlockSteps);
        block.coordinates.reserve(blockSteps * shape_.dof);
        block.kinematics.reserve(blockSteps);
        block.bodies.reserve(blockSteps * shape_.links);
        if (forces) block.forces.reserve(shape_, blockSteps);
    }
}

void StepRecord::append(std::span<const double> coordinates, const Outcome& kinematics,
                        std::span<const BodyState> bodies)
{
    if (appended_ >= steps_)
        throw std::logic_error(fmt::format("StepRecord: step {} appended to a record of {} steps", appended_, steps_));
    if (coordinates.size() != shape_.dof || bodies.size() != shape_.links)
        throw std::logic_error(
            fmt::format("StepRecord: a step of {} coordinates and {} bodies for a record of {} and {}",
                        coordinates.size(), bodies.size(), shape_.dof, shape_.links));
    Block& block = blocks_[appended_ / kBlockSteps];
    block.coordinates.insert(block.coordinates.end(), coordinates.begin(), coordinates.end());
    block.bodies.insert(block.bodies.end(), bodies.begin(), bodies.end());
    if (kinematics.ok())
        block.kinematics.push_back(ForceBlock::kSolved);
    else {
        block.kinematics.push_back(static_cast<std::uint32_t>(kinematicFailures_.size()));
        kinematicFailures_.push_back(kinematics);
    }
    ++appended_;
}

std::span<const BodyState> StepRecord::bodiesOf(std::size_t step) const
{
    if (step >= steps_)
        throw std::out_of_range(fmt::format("StepRecord: the bodies of step {} of a record of {} steps", step, steps_));
    const std::size_t b = step / kBlockSteps;
    return std::span(blocks_[b].bodies).subspan((step - b * kBlockSteps) * shape_.links, shape_.links);
}

StepRecord::ForceBlock& StepRecord::forces(std::size_t block)
{
    if (!forces_ || block >= blocks_.size())
        throw std::out_of_range(fmt::format("StepRecord: the forces of block {} of a record of {} blocks{}", block,
                                            blocks_.size(), forces_ ? "" : " without forces"));
    return blocks_[block].forces;
}

template <bool Mutable>
BasicAnalysisStep<Mutable> StepRecord::view(std::size_t step) const
{
    if (step >= appended_)
        throw std::out_of_range(fmt::format("StepRecord: step {} of a record of {} steps", step, appended_));
    auto& self = const_cast<StepRecord&>(*this);  // Mutable: made by edit() from a non-const record
    using Record = std::conditional_t<Mutable, StepRecord, const StepRecord>;
    Record& record = self;
    const std::size_t b = step / kBlockSteps, local = step - b * kBlockSteps;
    auto& block = record.blocks_[b];
    const std::uint32_t index = block.kinematics[local];
    const bool solved = index == ForceBlock::kSolved;
    return BasicAnalysisStep<Mutable>{
        .index = step,
        .coordinates = std::span(block.coordinates).subspan(local * shape_.dof, shape_.dof),
        .kinematics = solved ? solvedOutcome() : kinematicFailures_[index],
        .bodies = std::span(block.bodies).subspan(local * shape_.links, shape_.links),
        .forces = BasicStepForces<Mutable>(this, step, forces_ && solved ? shape_.sets() : 0),
    };
}

AnalysisStep StepRecord::at(std::size_t step) const { return view<false>(step); }

BasicAnalysisStep<true> StepRecord::edit(std::size_t step) { return view<true>(step); }

}  // namespace dyad
