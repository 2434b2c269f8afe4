// The group-major passes of a batch (dyad/dynamics/batch.hpp, docs/program.md "Batches"):
// each step of a crank/RRR program (block_program.hpp) over a block of configurations at a
// time, in structure-of-arrays operands. Each loop computes, step by step, the kernel's
// own expressions of patterns/crank.cpp and patterns/rrr.cpp in the same order (hence the
// same bits as evaluate()), in plain doubles that the compiler vectorises; the checks the
// scalar kernels make set a flag by step instead of branching, and a block with a flag
// set is evaluated again step by step by the caller.
#pragma once

#include <cstddef>
#include <vector>

#include "block_program.hpp"

namespace dyad::detail {

/// Steps per block: the operands of a four-bar's block stay in the first-level cache.
inline constexpr std::size_t kBlockSteps = 256;

/// One body's motion over a block (as BodyState, component by component).
struct MotionArrays {
    double *x, *y, *phi, *c, *s, *vx, *vy, *omega, *ax, *ay, *alpha;
};

/// One body's effective wrench over a block.
struct WrenchArrays {
    double *fx, *fy, *moment;
};

/// One joint's reaction force over a block.
struct ForceArrays {
    double *fx, *fy;
};

/// The operands of one block of n steps: every array holds n values.
struct BlockArrays {
    BodyState ground;                     ///< the ground's state (the cranks' reference)
    std::vector<MotionArrays> bodies;     ///< by LinkId (ground's unused)
    std::vector<WrenchArrays> effective;  ///< by LinkId: zero before the backward pass
    std::vector<ForceArrays> reactions;   ///< by JointId
    std::vector<double*> efforts;         ///< by plan actuator
    const double* x = nullptr;            ///< the block's driver values, step-major
    const double* xd = nullptr;
    const double* xdd = nullptr;
    std::size_t actuators = 0;
    double* failed = nullptr;  ///< by step: zero before the passes, nonzero where a check failed
};

/// The forward pass over the block (the RRR bodies' unwrapped angles not set).
void forwardBlock(const BlockProgram& program, const BlockArrays& arrays, std::size_t n);
/// The backward pass over the block.
void backwardBlock(const BlockProgram& program, const BlockArrays& arrays, std::size_t n);

}  // namespace dyad::detail
