// Random closed-form cases (every kind of dyad/assur/closed_form.hpp on random geometries)
// and the row-equation checks of test_closed_form.cpp.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "dyad/assur/closed_form.hpp"
#include "dyad/assur/equations.hpp"
#include "builder.hpp"

namespace closed_form_test {

using namespace dyad;
using test::MechanismBuilder;
using States = std::vector<BodyState>;
using StateView = std::span<const BodyState>;

struct Rng {
    std::mt19937 engine;
    double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(engine); }
    Vec2 point(double half = 1.0) { return {uniform(-half, half), uniform(-half, half)}; }
    Vec2 unit()
    {
        const double t = uniform(-std::numbers::pi, std::numbers::pi);
        return {std::cos(t), std::sin(t)};
    }
    bool coin(double p = 0.5) { return uniform(0.0, 1.0) < p; }
};

using StateFunction = std::function<double(const Mechanism&, StateView)>;

/// One closed-form group of a test mechanism. The known bodies have no joints of their own,
/// so every row of the mechanism belongs to the group; the test sets their states freely.
struct Case {
    Mechanism mechanism;
    Plan plan;
    std::vector<LinkId> known;  ///< moving bodies outside the group
    StateFunction branch;       ///< σ read off a state (the test's own formula)
    StateFunction sine;         ///< |transmission sine| at a state (the test's own formula)

    [[nodiscard]] const Group& group() const { return plan.groups[0]; }
};

// ----- small geometry helpers (independent of the library's closed forms) ---------------

inline Vec2 pointOn(const Mechanism& m, StateView q, const std::string& link, const std::string& point)
{
    const LinkId l = m.linkId(link);
    return q[l.index()].position(m.local(l, m.pointId(point)));
}

/// Current direction of a prismatic/slot joint's axis (fixed in its first link).
inline Vec2 axisNow(const Mechanism& m, StateView q, const std::string& joint)
{
    const Joint& j = m.joint(m.jointId(joint));
    return q[j.links[0].index()].turn(j.axis);
}

inline double signOf(double v) { return v < 0.0 ? -1.0 : 1.0; }

inline States drawnStates(const Mechanism& m)
{
    States q(m.links().size());
    for (std::size_t l = 0; l < q.size(); ++l) q[l].r = m.links()[l].origin;
    return q;
}

inline std::vector<double> drawnCoordinates(const Mechanism& m, const Plan& plan)
{
    std::vector<double> x;
    for (ActuatorId a : plan.actuators) x.push_back(drawnCoordinate(m, a));
    return x;
}

inline bool finite(const BodyState& b)
{
    for (double v : {b.r.x(), b.r.y(), b.phi, b.c, b.s, b.v.x(), b.v.y(), b.omega, b.a.x(), b.a.y(), b.alpha})
        if (!std::isfinite(v)) return false;
    return true;
}

inline bool allFinite(StateView q)
{
    return std::all_of(q.begin(), q.end(), [](const BodyState& b) { return finite(b); });
}

/// The row's driver coordinate (0 for joint rows).
inline double rowValue(const Plan& plan, const Row& row, std::span<const double> x)
{
    if (!row.actuator) return 0.0;
    for (std::size_t k = 0; k < plan.actuators.size(); ++k)
        if (plan.actuators[k] == *row.actuator) return x[k];
    return 0.0;
}

// ----- building cases --------------------------------------------------------------------

inline void addPoints(MechanismBuilder& b, Rng& rng, std::initializer_list<const char*> names)
{
    for (const char* n : names) {
        const Vec2 p = rng.point();
        b.point(n, p.x(), p.y());
    }
}

/// A known body carrying `points`: ground (30 %) or a moving link whose frame origin is an
/// extra point off the joints. Returns the link's name.
inline std::string addKnown(MechanismBuilder& b, Rng& rng, const std::string& name, const std::string& p,
                            const std::string& q = "")
{
    if (rng.coin(0.3)) {
        b.ground({p});
        if (!q.empty()) b.ground({q});
        return "ground";
    }
    const std::string origin = "O" + name;
    addPoints(b, rng, {origin.c_str()});
    if (q.empty())
        b.link(name, {origin, p});
    else
        b.link(name, {origin, p, q});
    return name;
}

