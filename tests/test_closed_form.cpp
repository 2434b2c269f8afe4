// Closed-form kinematics of the driver units and class-II dyads (algorithms.md §2) against
// the row equations of dyad/assur/equations.hpp: for every kind, random geometries (pin
// offsets, guide offsets, either link carrying a prismatic axis, known bodies that move),
// checked by the rows' residuals, a Newton solve of the group's rows, J q̇ = ẋ, J q̈ + c = ẍ
// and central finite differences; plus toggles, too-short dyads and a crank sweep.
//
// The random cases (namespace closed_form_test) are shared with
// test_closed_form_reactions.cpp, which includes this file with
// DYAD_TEST_CLOSED_FORM_CASES_ONLY defined (and so gets no test cases from here).
#include <doctest/doctest.h>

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
#include "support/builder.hpp"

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

Vec2 pointOn(const Mechanism& m, StateView q, const std::string& link, const std::string& point)
{
    const LinkId l = m.linkId(link);
    return q[l.index()].position(m.local(l, m.pointId(point)));
}

/// Current direction of a prismatic/slot joint's axis (fixed in its first link).
Vec2 axisNow(const Mechanism& m, StateView q, const std::string& joint)
{
    const Joint& j = m.joint(m.jointId(joint));
    return q[j.links[0].index()].turn(j.axis);
}

double signOf(double v)
{
    return v < 0.0 ? -1.0 : 1.0;
}

States drawnStates(const Mechanism& m)
{
    States q(m.links().size());
    for (std::size_t l = 0; l < q.size(); ++l) q[l].r = m.links()[l].origin;
    return q;
}

std::vector<double> drawnCoordinates(const Mechanism& m, const Plan& plan)
{
    std::vector<double> x;
    for (ActuatorId a : plan.actuators) x.push_back(drawnCoordinate(m, a));
    return x;
}

bool finite(const BodyState& b)
{
    for (double v : {b.r.x(), b.r.y(), b.phi, b.c, b.s, b.v.x(), b.v.y(), b.omega, b.a.x(), b.a.y(), b.alpha})
        if (!std::isfinite(v)) return false;
    return true;
}

bool allFinite(StateView q)
{
    return std::all_of(q.begin(), q.end(), [](const BodyState& b) { return finite(b); });
}

/// The row's driver coordinate (0 for joint rows).
double rowValue(const Plan& plan, const Row& row, std::span<const double> x)
{
    if (!row.actuator) return 0.0;
    for (std::size_t k = 0; k < plan.actuators.size(); ++k)
        if (plan.actuators[k] == *row.actuator) return x[k];
    return 0.0;
}

// ----- building cases --------------------------------------------------------------------

void addPoints(MechanismBuilder& b, Rng& rng, std::initializer_list<const char*> names)
{
    for (const char* n : names) {
        const Vec2 p = rng.point();
        b.point(n, p.x(), p.y());
    }
}

/// A known body carrying `points`: ground (30 %) or a moving link whose frame origin is an
/// extra point off the joints. Returns the link's name.
std::string addKnown(MechanismBuilder& b, Rng& rng, const std::string& name, const std::string& p,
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
void addMoving(MechanismBuilder& b, Rng& rng, const std::string& name, const std::string& p, const std::string& q)
{
    if (rng.coin()) {
        b.link(name, {p, q});
        return;
    }
    const std::string origin = "O" + name;
    addPoints(b, rng, {origin.c_str()});
    b.link(name, {origin, p, q});
}

void revolute(MechanismBuilder& b, Rng& rng, const std::string& at, const std::string& l0, const std::string& l1)
{
    if (rng.coin())
        b.revolute(at, l0, l1);
    else
        b.revolute(at, l1, l0);
}

Case makeCase(const MechanismBuilder& builder, GroupKind kind, std::vector<std::string> links,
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

double one(const Mechanism&, StateView)
{
    return 1.0;
}

Case rrrCase(Rng& rng)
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

/// RRP: crank i (A to a), B, slider j on c. `mirrored`: the same group given as PRR {j, i}.
Case rrpCase(Rng& rng, bool mirrored)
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
        b, mirrored ? GroupKind::PRR : GroupKind::RRP,
        mirrored ? std::vector<std::string>{"j", "i"} : std::vector<std::string>{"i", "j"}, {},
        [terms](const Mechanism& m, StateView q) {
            const auto [r1, u] = terms(m, q);
            return signOf(r1.dot(u));
        },
        [terms](const Mechanism& m, StateView q) {
            const auto [r1, u] = terms(m, q);
            return std::abs(r1.dot(u)) / r1.norm();
        });
}

