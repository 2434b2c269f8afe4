// Shared by the plan's reactions and the compiled programs (not installed).
#pragma once

#include <span>

#include "dyad/assur/data.hpp"
#include "dyad/assur/equations.hpp"
#include "dyad/dynamics/kinetostatics.hpp"

namespace dyad {

/// Adds to `reaction` what a non-pin row of `joint` with multiplier λ exerts on the joint's
/// second link (Jᵀλ: the force −λ·∂Φ/∂r and, for a prismatic joint, the couple about the
/// joint's point); a joint on ground as its second link gets the opposite of the reaction
/// on the first.
inline void addJointRowReaction(const Mechanism& mechanism, const Joint& joint, const RowTerms& terms,
                                std::span<const BodyState> bodies, double lambda, JointReaction& reaction)
{
    const Vec2 at = bodies[joint.links[1].index()].position(mechanism.local(joint.links[1], joint.at));
    Vec2 force;
    double momentAtPoint;
    if (joint.links[1] != kGround) {
        const BodyState& b = bodies[joint.links[1].index()];
        force = -lambda * Vec2(terms.d1[0], terms.d1[1]);
        momentAtPoint = -lambda * terms.d1[2] - cross(at - b.r, force);
    }
    else {  // on ground: the opposite of the reaction on links[0]
        const BodyState& b = bodies[joint.links[0].index()];
        const Vec2 onFirst = -lambda * Vec2(terms.d0[0], terms.d0[1]);
        force = -onFirst;
        momentAtPoint = -(-lambda * terms.d0[2] - cross(at - b.r, onFirst));
    }
    reaction.force += force;
    if (joint.type == JointType::prismatic) reaction.moment += momentAtPoint;
}

}  // namespace dyad