/// A body of the group with points p, q: its frame origin is either p or an extra point.
inline void addMoving(MechanismBuilder& b, Rng& rng, const std::string& name, const std::string& p,
                      const std::string& q)
{
    if (rng.coin()) {
        b.link(name, {p, q});
        return;
    }
    const std::string origin = "O" + name;
    addPoints(b, rng, {origin.c_str()});
    b.link(name, {origin, p, q});
}

inline void revolute(MechanismBuilder& b, Rng& rng, const std::string& at, const std::string& l0, const std::string& l1)
{
    if (rng.coin())
        b.revolute(at, l0, l1);
    else
        b.revolute(at, l1, l0);
}

inline Case makeCase(const MechanismBuilder& builder, GroupKind kind, std::vector<std::string> links,
                     std::vector<std::string> actuators, StateFunction branch, StateFunction sine)
{
    Mechanism m = builder.build();
    Plan plan;
    for (const auto& a : actuators) plan.actuators.push_back(m.actuatorId(a));
    plan.rows = constraintRows(m, plan.actuators);
    Group g;
    g.kind = kind;
    g.assurClass = links.size() == 1 ? 1 : 2;
    for (const auto& l : links) g.links.push_back(m.linkId(l));
    for (std::uint32_t r = 0; r < plan.rows.size(); ++r) g.rows.push_back(r);
    const auto inGroup = [&](LinkId l) { return std::find(g.links.begin(), g.links.end(), l) != g.links.end(); };
    for (std::uint32_t j = 0; j < m.joints().size(); ++j) {
        const Joint& joint = m.joints()[j];
        (inGroup(joint.links[0]) && inGroup(joint.links[1]) ? g.internalJoints : g.externalJoints)
            .push_back(JointId{j});
    }
    g.drivers = plan.actuators;
    g.solver = SolverKind::closedForm;
    plan.groupOfLink.assign(m.links().size(), -1);
    for (LinkId l : g.links) plan.groupOfLink[l.index()] = 0;
    plan.groups.push_back(g);
    plan.groups[0].branch = closedFormBranch(m, plan, plan.groups[0]);
    std::vector<LinkId> known;
    for (std::uint32_t l = 1; l < m.links().size(); ++l)
        if (!inGroup(LinkId{l})) known.push_back(LinkId{l});
    return Case{std::move(m), std::move(plan), std::move(known), std::move(branch), std::move(sine)};
}

inline double one(const Mechanism&, StateView) { return 1.0; }

inline Case rrrCase(Rng& rng)
{
    MechanismBuilder b("RRR");
    addPoints(b, rng, {"A", "B", "C"});
    const std::string a = addKnown(b, rng, "a", "A");
    const std::string c = addKnown(b, rng, "c", "C");
    addMoving(b, rng, "i", "A", "B");
    addMoving(b, rng, "j", "B", "C");
    revolute(b, rng, "A", a, "i");
    revolute(b, rng, "B", "i", "j");
    revolute(b, rng, "C", "j", c);
    const auto points = [a, c](const Mechanism& m, StateView q) {
        return std::array<Vec2, 3>{pointOn(m, q, a, "A"), pointOn(m, q, "i", "B"), pointOn(m, q, c, "C")};
    };
    return makeCase(
        b, GroupKind::RRR, {"i", "j"}, {},
        [points](const Mechanism& m, StateView q) {
            const auto [A, B, C] = points(m, q);
            return signOf(cross(C - A, B - A));
        },
        [points](const Mechanism& m, StateView q) {
            const auto [A, B, C] = points(m, q);
            return std::abs(cross(B - A, B - C)) / ((B - A).norm() * (B - C).norm());
        });
}