Case rprCase(Rng& rng)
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

Case prpCase(Rng& rng)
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

/// RPP: i pinned to a at A, slides on j (P2), j slides on c (P3). `mirrored`: PPR {j, i}.
Case rppCase(Rng& rng, bool mirrored)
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
        b, mirrored ? GroupKind::PPR : GroupKind::RPP,
        mirrored ? std::vector<std::string>{"j", "i"} : std::vector<std::string>{"i", "j"}, {}, one,
        [](const Mechanism& m, StateView q) { return std::abs(cross(axisNow(m, q, "P2"), axisNow(m, q, "P3"))); });
}

/// Crank: b pinned at O to a known body, turned by an angle actuator at O or an
/// orientation actuator.
Case crankCase(Rng& rng)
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

Case sliderCase(Rng& rng)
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

Case revoluteDistanceCase(Rng& rng)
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
        b, GroupKind::unit, {"b"}, {"cylinder"},
        [points](const Mechanism& m, StateView q) {
            const auto [O, E, F] = points(m, q);
            return signOf(cross(F - O, E - O));
        },
        [points](const Mechanism& m, StateView q) {
            const auto [O, E, F] = points(m, q);
            return std::abs(cross(E - O, (E - F).normalized())) / (E - O).norm();
        });
}

Case revoluteSlotCase(Rng& rng)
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
        b, GroupKind::unit, {"b"}, {},
        [terms](const Mechanism& mech, StateView q) {
            const auto [r, u] = terms(mech, q);
            return signOf(r.dot(u));
        },
        [terms](const Mechanism& mech, StateView q) {
            const auto [r, u] = terms(mech, q);
            return std::abs(r.dot(u)) / r.norm();
        });
}

Case prismaticSlotCase(Rng& rng)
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
    return makeCase(b, GroupKind::unit, {"b"}, {}, one, [](const Mechanism& mech, StateView q) {
        return std::abs(cross(axisNow(mech, q, "J"), axisNow(mech, q, "S")));
    });
}

using Factory = std::function<Case(Rng&)>;

struct Kind {
    std::string name;
    Factory factory;
};

std::vector<Kind> allKinds()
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
void perturb(const Case& cs, Rng& rng, States& q, std::vector<double>& x, double size)
{
    for (LinkId l : cs.known) {
        q[l.index()].r += size * rng.point();
        q[l.index()].setAngle(size * rng.uniform(-1.0, 1.0));
    }
    for (double& value : x) value += size * rng.uniform(-1.0, 1.0);
}

/// Random rates of the known bodies; returns (xd, xdd).
std::pair<std::vector<double>, std::vector<double>> randomRates(const Case& cs, Rng& rng, States& q)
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
int columnOf(const Group& g, LinkId l)
{
    for (std::size_t k = 0; k < g.links.size(); ++k)
        if (g.links[k] == l) return static_cast<int>(3 * k);
    return -1;
}

