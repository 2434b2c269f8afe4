// Closed-form equilibrium of the driver units and class-II dyads (docs/numerics.md,
// generalised to every closed-form layout of dyad/assur/closed_form.hpp).
//
// Each group is solved with the physical joint reactions as unknowns — a revolute's force
// f (on a body of the group), a prismatic's normal force ν·n and couple μ about a chosen
// point, a slot's normal force, a driver's effort — by moment balances about the points
// that eliminate the most unknowns, then mapped onto the row multipliers, whose
// generalized force on body b is −J_{r,b}ᵀ λ_r (dyad/assur/equations.hpp):
//   revolute [L0, L1]:   force λ on L1 at the pin, −λ on L0;
//   prismatic [L0, L1]:  onLine: force −λ_on·n on L1 at P (the `at` point of L1), +λ_on·n on L0
//                        at P; parallel: couple −λ_par on L1, +λ_par on L0; n = R_L0·axis⊥;
//   slot:                as the onLine row;
//   driveAngle:          couple −λ on L1, +λ on L0; driveOrientation: −λ on the link;
//   driveSlide:          force −λ·u on L1 at P, +λ·u on L0;  driveDistance: −λ·e on L1 at P1,
//                        +λ·e on L0 at P0 (e = unit P0→P1). So a driver's λ = −effort.
// W_b (the `effective` wrench) is what acts on b besides the group's rows; equilibrium
// W_b + Σ reactions = 0 is J_kkᵀ λ = W.
#include "dyad/dynamics/closed_form_reactions.hpp"

#include <cmath>
#include <optional>
#include <stdexcept>

#include "dyad/assur/closed_form.hpp"

namespace dyad {

namespace {

double ratioOrZero(double numerator, double denominator) { return denominator > 0.0 ? numerator / denominator : 0.0; }

bool singularSine(double sine) { return !(std::abs(sine) > kClosedFormSingularSine); }

/// Solves a1·f = b1, a2·f = b2 for the 2-vector f (a1×a2 ≠ 0).
Vec2 solveTwo(const Vec2& a1, const Vec2& a2, double b1, double b2)
{
    return (b2 * perp(a1) - b1 * perp(a2)) / cross(a1, a2);
}

struct Statics {
    const Mechanism& mechanism;
    const ClosedFormLayout& layout;
    std::span<const BodyState> bodies;
    std::span<const Wrench> effective;
    Eigen::VectorXd& lambda;
    /// The links, indexed without Mechanism::link's range check: every link of a layout is
    /// a joint's link (valid by construction) and bodies holds one entry per link.
    std::span<const Link> links = mechanism.links();

    [[nodiscard]] const BodyState& body(LinkId l) const { return bodies[l.index()]; }
    [[nodiscard]] const ClosedFormJoint& joint(int k) const { return layout.geometry[k]; }
    [[nodiscard]] const Vec2& pin(int k) const { return layout.geometry[k].point; }
    /// Current position of the point of body l drawn at `drawnPosition`.
    [[nodiscard]] Vec2 material(LinkId l, const Vec2& drawnPosition) const
    {
        return body(l).position(drawnPosition - links[l.index()].origin);
    }
    [[nodiscard]] Vec2 force(LinkId b) const { return effective[b.index()].force; }
    /// Moment of W_b about the point X.
    [[nodiscard]] double moment(LinkId b, const Vec2& X) const
    {
        return effective[b.index()].moment + cross(body(b).r - X, effective[b.index()].force);
    }
    /// Current normal n = R_L0·axis⊥ and axis u = R_L0·axis of a prismatic/slot joint.
    [[nodiscard]] Vec2 normal(int k) const { return body(joint(k).links[0]).turn(perp(joint(k).axis)); }
    [[nodiscard]] Vec2 axis(int k) const { return body(joint(k).links[0]).turn(joint(k).axis); }
    /// Current position of the joint's `at` point on links[1] (where its onLine force acts).
    [[nodiscard]] Vec2 linePoint(int k) const { return material(joint(k).links[1], pin(k)); }
    /// +1 if b is links[0] of the joint/row, −1 if links[1]: the sign of the rows' force on b.
    [[nodiscard]] static double side(const std::array<LinkId, 2>& links, LinkId b)
    {
        return links[1] == b ? -1.0 : 1.0;
    }