/// RRP: crank i (A to a), B, slider j on c. `mirrored`: the same group with its links in the
/// other order, {j, i} (read as PRR, solved as RRP).
inline Case rrpCase(Rng& rng, bool mirrored)
{
    MechanismBuilder b(mirrored ? "PRR" : "RRP");
    addPoints(b, rng, {"A", "B", "Pj", "Pc"});
    const std::string a = addKnown(b, rng, "a", "A");
    const std::string c = addKnown(b, rng, "c", "Pc");
    addMoving(b, rng, "i", "A", "B");
    addMoving(b, rng, "j", "B", "Pj");
    revolute(b, rng, "A", a, "i");
    revolute(b, rng, "B", "i", "j");
    const Vec2 axis = rng.unit();
    if (rng.coin())
        b.prismatic("P", c, "j", rng.coin() ? "B" : "Pj", axis.x(), axis.y());
    else
        b.prismatic("P", "j", c, "Pc", axis.x(), axis.y());
    const auto terms = [a](const Mechanism& m, StateView q) {
        return std::pair{Vec2(pointOn(m, q, "i", "B") - pointOn(m, q, a, "A")), axisNow(m, q, "P")};
    };
    return makeCase(
        b, GroupKind::RRP, mirrored ? std::vector<std::string>{"j", "i"} : std::vector<std::string>{"i", "j"}, {},
        [terms](const Mechanism& m, StateView q) {
            const auto [r1, u] = terms(m, q);
            return signOf(r1.dot(u));
        },
        [terms](const Mechanism& m, StateView q) {
            const auto [r1, u] = terms(m, q);
            return std::abs(r1.dot(u)) / r1.norm();
        });
}

inline Case rprCase(Rng& rng)
{
    MechanismBuilder b("RPR");
    addPoints(b, rng, {"A", "C", "Pi", "Pj"});
    const std::string a = addKnown(b, rng, "a", "A");
    const std::string c = addKnown(b, rng, "c", "C");
    addMoving(b, rng, "i", "A", "Pi");
    addMoving(b, rng, "j", "C", "Pj");
    revolute(b, rng, "A", a, "i");
    revolute(b, rng, "C", "j", c);
    const Vec2 axis = rng.unit();
    if (rng.coin())
        b.prismatic("P", "i", "j", rng.coin() ? "C" : "Pj", axis.x(), axis.y());
    else
        b.prismatic("P", "j", "i", rng.coin() ? "A" : "Pi", axis.x(), axis.y());
    const auto terms = [a, c](const Mechanism& m, StateView q) {
        return std::pair{Vec2(pointOn(m, q, c, "C") - pointOn(m, q, a, "A")), axisNow(m, q, "P")};
    };
    return makeCase(
        b, GroupKind::RPR, {"i", "j"}, {},
        [terms](const Mechanism& m, StateView q) {
            const auto [d, u] = terms(m, q);
            return signOf(d.dot(u));
        },
        [terms](const Mechanism& m, StateView q) {
            const auto [d, u] = terms(m, q);
            return std::abs(d.dot(u)) / d.norm();
        });
}

inline Case prpCase(Rng& rng)
{
    MechanismBuilder b("PRP");
    addPoints(b, rng, {"B", "Pi", "Pj", "Pa", "Pc"});
    const std::string a = addKnown(b, rng, "a", "Pa");
    const std::string c = addKnown(b, rng, "c", "Pc");
    addMoving(b, rng, "i", "B", "Pi");
    addMoving(b, rng, "j", "B", "Pj");
    revolute(b, rng, "B", "i", "j");
    const Vec2 u1 = rng.unit();
    const Vec2 u3 = rng.unit();
    if (rng.coin())
        b.prismatic("P1", a, "i", rng.coin() ? "B" : "Pi", u1.x(), u1.y());
    else
        b.prismatic("P1", "i", a, "Pa", u1.x(), u1.y());
    if (rng.coin())
        b.prismatic("P3", c, "j", rng.coin() ? "B" : "Pj", u3.x(), u3.y());
    else
        b.prismatic("P3", "j", c, "Pc", u3.x(), u3.y());
    return makeCase(b, GroupKind::PRP, {"i", "j"}, {}, one, [](const Mechanism& m, StateView q) {
        return std::abs(cross(axisNow(m, q, "P1"), axisNow(m, q, "P3")));
    });
}

