// The group-major form of a program for batches (dynamics/src/batch_blocks.cpp): its
// forward and backward steps when every one is a crank driven from ground or an RRR dyad
// and no load acts (the wrenches start at zero), else nothing.
#pragma once

#include <optional>
#include <vector>

#include "dyad/dynamics/program.hpp"
#include "patterns/patterns.hpp"

namespace dyad::detail {

/// One step of a pass: a crank's terms or an RRR dyad's (exactly one of them non-null).
struct BlockStep {
    const patterns::CrankTerms* crank = nullptr;
    const patterns::RRRTerms* rrr = nullptr;
};

struct BlockProgram {
    std::vector<BlockStep> forward;   ///< in solving order
    std::vector<BlockStep> backward;  ///< in the backward pass's order
};

/// The program's passes as crank and RRR steps, or nothing when a step runs another kernel,
/// a crank's angle is measured from a moving body, or the mechanism has loads.
std::optional<BlockProgram> blockProgram(const Program& program);

}  // namespace dyad::detail