    /// Revolute k exerts `forceOnB` on b.
    void setRevolute(int k, LinkId b, const Vec2& forceOnB) const
    {
        const Vec2 f = joint(k).links[1] == b ? forceOnB : Vec2(-forceOnB);
        lambda[layout.jointRows[k][0]] = f.x();
        lambda[layout.jointRows[k][1]] = f.y();
    }
    /// Prismatic k exerts on b the force ν·n (n = normal(k)) and the moment μ about X.
    void setPrismatic(int k, LinkId b, double nu, double mu, const Vec2& X) const
    {
        const double sign = side(joint(k).links, b);
        lambda[layout.jointRows[k][1]] = sign * nu;
        lambda[layout.jointRows[k][0]] = sign * (mu - cross(linePoint(k) - X, nu * normal(k)));
    }
    /// Slot k exerts on b the force ν·n at its pin.
    void setSlot(int k, LinkId b, double nu) const { lambda[layout.jointRows[k][0]] = side(joint(k).links, b) * nu; }

    [[nodiscard]] Finding singular(double sine) const
    {
        // A singular equilibrium of the group holding a driver is that actuator's dead point.
        return Finding{layout.hasDriver ? StepStatus::deadPoint : StepStatus::singular, "transmission sine", sine};
    }
};

// ----- units ----------------------------------------------------------------------------

Finding crankMultipliers(const Statics& s, const Row& driver)
{
    const LinkId b = s.layout.bodies[0];
    const Vec2 O = s.material(b, s.pin(0));
    s.setRevolute(0, b, -s.force(b));
    const double torque = -s.moment(b, O);  // the driver's couple on b
    s.lambda[s.layout.driverRow] = Statics::side(driver.links, b) * torque;
    return {};
}

Finding sliderMultipliers(const Statics& s, const Row& driver)
{
    const LinkId b = s.layout.bodies[0];
    const Vec2 P = s.linePoint(0);
    const Vec2 F = s.force(b);
    // F + ν n + κ u = 0 (force κ·u of the driver at P), couple μ about P
    s.setPrismatic(0, b, -F.dot(s.normal(0)), -s.moment(b, P), P);
    s.lambda[s.layout.driverRow] = Statics::side(driver.links, b) * -F.dot(s.axis(0));
    return {};
}

Finding revoluteDistanceMultipliers(const Statics& s, const Row& driver)
{
    const LinkId b = s.layout.bodies[0];
    const Vec2 P0 = s.material(driver.links[0], s.layout.driverPoints[0]);
    const Vec2 P1 = s.material(driver.links[1], s.layout.driverPoints[1]);
    const Vec2 E = driver.links[1] == b ? P1 : P0;  // the driven point on b
    const Vec2 O = s.material(b, s.pin(0));
    const double length = (P1 - P0).norm();
    if (!(length > 0.0)) return s.singular(0.0);
    const Vec2 e = (P1 - P0) / length;
    const double arm = cross(E - O, e);
    const double sine = ratioOrZero(arm, (E - O).norm());
    if (singularSine(sine)) return s.singular(sine);
    // force κ·e at E; moments about the pivot O
    const double kappa = -s.moment(b, O) / arm;
    s.setRevolute(0, b, -s.force(b) - kappa * e);
    s.lambda[s.layout.driverRow] = Statics::side(driver.links, b) * kappa;
    return {};
}

Finding revoluteSlotMultipliers(const Statics& s)
{
    const LinkId b = s.layout.bodies[0];
    const Vec2 O = s.material(b, s.pin(0));
    const Vec2 P = s.linePoint(1);
    const Vec2 n = s.normal(1);
    const double arm = cross(P - O, n);
    const double sine = ratioOrZero(arm, (P - O).norm());
    if (singularSine(sine)) return s.singular(sine);
    const double nu = -s.moment(b, O) / arm;
    s.setSlot(1, b, nu);
    s.setRevolute(0, b, -s.force(b) - nu * n);
    return {};
}

Finding prismaticSlotMultipliers(const Statics& s)
{
    const LinkId b = s.layout.bodies[0];
    const Vec2 P = s.linePoint(1);
    // F + ν n_J + κ n_S = 0; the prismatic's couple about the pin P
    const TwoSlides normals = twoSlides(-s.force(b), s.normal(0), s.normal(1));
    if (singularSine(normals.sine)) return s.singular(normals.sine);
    s.setPrismatic(0, b, normals.s1, -s.moment(b, P), P);
    s.setSlot(1, b, normals.s2);
    return {};
}

// ----- dyads ----------------------------------------------------------------------------

/// RRR: moments of i and j about B give the external forces; B from i's balance.
Finding rrrMultipliers(const Statics& s)
{
    const LinkId i = s.layout.bodies[0];
    const LinkId j = s.layout.bodies[1];
    const Vec2 A = s.material(i, s.pin(0));
    const Vec2 B = s.material(i, s.pin(1));
    const Vec2 C = s.material(j, s.pin(2));
    const Vec2 ra = A - B;
    const Vec2 rc = C - B;
    const double det = cross(ra, rc);
    const double sine = ratioOrZero(det, ra.norm() * rc.norm());
    if (singularSine(sine)) return s.singular(sine);
    const Vec2 F = s.force(i) + s.force(j);
    const double p = -s.moment(i, B);
    const double q = s.moment(j, B) - cross(rc, F);
    const Vec2 fA = (p * rc - q * ra) / det;  // on i from a
    s.setRevolute(0, i, fA);
    s.setRevolute(1, i, -s.force(i) - fA);  // on i from j
    s.setRevolute(2, j, -F - fA);           // on j from c
    return {};
}

/// RRP: crank k, slider s. Along the guide and about B for k give the force at A.
Finding rrpMultipliers(const Statics& s)
{
    const LinkId k = s.layout.bodies[0];
    const LinkId slider = s.layout.bodies[1];
    const Vec2 A = s.material(k, s.pin(0));
    const Vec2 B = s.material(k, s.pin(1));
    const Vec2 u = s.axis(2);
    const Vec2 n = s.normal(2);
    const Vec2 ra = A - B;
    const double sine = ratioOrZero(u.dot(ra), ra.norm());
    if (singularSine(sine)) return s.singular(sine);
    const Vec2 F = s.force(k) + s.force(slider);
    // u·f_A = −F·u ;  r_a×f_A = −M_k(B)
    const Vec2 fA = solveTwo(u, perp(ra), -F.dot(u), -s.moment(k, B));
    s.setRevolute(0, k, fA);
    s.setRevolute(1, k, -s.force(k) - fA);
    s.setPrismatic(2, slider, -(F + fA).dot(n), -s.moment(slider, B), B);
    return {};
}

/// RPR (with offset): the prismatic's couple about C from j; along u and about C for i.
Finding rprMultipliers(const Statics& s)
{
    const LinkId i = s.layout.bodies[0];
    const LinkId j = s.layout.bodies[1];
    const Vec2 A = s.material(i, s.pin(0));
    const Vec2 C = s.material(j, s.pin(2));
    const Vec2 u = s.axis(1);
    const Vec2 n = s.normal(1);
    const Vec2 d = C - A;
    const double sine = ratioOrZero(u.dot(d), d.norm());
    if (singularSine(sine)) return s.singular(sine);
    const Vec2 Fi = s.force(i);
    const double mu = -s.moment(j, C);  // prismatic's moment on j about C
    // u·f_A = −F_i·u ;  (A−C)×f_A = −(M_i(C) + M_j(C))
    const Vec2 fA = solveTwo(u, perp(A - C), -Fi.dot(u), -(s.moment(i, C) + s.moment(j, C)));
    s.setRevolute(0, i, fA);
    s.setPrismatic(1, j, (Fi + fA).dot(n), mu, C);
    s.setRevolute(2, j, -Fi - s.force(j) - fA);
    return {};
}

/// PRP: the couples about B from each body, the normal forces from the total force.
Finding prpMultipliers(const Statics& s)
{
    const LinkId i = s.layout.bodies[0];
    const LinkId j = s.layout.bodies[1];
    const Vec2 B = s.material(i, s.pin(1));
    const Vec2 n1 = s.normal(0);
    const Vec2 n3 = s.normal(2);
    const TwoSlides normals = twoSlides(-(s.force(i) + s.force(j)), n1, n3);  // ν1 n1 + ν3 n3 = −F
    if (singularSine(normals.sine)) return s.singular(normals.sine);
    s.setPrismatic(0, i, normals.s1, -s.moment(i, B), B);
    s.setPrismatic(2, j, normals.s2, -s.moment(j, B), B);
    s.setRevolute(1, j, -s.force(j) - normals.s2 * n3);  // on j from i
    return {};
}

/// RPP (and PPR): X pinned at Z, slides on Y, Y slides on K. Y's forces give both normals.
Finding rppMultipliers(const Statics& s)
{
    const LinkId X = s.layout.bodies[0];
    const LinkId Y = s.layout.bodies[1];
    const Vec2 Z = s.material(X, s.pin(0));
    const Vec2 nXY = s.normal(1);
    const Vec2 nK = s.normal(2);
    // on Y: −νX nXY + νY nK = −F_Y  (νX n_XY is the force of Y on X)
    const TwoSlides normals = twoSlides(-s.force(Y), nXY, nK);
    if (singularSine(normals.sine)) return s.singular(normals.sine);
    const double nuX = -normals.s1;
    const double muX = -s.moment(X, Z);
    s.setRevolute(0, X, -s.force(X) - nuX * nXY);
    s.setPrismatic(1, X, nuX, muX, Z);
    s.setPrismatic(2, Y, normals.s2, muX - s.moment(Y, Z), Z);
    return {};
}

Finding dispatchMultipliers(const Statics& s, const ClosedFormLayout& layout, const Row* driver)
{
    switch (layout.pattern) {
    case ClosedFormPattern::crank: return crankMultipliers(s, *driver);
    case ClosedFormPattern::slider: return sliderMultipliers(s, *driver);
    case ClosedFormPattern::revoluteDistance: return revoluteDistanceMultipliers(s, *driver);
    case ClosedFormPattern::revoluteSlot: return revoluteSlotMultipliers(s);
    case ClosedFormPattern::prismaticSlot: return prismaticSlotMultipliers(s);
    case ClosedFormPattern::RRR: return rrrMultipliers(s);
    case ClosedFormPattern::RRP: return rrpMultipliers(s);
    case ClosedFormPattern::RPR: return rprMultipliers(s);
    case ClosedFormPattern::PRP: return prpMultipliers(s);
    case ClosedFormPattern::RPP: return rppMultipliers(s);
    }
    return {};
}

Outcome multipliersWithLayout(const Mechanism& mechanism, const Plan& plan, const Group& group,
                              const ClosedFormLayout& layout, std::span<const BodyState> bodies,
                              std::span<const Wrench> effective, Eigen::VectorXd& multipliers)
{
    if (bodies.size() < mechanism.links().size() || effective.size() < mechanism.links().size())
        throw std::invalid_argument("solveClosedFormMultipliers: bodies and effective need one entry per link");
    if (multipliers.size() != static_cast<Eigen::Index>(plan.rows.size()))
        throw std::invalid_argument("solveClosedFormMultipliers: multipliers need one entry per plan row");

    const Statics s{mechanism, layout, bodies, effective, multipliers};
    const Row* driver = layout.hasDriver ? &plan.rows[layout.driverRow] : nullptr;
    const Finding finding = dispatchMultipliers(s, layout, driver);
    if (finding.ok()) return Outcome::success();
    for (std::uint32_t r : group.rows) multipliers[r] = 0.0;  // no stale or unbounded values
    return named(finding, group.label(mechanism), "reactions");
}

/// A plan without cached layouts: derive the layout for this call (off the hot path).
[[gnu::noinline]] Outcome multipliersDerived(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                             std::span<const BodyState> bodies, std::span<const Wrench> effective,
                                             Eigen::VectorXd& multipliers)
{
    const std::optional<ClosedFormLayout> derived = closedFormLayout(mechanism, plan, group);
    if (!derived) return Outcome{StepStatus::noConvergence, group.label(mechanism), "reactions", "no closed form", 0.0};
    return multipliersWithLayout(mechanism, plan, group, *derived, bodies, effective, multipliers);
}

}  // namespace

Outcome solveClosedFormMultipliers(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                   std::span<const BodyState> bodies, std::span<const Wrench> effective,
                                   Eigen::VectorXd& multipliers)
{
    if (const ClosedFormLayout* layout = cachedClosedFormLayout(plan, group))
        return multipliersWithLayout(mechanism, plan, group, *layout, bodies, effective, multipliers);
    return multipliersDerived(mechanism, plan, group, bodies, effective, multipliers);
}

Outcome solveClosedFormMultipliers(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                   const ClosedFormLayout& layout, std::span<const BodyState> bodies,
                                   std::span<const Wrench> effective, Eigen::VectorXd& multipliers)
{
    return multipliersWithLayout(mechanism, plan, group, layout, bodies, effective, multipliers);
}

}  // namespace dyad