/// RPP: i pinned to a at A, slides on j (P2), j slides on c (P3). `mirrored`: the links in
/// the other order, {j, i} (read as PPR, solved as RPP).
inline Case rppCase(Rng& rng, bool mirrored)
{
    MechanismBuilder b(mirrored ? "PPR" : "RPP");
    addPoints(b, rng, {"A", "Pi", "Pj", "Qj", "Pc"});
    const std::string a = addKnown(b, rng, "a", "A");
    const std::string c = addKnown(b, rng, "c", "Pc");
    addMoving(b, rng, "i", "A", "Pi");
    addMoving(b, rng, "j", "Pj", "Qj");
    revolute(b, rng, "A", a, "i");
    const Vec2 u2 = rng.unit();
    const Vec2 u3 = rng.unit();
    if (rng.coin())
        b.prismatic("P2", "i", "j", rng.coin() ? "Pj" : "Qj", u2.x(), u2.y());
    else
        b.prismatic("P2", "j", "i", rng.coin() ? "A" : "Pi", u2.x(), u2.y());
    if (rng.coin())
        b.prismatic("P3", "j", c, "Pc", u3.x(), u3.y());
    else
        b.prismatic("P3", c, "j", rng.coin() ? "Pj" : "Qj", u3.x(), u3.y());
    return makeCase(
        b, GroupKind::RPP, mirrored ? std::vector<std::string>{"j", "i"} : std::vector<std::string>{"i", "j"}, {}, one,
        [](const Mechanism& m, StateView q) { return std::abs(cross(axisNow(m, q, "P2"), axisNow(m, q, "P3"))); });
}

/// Crank: b pinned at O to a known body, turned by an angle actuator at O or an
/// orientation actuator.
inline Case crankCase(Rng& rng)
{
    MechanismBuilder b("crank");
    addPoints(b, rng, {"O", "E"});
    const std::string k = addKnown(b, rng, "a", "O");
    addMoving(b, rng, "b", "O", "E");
    revolute(b, rng, "O", k, "b");
    if (rng.coin())
        b.angle("motor", "O");
    else
        b.orientation("motor", "b");
    return makeCase(b, GroupKind::crank, {"b"}, {"motor"}, one, one);
}

inline Case sliderCase(Rng& rng)
{
    MechanismBuilder b("slider");
    addPoints(b, rng, {"P", "E", "Q"});
    const std::string k = addKnown(b, rng, "a", "Q");
    addMoving(b, rng, "b", "P", "E");
    const Vec2 u = rng.unit();
    if (rng.coin())
        b.prismatic("J", k, "b", rng.coin() ? "P" : "E", u.x(), u.y());
    else
        b.prismatic("J", "b", k, "Q", u.x(), u.y());
    b.slide("ram", "J");
    return makeCase(b, GroupKind::slider, {"b"}, {"ram"}, one, one);
}

inline Case revoluteDistanceCase(Rng& rng)
{
    MechanismBuilder b("revolute + distance");
    addPoints(b, rng, {"O", "E", "F"});
    const std::string k = addKnown(b, rng, "a", "O");
    const std::string far = addKnown(b, rng, "c", "F");
    addMoving(b, rng, "b", "O", "E");
    revolute(b, rng, "O", k, "b");
    if (rng.coin())
        b.distance("cylinder", "E", "b", "F", far);
    else
        b.distance("cylinder", "F", far, "E", "b");
    const auto points = [k, far](const Mechanism& m, StateView q) {
        return std::array<Vec2, 3>{pointOn(m, q, k, "O"), pointOn(m, q, "b", "E"), pointOn(m, q, far, "F")};
    };
    return makeCase(
        b, GroupKind::revoluteDistance, {"b"}, {"cylinder"},
        [points](const Mechanism& m, StateView q) {
            const auto [O, E, F] = points(m, q);
            return signOf(cross(F - O, E - O));
        },
        [points](const Mechanism& m, StateView q) {
            const auto [O, E, F] = points(m, q);
            return std::abs(cross(E - O, (E - F).normalized())) / (E - O).norm();
        });
}