/// J_kk of the group's rows (rows × 3·bodies) from evaluateRow.
Eigen::MatrixXd groupJacobian(const Case& cs, StateView q, std::span<const double> x)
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
bool newtonSolve(const Case& cs, States& q, std::span<const double> x)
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
double positionResidual(const Case& cs, StateView q, std::span<const double> x)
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
std::pair<double, double> rateResidual(const Case& cs, StateView q, std::span<const double> rates, bool acceleration)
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
States statesAt(const Case& cs, const States& q0, std::span<const double> x, std::span<const double> xd,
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

FiniteDifferenceError finiteDifferences(const Case& cs, const States& q, std::span<const double> x,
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

#ifndef DYAD_TEST_CLOSED_FORM_CASES_ONLY

using namespace closed_form_test;

namespace {

struct Tally {
    int checked = 0;
    int failedAssembly = 0;
    int newtonCompared = 0;
    int negativeBranch = 0;  ///< checked cases with σ = −1
    double worstPosition = 0.0;
    double worstNewton = 0.0;
    double worstVelocity = 0.0;
    double worstAcceleration = 0.0;
    double worstFiniteVelocity = 0.0;
    double worstFiniteAcceleration = 0.0;
};

Tally runKinematics(const Kind& kind, std::uint32_t seed, int trials)
{
    Rng rng{std::mt19937(seed)};
    Tally tally;
    for (int attempt = 0; attempt < 6 * trials && tally.checked < trials; ++attempt) {
        const Case cs = kind.factory(rng);
        const Mechanism& m = cs.mechanism;
        const Plan& plan = cs.plan;
        const Group& g = cs.group();
        const States drawn = drawnStates(m);
        if (cs.sine(m, drawn) < 0.2) continue;  // near-degenerate drawing
        REQUIRE(hasClosedForm(m, plan, g));
        const double sigma = cs.branch(m, drawn);
        CHECK(closedFormBranch(m, plan, g) == static_cast<int>(sigma));
        const std::vector<double> x0 = drawnCoordinates(m, plan);

        // The drawn configuration is reproduced exactly: the branch is the drawn one.
        States q = drawn;
        REQUIRE(solveClosedFormPositions(m, plan, g, q, x0).ok());
        for (LinkId l : g.links) {
            CHECK((q[l.index()].r - m.link(l).origin).norm() <= 1e-12);
            CHECK(std::abs(q[l.index()].phi) <= 1e-12);
        }

        // Known bodies and the driver moved.
        std::vector<double> x = x0;
        perturb(cs, rng, q, x, rng.uniform(0.02, 0.3));
        const Outcome outcome = solveClosedFormPositions(m, plan, g, q, x);
        CHECK(allFinite(q));
        if (!outcome.ok()) {
            CHECK((outcome.status == StepStatus::cannotAssemble || outcome.status == StepStatus::singular));
            CHECK(std::isfinite(outcome.measure));
            CHECK(outcome.group == g.label(m));
            ++tally.failedAssembly;
            continue;
        }
        const double residual = positionResidual(cs, q, x);
        tally.worstPosition = std::max(tally.worstPosition, residual);
        CHECK(residual <= 1e-12 * m.lengthScale());
        CHECK(cs.branch(m, q) == sigma);
        if (cs.sine(m, q) < 0.2) continue;  // near a toggle: the checks below would measure conditioning

        // The numeric reference: Newton on the group's rows from the drawing.
        States reference = q;
        for (LinkId l : g.links) reference[l.index()] = drawn[l.index()];
        if (newtonSolve(cs, reference, x) && cs.branch(m, reference) == sigma) {
            ++tally.newtonCompared;
            double difference = 0.0;
            for (LinkId l : g.links) {
                // Newton may land a whole turn away: compare the rotation, not the unwrapped angle
                const double turn = reference[l.index()].phi - q[l.index()].phi;
                difference = std::max({difference, (reference[l.index()].r - q[l.index()].r).norm(),
                                       std::abs(std::remainder(turn, 2.0 * std::numbers::pi))});
            }
            tally.worstNewton = std::max(tally.worstNewton, difference);
            CHECK(difference <= 1e-10);
        }

        const auto [xd, xdd] = randomRates(cs, rng, q);
        REQUIRE(solveClosedFormVelocities(m, plan, g, q, xd).ok());
        const auto [velocity, vScale] = rateResidual(cs, q, xd, false);
        tally.worstVelocity = std::max(tally.worstVelocity, velocity / vScale);
        CHECK(velocity <= 1e-11 * vScale);
        REQUIRE(solveClosedFormAccelerations(m, plan, g, q, xdd).ok());
        const auto [acceleration, aScale] = rateResidual(cs, q, xdd, true);
        tally.worstAcceleration = std::max(tally.worstAcceleration, acceleration / aScale);
        CHECK(acceleration <= 1e-11 * aScale);
        CHECK(allFinite(q));

        const FiniteDifferenceError fd = finiteDifferences(cs, q, x, xd, xdd);
        tally.worstFiniteVelocity = std::max(tally.worstFiniteVelocity, fd.velocity);
        tally.worstFiniteAcceleration = std::max(tally.worstFiniteAcceleration, fd.acceleration);
        CHECK(fd.velocity <= 1e-7);
        CHECK(fd.acceleration <= 1e-6);
        ++tally.checked;
        if (sigma < 0) ++tally.negativeBranch;
    }
    return tally;
}

/// Builds a one-group case by hand (deterministic geometry).
Case handCase(const MechanismBuilder& builder, GroupKind kind, std::vector<std::string> links,
              std::vector<std::string> actuators = {})
{
    return makeCase(builder, kind, std::move(links), std::move(actuators), one, one);
}

}  // namespace

TEST_CASE("closed forms: every kind on random geometries satisfies its rows and matches Newton")
{
    std::uint32_t seed = 20240611;
    for (const Kind& kind : allKinds()) {
        CAPTURE(kind.name);
        const Tally t = runKinematics(kind, seed++, 150);
        MESSAGE(kind.name << ": checked " << t.checked << " (σ = −1: " << t.negativeBranch << "), cannot assemble "
                          << t.failedAssembly << ", Newton " << t.newtonCompared << " | worst position "
                          << t.worstPosition << ", vs Newton " << t.worstNewton << ", J q̇ " << t.worstVelocity
                          << ", J q̈ " << t.worstAcceleration << ", FD v " << t.worstFiniteVelocity << ", FD a "
                          << t.worstFiniteAcceleration);
        CHECK(t.checked == 150);
        CHECK(t.newtonCompared >= 100);
        if (kind.name == "RRR" || kind.name == "RRP" || kind.name == "PRR" || kind.name == "RPR" ||
            kind.name == "revolute + distance" || kind.name == "revolute + slot")
            CHECK(t.negativeBranch >= 30);  // both assembly modes are exercised
    }
}

TEST_CASE("closed-form primitives on hand-computed values")
{
    const double r3 = std::sqrt(3.0);
    const CircleCircle up = rrrPosition(Vec2(0, 0), 1.0, Vec2(1, 0), 1.0, 1);
    CHECK(up.point.x() == doctest::Approx(0.5));
    CHECK(up.point.y() == doctest::Approx(r3 / 2));
    CHECK(up.discriminant == doctest::Approx(0.75));
    CHECK(rrrPosition(Vec2(0, 0), 1.0, Vec2(1, 0), 1.0, -1).point.y() == doctest::Approx(-r3 / 2));
    CHECK(rrrPosition(Vec2(0, 0), 1.0, Vec2(3, 0), 1.0, 1).discriminant < 0.0);
    CHECK(rrrPosition(Vec2(1, 1), 1.0, Vec2(1, 1), 1.0, 1).degenerate);

    const CircleLine line = rrpPosition(Vec2(0, 0), 2.0, Vec2(0, 1), Vec2(1, 0), 1);
    CHECK(line.along == doctest::Approx(r3));
    CHECK(line.point.y() == doctest::Approx(1.0));
    CHECK(rrpPosition(Vec2(0, 0), 2.0, Vec2(0, 1), Vec2(1, 0), -1).along == doctest::Approx(-r3));

    const LineThroughPoint lever = rprDirection(Vec2(1, 1), 1.0, 1);  // (1,1) = 1·(1,0) + 1·(0,1)
    CHECK(lever.axis.x() == doctest::Approx(1.0));
    CHECK(lever.axis.y() == doctest::Approx(0.0).epsilon(1e-12));
    CHECK(lever.rho == doctest::Approx(1.0));
    CHECK(rprDirection(Vec2(0, 0.5), 1.0, 1).discriminant < 0.0);

    const TwoSlides slides = twoSlides(Vec2(1, 2), Vec2(1, 0), Vec2(0, 1));
    CHECK(slides.s1 == doctest::Approx(1.0));
    CHECK(slides.s2 == doctest::Approx(2.0));
    CHECK(twoSlides(Vec2(1, 2), Vec2(1, 0), Vec2(-1, 0)).sine == 0.0);
}

TEST_CASE("closed forms: toggles are singular, short dyads cannot assemble, nothing is NaN")
{
    const auto expectPosition = [](const Case& cs, States q, std::span<const double> x, StepStatus status) {
        const BodyState before = q[cs.group().links[0].index()];
        const Outcome o = solveClosedFormPositions(cs.mechanism, cs.plan, cs.group(), q, x);
        CHECK((o.status == status));
        CHECK(std::isfinite(o.measure));
        CHECK(o.group == cs.group().label(cs.mechanism));
        CHECK(o.stage == "position");
        CHECK(allFinite(q));
        if (status == StepStatus::cannotAssemble) CHECK(q[cs.group().links[0].index()].r == before.r);
        if (status == StepStatus::singular) {
            // clamped to the toggle, which satisfies the rows; the velocity matrix is singular
            CHECK(positionResidual(cs, q, x) <= 1e-6);
            const Outcome v = solveClosedFormVelocities(cs.mechanism, cs.plan, cs.group(), q, x);
            CHECK((v.status == StepStatus::singular));
            CHECK(allFinite(q));
        }
        return o;
    };

    SUBCASE("RRR stretched straight, then too short")
    {
        // A(0,0)–B(1,0)–C(3,0): L1 + L2 = |AC|
        const Case cs = handCase(MechanismBuilder("toggle")
                                     .point("A", 0, 0)
                                     .point("B", 1, 0)
                                     .point("C", 3, 0)
                                     .point("Oc", 3, 1)
                                     .ground({"A"})
                                     .link("i", {"A", "B"})
                                     .link("j", {"B", "C"})
                                     .link("c", {"Oc", "C"})
                                     .revolute("A", "ground", "i")
                                     .revolute("B", "i", "j")
                                     .revolute("C", "j", "c"),
                                 GroupKind::RRR, {"i", "j"});
        States q = drawnStates(cs.mechanism);
        const Outcome o = expectPosition(cs, q, {}, StepStatus::singular);
        CHECK(std::abs(o.measure) <= 1e-6);
        q[cs.mechanism.linkId("c").index()].r.x() += 0.5;
        expectPosition(cs, q, {}, StepStatus::cannotAssemble);
    }
    SUBCASE("RRP crank perpendicular to the guide, then out of reach")
    {
        const Case cs = handCase(MechanismBuilder("toggle")
                                     .point("A", 0, 1)
                                     .point("B", 0, 0)
                                     .point("Oa", 1, 1)
                                     .link("a", {"Oa", "A"})
                                     .link("i", {"A", "B"})
                                     .link("j", {"B"})
                                     .revolute("A", "a", "i")
                                     .revolute("B", "i", "j")
                                     .prismatic("P", "ground", "j", "B", 1, 0),
                                 GroupKind::RRP, {"i", "j"});
        States q = drawnStates(cs.mechanism);
        expectPosition(cs, q, {}, StepStatus::singular);
        q[cs.mechanism.linkId("a").index()].r.y() += 0.5;
        expectPosition(cs, q, {}, StepStatus::cannotAssemble);
    }
    SUBCASE("RPR with the guide through the pin's foot, then |d| < e")
    {
        const Case cs = handCase(MechanismBuilder("toggle")
                                     .point("A", 0, 0)
                                     .point("C", 0, 1)
                                     .point("Pi", 1, 0)
                                     .point("Pj", 1, 1)
                                     .point("Oc", -1, 1)
                                     .ground({"A"})
                                     .link("i", {"A", "Pi"})
                                     .link("j", {"C", "Pj"})
                                     .link("c", {"Oc", "C"})
                                     .revolute("A", "ground", "i")
                                     .revolute("C", "j", "c")
                                     .prismatic("P", "i", "j", "Pj", 1, 0),
                                 GroupKind::RPR, {"i", "j"});
        States q = drawnStates(cs.mechanism);
        expectPosition(cs, q, {}, StepStatus::singular);
        q[cs.mechanism.linkId("c").index()].r.y() -= 0.5;
        expectPosition(cs, q, {}, StepStatus::cannotAssemble);
    }
    SUBCASE("PRP and RPP with parallel guides")
    {
        const Case prp = handCase(MechanismBuilder("parallel")
                                      .point("B", 0, 0)
                                      .point("Pi", 1, 0)
                                      .point("Pj", 0, 1)
                                      .link("i", {"B", "Pi"})
                                      .link("j", {"B", "Pj"})
                                      .prismatic("P1", "ground", "i", "B", 1, 0)
                                      .revolute("B", "i", "j")
                                      .prismatic("P3", "ground", "j", "Pj", -1, 0),
                                  GroupKind::PRP, {"i", "j"});
        expectPosition(prp, drawnStates(prp.mechanism), {}, StepStatus::singular);
        const Case rpp = handCase(MechanismBuilder("parallel")
                                      .point("A", 0, 0)
                                      .point("Pi", 1, 0)
                                      .point("Pj", 0, 1)
                                      .point("Qj", 1, 1)
                                      .ground({"A"})
                                      .link("i", {"A", "Pi"})
                                      .link("j", {"Pj", "Qj"})
                                      .revolute("A", "ground", "i")
                                      .prismatic("P2", "i", "j", "Pj", 1, 1)
                                      .prismatic("P3", "ground", "j", "Qj", 1, 1),
                                  GroupKind::RPP, {"i", "j"});
        expectPosition(rpp, drawnStates(rpp.mechanism), {}, StepStatus::singular);
    }
    SUBCASE("revolute + distance driver at full stretch, then too short")
    {
        const Case cs = handCase(MechanismBuilder("toggle")
                                     .point("O", 0, 0)
                                     .point("E", 1, 0)
                                     .point("F", 3, 0)
                                     .ground({"O", "F"})
                                     .link("b", {"O", "E"})
                                     .revolute("O", "ground", "b")
                                     .distance("cylinder", "F", "ground", "E", "b"),
                                 GroupKind::unit, {"b"}, {"cylinder"});
        const States q = drawnStates(cs.mechanism);
        const std::vector<double> stretched{2.0};
        expectPosition(cs, q, stretched, StepStatus::singular);
        const std::vector<double> tooShort{1.5};
        expectPosition(cs, q, tooShort, StepStatus::cannotAssemble);
        const std::vector<double> negative{-1.0};
        expectPosition(cs, q, negative, StepStatus::cannotAssemble);
    }
    SUBCASE("revolute + slot, pin on the body and slot in the body")
    {
        const Case pin = handCase(MechanismBuilder("toggle")
                                      .point("O", 0, 1)
                                      .point("P", 0, 0)
                                      .point("Q", 5, 0)
                                      .ground({"O", "Q"})
                                      .link("b", {"O", "P"})
                                      .revolute("O", "ground", "b")
                                      .slot("S", "ground", "b", "P", 1, 0),
                                  GroupKind::unit, {"b"});
        expectPosition(pin, drawnStates(pin.mechanism), {}, StepStatus::singular);
        const Case lever = handCase(MechanismBuilder("toggle")
                                        .point("O", 0, 0)
                                        .point("E", 1, 0)
                                        .point("Q", 0, 1)
                                        .point("Oc", 1, 1)
                                        .ground({"O"})
                                        .link("b", {"O", "E"})
                                        .link("c", {"Oc", "Q"})
                                        .revolute("O", "ground", "b")
                                        .slot("S", "b", "c", "Q", 1, 0),
                                    GroupKind::unit, {"b"});
        States q = drawnStates(lever.mechanism);
        expectPosition(lever, q, {}, StepStatus::singular);
        q[lever.mechanism.linkId("c").index()].r.y() -= 0.5;
        expectPosition(lever, q, {}, StepStatus::cannotAssemble);
    }
}

TEST_CASE("closed forms: which groups have one")
{
    Rng rng{std::mt19937(7)};
    Case cs = rrrCase(rng);
    CHECK(hasClosedForm(cs.mechanism, cs.plan, cs.group()));
    Group wrong = cs.group();
    wrong.kind = GroupKind::RRP;  // the rows say RRR
    CHECK_FALSE(hasClosedForm(cs.mechanism, cs.plan, wrong));
    wrong.kind = GroupKind::generic;
    CHECK_FALSE(hasClosedForm(cs.mechanism, cs.plan, wrong));
    States drawn = drawnStates(cs.mechanism);
    const Outcome o = solveClosedFormPositions(cs.mechanism, cs.plan, wrong, drawn, {});
    CHECK((o.status == StepStatus::noConvergence));
    CHECK(o.measureName == "no closed form");
    Group missing = cs.group();
    missing.rows.pop_back();
    CHECK_FALSE(hasClosedForm(cs.mechanism, cs.plan, missing));

    // A dyad with a driver inside (7 rows) and PPP have no closed form.
    const Case ppp = handCase(MechanismBuilder("PPP")
                                  .point("A", 0, 0)
                                  .point("B", 1, 0)
                                  .point("C", 0, 1)
                                  .point("D", 1, 1)
                                  .link("i", {"A", "B"})
                                  .link("j", {"C", "D"})
                                  .prismatic("P1", "ground", "i", "A", 1, 0)
                                  .prismatic("P2", "i", "j", "C", 0, 1)
                                  .prismatic("P3", "ground", "j", "D", 1, 1),
                              GroupKind::generic, {"i", "j"});
    Group pppGroup = ppp.group();
    CHECK_FALSE(hasClosedForm(ppp.mechanism, ppp.plan, pppGroup));
    const Case driven = handCase(MechanismBuilder("driven RRR")
                                     .point("A", 0, 0)
                                     .point("B", 1, 0.5)
                                     .point("C", 2, 0)
                                     .ground({"A", "C"})
                                     .link("i", {"A", "B"})
                                     .link("j", {"B", "C"})
                                     .revolute("A", "ground", "i")
                                     .revolute("B", "i", "j")
                                     .revolute("C", "j", "ground")
                                     .angle("motor", "B"),
                                 GroupKind::RRR, {"i", "j"}, {"motor"});
    CHECK_FALSE(hasClosedForm(driven.mechanism, driven.plan, driven.group()));
}

TEST_CASE("closed forms: a crank–rocker sweep keeps angles unwrapped and closes after a turn")
{
    // Grashof crank–rocker: ground OR = 1, crank OP = 0.3, coupler PQ = 0.9, rocker RQ = 0.8.
    const double t = 1.0;
    const Vec2 P(0.3 * std::cos(t), 0.3 * std::sin(t));
    const Vec2 R(1.0, 0.0);
    // Q: circle(P, 0.9) ∩ circle(R, 0.8), upper solution (computed here independently)
    const Vec2 d = R - P;
    const double D = d.norm();
    const double a = (0.81 - 0.64 + D * D) / (2 * D);
    const Vec2 Q = P + (a / D) * d + (std::sqrt(0.81 - a * a) / D) * perp(d);
    const Mechanism m = MechanismBuilder("four-bar")
                            .point("O", 0, 0)
                            .point("P", P.x(), P.y())
                            .point("Q", Q.x(), Q.y())
                            .point("R", 1, 0)
                            .ground({"O", "R"})
                            .link("crank", {"O", "P"})
                            .link("coupler", {"P", "Q"})
                            .link("rocker", {"R", "Q"})
                            .revolute("O", "ground", "crank")
                            .revolute("P", "crank", "coupler")
                            .revolute("Q", "coupler", "rocker")
                            .revolute("R", "ground", "rocker")
                            .angle("motor", "O")
                            .build();
    Plan plan;
    plan.actuators = {m.actuatorId("motor")};
    plan.rows = constraintRows(m, plan.actuators);
    Group crank;
    crank.kind = GroupKind::crank;
    crank.links = {m.linkId("crank")};
    crank.rows = {0, 1, 8};
    Group dyad;
    dyad.kind = GroupKind::RRR;
    dyad.links = {m.linkId("coupler"), m.linkId("rocker")};
    dyad.rows = {2, 3, 4, 5, 6, 7};
    REQUIRE(hasClosedForm(m, plan, crank));
    REQUIRE(hasClosedForm(m, plan, dyad));
    dyad.branch = closedFormBranch(m, plan, dyad);
    CHECK(dyad.branch == 1);  // Q above the line P→R

    States q = drawnStates(m);
    const double x0 = drawnCoordinate(m, plan.actuators[0]);
    CHECK(x0 == doctest::Approx(t));
    const int steps = 360;
    std::vector<double> previous(m.links().size(), 0.0);
    double biggestStep = 0.0;
    for (int k = 0; k <= steps; ++k) {
        const std::vector<double> x{x0 + 2.0 * std::numbers::pi * k / steps};
        REQUIRE(solveClosedFormPositions(m, plan, crank, q, x).ok());
        REQUIRE(solveClosedFormPositions(m, plan, dyad, q, x).ok());
        for (std::size_t l = 1; l < q.size(); ++l) {
            biggestStep = std::max(biggestStep, std::abs(q[l].phi - previous[l]));
            previous[l] = q[l].phi;
        }
    }
    CHECK(biggestStep < 0.1);
    CHECK(q[m.linkId("crank").index()].phi == doctest::Approx(2.0 * std::numbers::pi));
    CHECK(std::abs(q[m.linkId("coupler").index()].phi) <= 1e-9);  // back, not one turn off
    CHECK(std::abs(q[m.linkId("rocker").index()].phi) <= 1e-9);
    CHECK((q[m.linkId("coupler").index()].r - P).norm() <= 1e-9);
}

#endif  // DYAD_TEST_CLOSED_FORM_CASES_ONLY