inline Case revoluteSlotCase(Rng& rng)
{
    MechanismBuilder b("revolute + slot");
    addPoints(b, rng, {"O", "P", "Q"});
    const std::string k = addKnown(b, rng, "a", "O");
    const std::string m = addKnown(b, rng, "c", "Q");
    addMoving(b, rng, "b", "O", "P");
    revolute(b, rng, "O", k, "b");
    const Vec2 u = rng.unit();
    const bool pinOnBody = rng.coin();
    if (pinOnBody)
        b.slot("S", m, "b", "P", u.x(), u.y());
    else
        b.slot("S", "b", m, "Q", u.x(), u.y());
    const auto terms = [k, m, pinOnBody](const Mechanism& mech, StateView q) {
        const Vec2 pin = pinOnBody ? pointOn(mech, q, "b", "P") : pointOn(mech, q, m, "Q");
        return std::pair{Vec2(pin - pointOn(mech, q, k, "O")), axisNow(mech, q, "S")};
    };
    return makeCase(
        b, GroupKind::revoluteSlot, {"b"}, {},
        [terms](const Mechanism& mech, StateView q) {
            const auto [r, u] = terms(mech, q);
            return signOf(r.dot(u));
        },
        [terms](const Mechanism& mech, StateView q) {
            const auto [r, u] = terms(mech, q);
            return std::abs(r.dot(u)) / r.norm();
        });
}

inline Case prismaticSlotCase(Rng& rng)
{
    MechanismBuilder b("prismatic + slot");
    addPoints(b, rng, {"P", "E", "Q", "R"});
    const std::string k = addKnown(b, rng, "a", "Q");
    const std::string m = addKnown(b, rng, "c", "R");
    addMoving(b, rng, "b", "P", "E");
    const Vec2 uJ = rng.unit();
    const Vec2 uS = rng.unit();
    if (rng.coin())
        b.prismatic("J", k, "b", rng.coin() ? "P" : "E", uJ.x(), uJ.y());
    else
        b.prismatic("J", "b", k, "Q", uJ.x(), uJ.y());
    if (rng.coin())
        b.slot("S", m, "b", rng.coin() ? "P" : "E", uS.x(), uS.y());
    else
        b.slot("S", "b", m, "R", uS.x(), uS.y());
    return makeCase(b, GroupKind::prismaticSlot, {"b"}, {}, one, [](const Mechanism& mech, StateView q) {
        return std::abs(cross(axisNow(mech, q, "J"), axisNow(mech, q, "S")));
    });
}

using Factory = std::function<Case(Rng&)>;

struct Kind {
    std::string name;
    Factory factory;
};

inline std::vector<Kind> allKinds()
{
    return {{"RRR", rrrCase},
            {"RRP", [](Rng& r) { return rrpCase(r, false); }},
            {"PRR", [](Rng& r) { return rrpCase(r, true); }},
            {"RPR", rprCase},
            {"PRP", prpCase},
            {"RPP", [](Rng& r) { return rppCase(r, false); }},
            {"PPR", [](Rng& r) { return rppCase(r, true); }},
            {"crank", crankCase},
            {"slider", sliderCase},
            {"revolute + distance", revoluteDistanceCase},
            {"revolute + slot", revoluteSlotCase},
            {"prismatic + slot", prismaticSlotCase}};
}

/// Moves the known bodies and the driver coordinates away from the drawing by up to `size`
/// (lengths ~1, angles in rad).
inline void perturb(const Case& cs, Rng& rng, States& q, std::vector<double>& x, double size)
{
    for (LinkId l : cs.known) {
        q[l.index()].r += size * rng.point();
        q[l.index()].setAngle(size * rng.uniform(-1.0, 1.0));
    }
    for (double& value : x) value += size * rng.uniform(-1.0, 1.0);
}

/// Random rates of the known bodies; returns (xd, xdd).
inline std::pair<std::vector<double>, std::vector<double>> randomRates(const Case& cs, Rng& rng, States& q)
{
    for (LinkId l : cs.known) {
        BodyState& b = q[l.index()];
        b.v = rng.point();
        b.omega = rng.uniform(-1.0, 1.0);
        b.a = rng.point();
        b.alpha = rng.uniform(-1.0, 1.0);
    }
    std::vector<double> xd, xdd;
    for (std::size_t k = 0; k < cs.plan.actuators.size(); ++k) {
        xd.push_back(rng.uniform(-1.0, 1.0));
        xdd.push_back(rng.uniform(-1.0, 1.0));
    }
    return {xd, xdd};
}

/// Column offset of a group body in the group's Jacobian, or −1.
inline int columnOf(const Group& g, LinkId l)
{
    for (std::size_t k = 0; k < g.links.size(); ++k)
        if (g.links[k] == l) return static_cast<int>(3 * k);
    return -1;
}

/// J_kk of the group's rows (rows × 3·bodies) from evaluateRow.
inline Eigen::MatrixXd groupJacobian(const Case& cs, StateView q, std::span<const double> x)
{
    const Group& g = cs.group();
    Eigen::MatrixXd J =
        Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(g.rows.size()), static_cast<Eigen::Index>(3 * g.links.size()));
    for (std::size_t k = 0; k < g.rows.size(); ++k) {
        const Row& row = cs.plan.rows[g.rows[k]];
        const RowTerms t = evaluateRow(cs.mechanism, row, q, rowValue(cs.plan, row, x));
        for (int side = 0; side < 2; ++side) {
            const int col = columnOf(g, row.links[side]);
            if (col < 0) continue;
            const auto& d = side == 0 ? t.d0 : t.d1;
            for (int c = 0; c < 3; ++c) J(static_cast<Eigen::Index>(k), col + c) += d[c];
        }
    }
    return J;
}

/// Newton on the group's rows (the numeric reference), from the state in q.
inline bool newtonSolve(const Case& cs, States& q, std::span<const double> x)
{
    const Group& g = cs.group();
    const auto n = static_cast<Eigen::Index>(g.rows.size());
    for (int iteration = 0; iteration < 60; ++iteration) {
        Eigen::VectorXd residual(n);
        for (Eigen::Index k = 0; k < n; ++k) {
            const Row& row = cs.plan.rows[g.rows[static_cast<std::size_t>(k)]];
            residual[k] = evaluateRow(cs.mechanism, row, q, rowValue(cs.plan, row, x)).residual;
        }
        if (residual.lpNorm<Eigen::Infinity>() < 1e-14) return true;
        const Eigen::VectorXd step = groupJacobian(cs, q, x).fullPivLu().solve(-residual);
        if (!step.allFinite()) return false;
        for (std::size_t k = 0; k < g.links.size(); ++k) {
            BodyState& b = q[g.links[k].index()];
            b.r += step.segment<2>(static_cast<Eigen::Index>(3 * k));
            b.setAngle(b.phi + step[static_cast<Eigen::Index>(3 * k + 2)]);
        }
    }
    return false;
}

/// |Φ| of every row of the group (angle rows wrapped), and |c − cos φ|, |s − sin φ|.
inline double positionResidual(const Case& cs, StateView q, std::span<const double> x)
{
    double worst = 0.0;
    for (std::uint32_t r : cs.group().rows) {
        const Row& row = cs.plan.rows[r];
        worst = std::max(worst, std::abs(evaluateRow(cs.mechanism, row, q, rowValue(cs.plan, row, x)).residual));
    }
    for (LinkId l : cs.group().links) {
        const BodyState& b = q[l.index()];
        worst = std::max({worst, std::abs(b.c - std::cos(b.phi)), std::abs(b.s - std::sin(b.phi))});
    }
    return worst;
}

/// max |J q̇ − ẋ| (velocity) or |J q̈ + c − ẍ| (acceleration) over the group's rows, with the
/// known bodies' rates included; and the largest rate involved (for a relative bound).
inline std::pair<double, double> rateResidual(const Case& cs, StateView q, std::span<const double> rates,
                                              bool acceleration)
{
    double worst = 0.0;
    double largest = 1.0;
    for (std::uint32_t r : cs.group().rows) {
        const Row& row = cs.plan.rows[r];
        const RowTerms t = evaluateRow(cs.mechanism, row, q, 0.0);
        double value = acceleration ? t.quadratic : 0.0;
        for (int side = 0; side < 2; ++side) {
            const BodyState& b = q[row.links[side].index()];
            const auto& d = side == 0 ? t.d0 : t.d1;
            const Vec2 lin = acceleration ? b.a : b.v;
            const double ang = acceleration ? b.alpha : b.omega;
            value += d[0] * lin.x() + d[1] * lin.y() + d[2] * ang;
            largest = std::max({largest, lin.norm(), std::abs(ang), b.omega * b.omega});
        }
        value -= rowValue(cs.plan, row, rates);
        worst = std::max(worst, std::abs(value));
    }
    return {worst, largest};
}

/// The group's bodies at time t when the known bodies move along q0 + t q̇ + t²/2 q̈ and the
/// drivers along x + t ẋ + t²/2 ẍ.
inline States statesAt(const Case& cs, const States& q0, std::span<const double> x, std::span<const double> xd,
                       std::span<const double> xdd, double t, bool& ok)
{
    States q = q0;
    for (LinkId l : cs.known) {
        BodyState& b = q[l.index()];
        const BodyState& s = q0[l.index()];
        b.r = s.r + t * s.v + 0.5 * t * t * s.a;
        b.setAngle(s.phi + t * s.omega + 0.5 * t * t * s.alpha);
    }
    std::vector<double> xt(x.size());
    for (std::size_t k = 0; k < x.size(); ++k) xt[k] = x[k] + t * xd[k] + 0.5 * t * t * xdd[k];
    ok = solveClosedFormPositions(cs.mechanism, cs.plan, cs.group(), q, xt).ok();
    return q;
}

struct FiniteDifferenceError {
    double velocity = 0.0;
    double acceleration = 0.0;
};

inline FiniteDifferenceError finiteDifferences(const Case& cs, const States& q, std::span<const double> x,
                                               std::span<const double> xd, std::span<const double> xdd)
{
    // Central differences at h and 2h, Richardson-extrapolated: (4 D(h) − D(2h))/3 is O(h⁴).
    FiniteDifferenceError out;
    const double h = 1e-4;
    std::array<States, 4> at;  // t = −2h, −h, h, 2h
    const std::array<double, 4> times{-2 * h, -h, h, 2 * h};
    for (int k = 0; k < 4; ++k) {
        bool ok = false;
        at[k] = statesAt(cs, q, x, xd, xdd, times[k], ok);
        if (!ok) return {1e300, 1e300};
    }
    const auto richardson = [](double near, double far) { return (4.0 * near - far) / 3.0; };
    for (LinkId l : cs.group().links) {
        const std::size_t i = l.index();
        const BodyState& b = q[i];
        const auto coordinate = [&](const BodyState& s, int c) { return c < 2 ? s.r[c] : s.phi; };
        for (int c = 0; c < 3; ++c) {
            const double m2 = coordinate(at[0][i], c), m1 = coordinate(at[1][i], c);
            const double p1 = coordinate(at[2][i], c), p2 = coordinate(at[3][i], c), q0 = coordinate(b, c);
            const double v = richardson((p1 - m1) / (2 * h), (p2 - m2) / (4 * h));
            const double a = richardson((p1 - 2 * q0 + m1) / (h * h), (p2 - 2 * q0 + m2) / (4 * h * h));
            const double vExact = c < 2 ? b.v[c] : b.omega;
            const double aExact = c < 2 ? b.a[c] : b.alpha;
            out.velocity = std::max(out.velocity, std::abs(v - vExact) / (1.0 + std::abs(vExact)));
            out.acceleration = std::max(out.acceleration, std::abs(a - aExact) / (1.0 + std::abs(aExact)));
        }
    }
    return out;
}

}  // namespace closed_form_test
