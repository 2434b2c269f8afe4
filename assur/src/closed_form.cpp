// Closed-form positions, velocities and accelerations of the driver units and class-II
// dyads (docs/numerics.md). Every prismatic joint is handled through the relative
// translation it allows: its two bodies turn together, so the body without the known
// rotation is the other one's rigid copy shifted by s·u, with u = R·axis (whichever body
// carries the axis) and s measured from the drawn configuration. Pin offsets and guide
// offsets are therefore taken care of by "material points" (the point of a body that was
// at a given drawn position), never by special cases.
#include "dyad/assur/closed_form.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string_view>

#include "dyad/assur/equations.hpp"

namespace dyad {

// ---------------------------------------------------------------------------------------
// Pure primitives

CircleCircle rrrPosition(const Vec2& A, double L1, const Vec2& C, double L2, int sigma)
{
    CircleCircle out;
    const Vec2 d = C - A;
    const double distance = d.norm();
    const double scale = std::max({L1, L2, distance});
    if (!(distance > 1e-14 * scale)) {  // concentric circles: no single point
        out.degenerate = true;
        out.point = A;
        out.discriminant = -(L1 - L2) * (L1 - L2);
        return out;
    }
    const double p = (L1 * L1 - L2 * L2 + distance * distance) / (2.0 * distance);
    out.discriminant = (L1 - p) * (L1 + p);  // h² = L1² − p², factored for accuracy
    const double h = out.discriminant > 0.0 ? std::sqrt(out.discriminant) : 0.0;
    out.point = A + (p / distance) * d + (sigma * h / distance) * perp(d);
    return out;
}

CircleLine rrpPosition(const Vec2& A, double L1, const Vec2& Q, const Vec2& u, int sigma)
{
    CircleLine out;
    const Vec2 w = Q - A;
    const double offset = cross(w, u);
    out.discriminant = (L1 - offset) * (L1 + offset);  // L1² − (w×u)²
    const double root = out.discriminant > 0.0 ? std::sqrt(out.discriminant) : 0.0;
    out.along = -w.dot(u) + sigma * root;
    out.point = Q + out.along * u;
    return out;
}

LineThroughPoint rprDirection(const Vec2& d, double e, int sigma)
{
    LineThroughPoint out;
    const double d2 = d.squaredNorm();
    if (!(d2 > 0.0)) {
        out.degenerate = true;
        out.discriminant = -e * e;
        return out;
    }
    const double length = std::sqrt(d2);
    out.discriminant = (length - e) * (length + e);  // |d|² − e²
    out.rho = sigma * (out.discriminant > 0.0 ? std::sqrt(out.discriminant) : 0.0);
    // d = ρu + e·u⊥  ⇔  u = (ρd − e·d⊥)/|d|²
    out.axis = ((out.rho * d - e * perp(d)) / d2).normalized();
    return out;
}

TwoSlides twoSlides(const Vec2& delta, const Vec2& u1, const Vec2& u2)
{
    TwoSlides out;
    out.sine = cross(u1, u2);
    if (std::abs(out.sine) <= kClosedFormSingularSine) return out;
    out.s1 = cross(delta, u2) / out.sine;
    out.s2 = cross(u1, delta) / out.sine;
    return out;
}

// ---------------------------------------------------------------------------------------
// Layout: the structure of a group read off its rows

namespace {

LinkId otherLink(const std::array<LinkId, 2>& links, LinkId body) { return links[0] == body ? links[1] : links[0]; }

bool isUnitKind(GroupKind kind)
{
    switch (kind) {
    case GroupKind::crank:
    case GroupKind::slider:
    case GroupKind::revoluteDistance:
    case GroupKind::revoluteSlot:
    case GroupKind::prismaticSlot: return true;
    default: return false;
    }
}

bool isDyadKind(GroupKind kind)
{
    switch (kind) {
    case GroupKind::RRR:
    case GroupKind::RRP:
    case GroupKind::RPR:
    case GroupKind::PRP:
    case GroupKind::RPP: return true;
    default: return false;
    }
}

/// The rows of one joint found among a group's rows.
struct JointRows {
    JointId joint;
    std::array<std::uint32_t, 2> rows{};
    std::array<RowKind, 2> kinds{};
    int count = 0;
};

/// Joint rows ordered as ClosedFormLayout::jointRows wants them, or false if the joint's
/// rows in the group are not exactly its full set.
bool orderedJointRows(const Mechanism& mechanism, const JointRows& found, std::array<std::uint32_t, 2>& out)
{
    const JointType type = mechanism.joint(found.joint).type;
    if (type == JointType::slot) {
        if (found.count != 1 || found.kinds[0] != RowKind::onLine) return false;
        out = {found.rows[0], found.rows[0]};
        return true;
    }
    if (found.count != 2) return false;
    const RowKind first = type == JointType::revolute ? RowKind::pinX : RowKind::parallel;
    const RowKind second = type == JointType::revolute ? RowKind::pinY : RowKind::onLine;
    if (found.kinds[0] == first && found.kinds[1] == second) {
        out = {found.rows[0], found.rows[1]};
        return true;
    }
    if (found.kinds[0] == second && found.kinds[1] == first) {
        out = {found.rows[1], found.rows[0]};
        return true;
    }
    return false;
}

/// Splits a group's rows into joints (at most 3) and at most one actuator row.
bool collectRows(const Plan& plan, const Group& group, std::array<JointRows, 3>& joints, int& jointCount,
                 std::optional<std::uint32_t>& driverRow)
{
    jointCount = 0;
    for (std::uint32_t r : group.rows) {
        if (r >= plan.rows.size()) return false;
        const Row& row = plan.rows[r];
        if (row.links[0] == row.links[1]) return false;
        if (row.actuator) {
            if (driverRow || row.joint) return false;
            driverRow = r;
            continue;
        }
        if (!row.joint) return false;
        JointRows* slot = nullptr;
        for (int k = 0; k < jointCount; ++k)
            if (joints[k].joint == *row.joint) slot = &joints[k];
        if (!slot) {
            if (jointCount == 3) return false;
            slot = &joints[jointCount++];
            slot->joint = *row.joint;
            slot->count = 0;
        }
        if (slot->count == 2) return false;
        slot->rows[slot->count] = r;
        slot->kinds[slot->count] = row.kind;
        ++slot->count;
    }
    return true;
}

std::optional<std::size_t> actuatorIndex(const Plan& plan, ActuatorId id)
{
    for (std::size_t k = 0; k < plan.actuators.size(); ++k)
        if (plan.actuators[k] == id) return k;
    return std::nullopt;
}

bool distinctPoints(const Mechanism& mechanism, const Vec2& a, const Vec2& b)
{
    return (a - b).norm() > 1e-9 * mechanism.lengthScale();
}

/// The layout of a one-body group with its kind read off its rows (whatever group.kind says).
std::optional<ClosedFormLayout> unitLayout(const Mechanism& mechanism, const Plan& plan, const Group& group)
{
    const LinkId b = group.links[0];
    if (b == kGround || group.rows.size() != 3) return std::nullopt;
    for (std::uint32_t r : group.rows)
        if (r < plan.rows.size() && plan.rows[r].links[0] != b && plan.rows[r].links[1] != b) return std::nullopt;

    std::array<JointRows, 3> joints{};
    int jointCount = 0;
    std::optional<std::uint32_t> driverRow;
    if (!collectRows(plan, group, joints, jointCount, driverRow)) return std::nullopt;

    ClosedFormLayout layout;
    layout.bodies = {b, b};
    for (int k = 0; k < jointCount; ++k) {
        layout.joints[k] = joints[k].joint;
        if (!orderedJointRows(mechanism, joints[k], layout.jointRows[k])) return std::nullopt;
    }
    if (driverRow) {
        const Row& row = plan.rows[*driverRow];
        const auto index = actuatorIndex(plan, *row.actuator);
        if (!index) return std::nullopt;
        layout.hasDriver = true;
        layout.driverRow = *driverRow;
        layout.driverIndex = *index;
    }

    if (jointCount == 1 && driverRow) {
        const Joint& joint = mechanism.joint(joints[0].joint);
        const Row& row = plan.rows[*driverRow];
        if (joint.type == JointType::revolute &&
            (row.kind == RowKind::driveAngle || row.kind == RowKind::driveOrientation)) {
            layout.kind = GroupKind::crank;
            return layout;
        }
        if (joint.type == JointType::revolute && row.kind == RowKind::driveDistance) {
            const Actuator& actuator = mechanism.actuator(*row.actuator);
            const int side = row.links[1] == b ? 1 : 0;
            if (!distinctPoints(mechanism, mechanism.point(actuator.points[side]).position,
                                mechanism.point(joint.at).position))
                return std::nullopt;  // the driven point is the pivot: the distance cannot turn the body
            layout.kind = GroupKind::revoluteDistance;
            return layout;
        }
        if (joint.type == JointType::prismatic && row.kind == RowKind::driveSlide &&
            mechanism.actuator(*row.actuator).joint == joints[0].joint) {
            layout.kind = GroupKind::slider;
            return layout;
        }
        return std::nullopt;
    }
    if (jointCount == 2 && !driverRow) {
        int slot = -1;
        int other = -1;
        for (int k = 0; k < 2; ++k) (mechanism.joint(joints[k].joint).type == JointType::slot ? slot : other) = k;
        if (slot < 0 || other < 0) return std::nullopt;
        if (other != 0) {
            std::swap(layout.joints[0], layout.joints[1]);
            std::swap(layout.jointRows[0], layout.jointRows[1]);
        }
        const Joint& joint = mechanism.joint(layout.joints[0]);
        const Joint& slotJoint = mechanism.joint(layout.joints[1]);
        if (joint.type == JointType::revolute) {
            if (slotJoint.links[1] == b &&
                !distinctPoints(mechanism, mechanism.point(slotJoint.at).position, mechanism.point(joint.at).position))
                return std::nullopt;  // the pin sits on the pivot: the slot cannot turn the body
            layout.kind = GroupKind::revoluteSlot;
            return layout;
        }
        layout.kind = GroupKind::prismaticSlot;
        return layout;
    }
    return std::nullopt;
}

char jointLetter(const Joint& joint)
{
    switch (joint.type) {
    case JointType::revolute: return 'R';
    case JointType::prismatic: return 'P';
    case JointType::slot: return 'S';
    }
    return '?';
}

std::optional<ClosedFormLayout> dyadLayout(const Mechanism& mechanism, const Plan& plan, const Group& group)
{
    if (group.links.size() != 2 || group.rows.size() != 6) return std::nullopt;
    const LinkId l0 = group.links[0];
    const LinkId l1 = group.links[1];
    if (l0 == kGround || l1 == kGround || l0 == l1) return std::nullopt;

    std::array<JointRows, 3> joints{};
    int jointCount = 0;
    std::optional<std::uint32_t> driverRow;
    if (!collectRows(plan, group, joints, jointCount, driverRow) || driverRow || jointCount != 3) return std::nullopt;

    const auto inGroup = [&](LinkId l) { return l == l0 || l == l1; };
    int internal = -1;
    int external0 = -1;
    int external1 = -1;
    for (int k = 0; k < 3; ++k) {
        const Joint& joint = mechanism.joint(joints[k].joint);
        if (joint.type == JointType::slot) return std::nullopt;
        const bool first = inGroup(joint.links[0]);
        const bool second = inGroup(joint.links[1]);
        int* role = nullptr;
        if (first && second)
            role = &internal;
        else if (first || second) {
            const LinkId member = first ? joint.links[0] : joint.links[1];
            role = member == l0 ? &external0 : &external1;
        }
        if (!role || *role >= 0) return std::nullopt;
        *role = k;
    }
    if (internal < 0 || external0 < 0 || external1 < 0) return std::nullopt;

    const Joint& j0 = mechanism.joint(joints[external0].joint);
    const Joint& jm = mechanism.joint(joints[internal].joint);
    const Joint& j1 = mechanism.joint(joints[external1].joint);
    const std::string word{jointLetter(j0), jointLetter(jm), jointLetter(j1)};
    const std::string reversed{word.rbegin(), word.rend()};
    const std::string_view kind = toString(group.kind);

    LinkId i = l0;
    LinkId j = l1;
    int ei = external0;
    int ej = external1;
    if (word != kind) {
        if (reversed != kind) return std::nullopt;
        std::swap(i, j);
        std::swap(ei, ej);
    }

    ClosedFormLayout layout;
    const std::array<int, 3> order{ei, internal, ej};
    layout.kind = group.kind;
    layout.bodies = {i, j};
    for (int k = 0; k < 3; ++k) {
        layout.joints[k] = joints[order[k]].joint;
        if (!orderedJointRows(mechanism, joints[order[k]], layout.jointRows[k])) return std::nullopt;
    }

    // A link between two of its revolute joints at the same point has no length.
    const auto pinPoint = [&](int k) { return mechanism.point(mechanism.joint(layout.joints[k]).at).position; };
    switch (layout.kind) {
    case GroupKind::RRR:
        if (!distinctPoints(mechanism, pinPoint(0), pinPoint(1)) ||
            !distinctPoints(mechanism, pinPoint(1), pinPoint(2)))
            return std::nullopt;
        break;
    case GroupKind::RRP:
        if (!distinctPoints(mechanism, pinPoint(0), pinPoint(1))) return std::nullopt;
        break;
    default: break;
    }
    return layout;
}

}  // namespace

namespace {

/// Copies the drawn geometry the solvers need into the layout (no lookups per solve).
void fillGeometry(const Mechanism& mechanism, const Plan& plan, ClosedFormLayout& layout)
{
    const int jointCount = layout.kind == GroupKind::crank || layout.kind == GroupKind::slider ||
                                   layout.kind == GroupKind::revoluteDistance
                               ? 1
                           : layout.kind == GroupKind::revoluteSlot || layout.kind == GroupKind::prismaticSlot ? 2
                                                                                                               : 3;
    for (int k = 0; k < jointCount; ++k) {
        const Joint& joint = mechanism.joint(layout.joints[k]);
        layout.geometry[k] = ClosedFormJoint{mechanism.point(joint.at).position, joint.axis, joint.links, joint.type};
    }
    if (layout.kind == GroupKind::RRR)
        layout.lengths = {(layout.geometry[1].point - layout.geometry[0].point).norm(),
                          (layout.geometry[1].point - layout.geometry[2].point).norm()};
    if (layout.kind == GroupKind::RRP)
        layout.lengths = {(layout.geometry[1].point - layout.geometry[0].point).norm(), 0.0};
    if (!layout.hasDriver) return;
    const Row& row = plan.rows[layout.driverRow];
    layout.driverKind = row.kind;
    layout.driverLinks = row.links;
    const Actuator& actuator = mechanism.actuator(*row.actuator);
    switch (row.kind) {
    case RowKind::driveAngle: layout.driverOffset = drawnCoordinate(mechanism, *row.actuator); break;
    case RowKind::driveOrientation: layout.driverOffset = mechanism.link(layout.bodies[0]).theta0; break;
    case RowKind::driveDistance:
        layout.driverPoints = {mechanism.point(actuator.points[0]).position,
                               mechanism.point(actuator.points[1]).position};
        break;
    default: break;
    }
}

}  // namespace

std::optional<ClosedFormLayout> closedFormLayout(const Mechanism& mechanism, const Plan& plan, const Group& group)
{
    for (LinkId l : group.links)
        if (l.index() >= mechanism.links().size()) return std::nullopt;
    std::optional<ClosedFormLayout> layout;
    if (group.links.size() == 1 && isUnitKind(group.kind)) {
        layout = unitLayout(mechanism, plan, group);
        if (layout && layout->kind != group.kind) layout.reset();  // the rows say another pattern
    }
    if (group.links.size() == 2 && isDyadKind(group.kind)) layout = dyadLayout(mechanism, plan, group);
    if (layout) fillGeometry(mechanism, plan, *layout);
    return layout;
}

const ClosedFormLayout* cachedClosedFormLayout(const Plan& plan, const Group& group)
{
    if (plan.closedForms.size() != plan.groups.size() || plan.groups.empty()) return nullptr;
    const Group* first = plan.groups.data();
    if (&group < first || &group >= first + plan.groups.size()) return nullptr;
    const auto& cached = plan.closedForms[static_cast<std::size_t>(&group - first)];
    return cached ? &*cached : nullptr;
}

void cacheClosedFormLayouts(const Mechanism& mechanism, Plan& plan)
{
    plan.closedForms.assign(plan.groups.size(), std::nullopt);
    for (std::size_t g = 0; g < plan.groups.size(); ++g)
        if (plan.groups[g].solver == SolverKind::closedForm)
            plan.closedForms[g] = closedFormLayout(mechanism, plan, plan.groups[g]);
}

std::optional<GroupKind> closedFormUnitKind(const Mechanism& mechanism, const Plan& plan, const Group& group)
{
    if (group.links.size() != 1 || group.links[0].index() >= mechanism.links().size()) return std::nullopt;
    const auto layout = unitLayout(mechanism, plan, group);
    if (!layout) return std::nullopt;
    return layout->kind;
}

bool hasClosedForm(const Mechanism& mechanism, const Plan& plan, const Group& group)
{
    return closedFormLayout(mechanism, plan, group).has_value();
}

namespace {

int signOf(double value) { return value < 0.0 ? -1 : 1; }

}  // namespace

int closedFormBranch(const Mechanism& mechanism, const Plan& plan, const Group& group)
{
    const auto layout = closedFormLayout(mechanism, plan, group);
    if (!layout) return 1;
    const auto pin = [&](int k) { return mechanism.point(mechanism.joint(layout->joints[k]).at).position; };
    const auto axis = [&](int k) { return mechanism.joint(layout->joints[k]).axis; };
    switch (layout->kind) {
    case GroupKind::RRR: return signOf(cross(pin(2) - pin(0), pin(1) - pin(0)));  // σ = sign(d×(B−A))
    case GroupKind::RRP: return signOf((pin(1) - pin(0)).dot(axis(2)));           // σ = sign((B−A)·u)
    case GroupKind::RPR: return signOf((pin(2) - pin(0)).dot(axis(1)));           // σ = sign(ρ)
    case GroupKind::revoluteDistance: {
        const Row& row = plan.rows[layout->driverRow];
        const Actuator& actuator = mechanism.actuator(*row.actuator);
        const int side = row.links[1] == layout->bodies[0] ? 1 : 0;
        const Vec2 driven = mechanism.point(actuator.points[side]).position;
        const Vec2 far = mechanism.point(actuator.points[1 - side]).position;
        return signOf(cross(far - pin(0), driven - pin(0)));
    }
    case GroupKind::revoluteSlot: return signOf((pin(1) - pin(0)).dot(axis(1)));
    default: return 1;  // linear closed forms: one solution
    }
}

// ---------------------------------------------------------------------------------------
// Solvers

namespace {

using Stage = KinematicStage;

const char* stageName(Stage stage)
{
    switch (stage) {
    case Stage::position: return "position";
    case Stage::velocity: return "velocity";
    case Stage::acceleration: return "acceleration";
    }
    return "";
}

Vec2 pointVelocity(const BodyState& body, const Vec2& point) { return body.v + body.omega * perp(point - body.r); }

Vec2 pointAcceleration(const BodyState& body, const Vec2& point)
{
    const Vec2 d = point - body.r;
    return body.a + body.alpha * perp(d) - body.omega * body.omega * d;
}

/// Sets a body's rotation from (unnormalised) direction cosines, phi unwrapped by the
/// rotation from its previous state.
void setRotation(BodyState& body, double c, double s)
{
    const double norm = std::sqrt(c * c + s * s);  // c, s are products of lengths: no overflow
    c /= norm;
    s /= norm;
    body.phi = turnedAngle(body.phi, body.c, body.s, c, s);
    body.c = c;
    body.s = s;
}

/// The rotation taking the drawn vector `from` onto the current vector `to` (both non-zero).
void setRotationBetween(BodyState& body, const Vec2& from, const Vec2& to)
{
    setRotation(body, from.dot(to), cross(from, to));
}

void copyRotation(BodyState& body, const BodyState& like)
{
    body.phi = like.phi;
    body.c = like.c;
    body.s = like.s;
}

struct Solver {
    const Mechanism& mechanism;
    const ClosedFormLayout& layout;
    std::span<BodyState> bodies;
    int sigma;
    Stage stage;
    /// The links, indexed without Mechanism::link's range check: every link of a layout is
    /// a joint's link (valid by construction) and checkSpans() saw one body per link.
    std::span<const Link> links = mechanism.links();

    [[nodiscard]] BodyState& body(LinkId l) const { return bodies[l.index()]; }
    [[nodiscard]] const ClosedFormJoint& joint(int k) const { return layout.geometry[k]; }
    [[nodiscard]] const Vec2& pin(int k) const { return layout.geometry[k].point; }
    [[nodiscard]] Vec2 origin(LinkId l) const { return links[l.index()].origin; }
    /// Current position of the point of body l that was drawn at `drawnPosition`.
    [[nodiscard]] Vec2 material(LinkId l, const Vec2& drawnPosition) const
    {
        return body(l).position(drawnPosition - origin(l));
    }
    /// Puts body l's frame so that its point drawn at `drawnPosition` is at `position`
    /// (its rotation set already).
    void placeAt(LinkId l, const Vec2& drawnPosition, const Vec2& position) const
    {
        BodyState& b = body(l);
        b.r = position - b.turn(drawnPosition - origin(l));
    }
    /// The state of a body that moves with `frame` plus the relative translation `shift`
    /// (its rotation copied): used behind every prismatic joint.
    void placeShifted(LinkId l, LinkId frame, const Vec2& shift) const
    {
        copyRotation(body(l), body(frame));
        body(l).r = material(frame, origin(l)) + shift;
    }
    /// Velocity / acceleration of such a body: frame motion + relative rate + Coriolis.
    void moveShifted(LinkId l, LinkId frame, const Vec2& rate) const
    {
        BodyState& b = body(l);
        const BodyState& f = body(frame);
        b.omega = f.omega;
        b.v = pointVelocity(f, b.r) + rate;
    }
    void accelerateShifted(LinkId l, LinkId frame, const Vec2& rate, const Vec2& acceleration) const
    {
        BodyState& b = body(l);
        const BodyState& f = body(frame);
        b.alpha = f.alpha;
        b.a = pointAcceleration(f, b.r) + acceleration + 2.0 * f.omega * perp(rate);
    }
    /// A body turning about a point (velocity / acceleration of its origin).
    void moveAbout(LinkId l, const Vec2& point, const Vec2& pointVelocity, double omega) const
    {
        BodyState& b = body(l);
        b.omega = omega;
        b.v = pointVelocity + omega * perp(b.r - point);
    }
    void accelerateAbout(LinkId l, const Vec2& point, const Vec2& pointAcceleration, double alpha) const
    {
        BodyState& b = body(l);
        const Vec2 d = b.r - point;
        b.alpha = alpha;
        b.a = pointAcceleration + alpha * perp(d) - b.omega * b.omega * d;
    }
    /// Rate of the relative translation of body l with respect to `frame` (they turn together).
    [[nodiscard]] Vec2 relativeVelocity(LinkId l, LinkId frame) const
    {
        return body(l).v - pointVelocity(body(frame), body(l).r);
    }

    [[nodiscard]] static Finding fail(StepStatus status, std::string_view measureName, double measure)
    {
        return Finding{status, measureName, measure};
    }
    /// Classifies a discriminant h² against ε·L²: ok (nullopt), cannot assemble or toggle.
    [[nodiscard]] std::optional<StepStatus> discriminantStatus(double relative) const
    {
        if (relative < -kClosedFormEpsilon) return StepStatus::cannotAssemble;
        if (relative <= kClosedFormEpsilon) return StepStatus::singular;
        return std::nullopt;
    }
    [[nodiscard]] static Finding cannotAssemble(double relative)
    {
        return fail(StepStatus::cannotAssemble, "discriminant h²/L²", relative);
    }
    [[nodiscard]] static Finding singular(double sine) { return fail(StepStatus::singular, "transmission sine", sine); }
    [[nodiscard]] static bool singularSine(double sine) { return !(std::abs(sine) > kClosedFormSingularSine); }
};

double ratioOrZero(double numerator, double denominator) { return denominator > 0.0 ? numerator / denominator : 0.0; }

// ----- RRR: i (A to a), B, j (C to c) ---------------------------------------------------

struct RRRParts {
    LinkId i, j, a, c;
    Vec2 A0, B0, C0;
};

RRRParts rrrParts(const Solver& s)
{
    const LinkId i = s.layout.bodies[0];
    const LinkId j = s.layout.bodies[1];
    return {i, j, otherLink(s.joint(0).links, i), otherLink(s.joint(2).links, j), s.pin(0), s.pin(1), s.pin(2)};
}

Finding positionsRRR(const Solver& s)
{
    const RRRParts p = rrrParts(s);
    const Vec2 A = s.material(p.a, p.A0);
    const Vec2 C = s.material(p.c, p.C0);
    const double L1 = s.layout.lengths[0];  // |B0 − A0|, |B0 − C0| (fillGeometry)
    const double L2 = s.layout.lengths[1];
    const CircleCircle cc = rrrPosition(A, L1, C, L2, s.sigma);
    const double relative = cc.discriminant / (L1 * L1);
    const auto status = s.discriminantStatus(relative);
    if (cc.degenerate) return status == StepStatus::cannotAssemble ? s.cannotAssemble(relative) : s.singular(0.0);
    if (status == StepStatus::cannotAssemble) return s.cannotAssemble(relative);
    setRotationBetween(s.body(p.i), p.B0 - p.A0, cc.point - A);
    s.placeAt(p.i, p.A0, A);
    setRotationBetween(s.body(p.j), p.B0 - p.C0, cc.point - C);
    s.placeAt(p.j, p.C0, C);
    if (status) return s.singular(cross(cc.point - A, cc.point - C) / (L1 * L2));
    return {};
}

struct RRRVelocityTerms {
    Vec2 A, C, r1, r2;
    double det;
};

RRRVelocityTerms rrrTerms(const Solver& s, const RRRParts& p)
{
    const Vec2 A = s.material(p.a, p.A0);
    const Vec2 C = s.material(p.c, p.C0);
    const Vec2 B = s.material(p.i, p.B0);
    return {A, C, B - A, B - C, cross(B - A, B - C)};
}

Finding velocitiesRRR(const Solver& s)
{
    const RRRParts p = rrrParts(s);
    const RRRVelocityTerms t = rrrTerms(s, p);
    const double sine = ratioOrZero(t.det, s.layout.lengths[0] * s.layout.lengths[1]);  // |r1|·|r2|
    if (Solver::singularSine(sine)) return s.singular(sine);
    const Vec2 vA = pointVelocity(s.body(p.a), t.A);
    const Vec2 vC = pointVelocity(s.body(p.c), t.C);
    // ω_i r1⊥ − ω_j r2⊥ = v_C − v_A
    const Vec2 b = vC - vA;
    s.moveAbout(p.i, t.A, vA, b.dot(t.r2) / t.det);
    s.moveAbout(p.j, t.C, vC, b.dot(t.r1) / t.det);
    return {};
}

Finding accelerationsRRR(const Solver& s)
{
    const RRRParts p = rrrParts(s);
    const RRRVelocityTerms t = rrrTerms(s, p);
    const double sine = ratioOrZero(t.det, s.layout.lengths[0] * s.layout.lengths[1]);  // |r1|·|r2|
    if (Solver::singularSine(sine)) return s.singular(sine);
    const double wi = s.body(p.i).omega;
    const double wj = s.body(p.j).omega;
    const Vec2 aA = pointAcceleration(s.body(p.a), t.A);
    const Vec2 aC = pointAcceleration(s.body(p.c), t.C);
    const Vec2 e = (aC - wj * wj * t.r2) - (aA - wi * wi * t.r1);
    s.accelerateAbout(p.i, t.A, aA, e.dot(t.r2) / t.det);
    s.accelerateAbout(p.j, t.C, aC, e.dot(t.r1) / t.det);
    return {};
}

// ----- RRP: crank k (A to m), B, slider s on g ------------------------------------------

struct RRPParts {
    LinkId k, slider, m, g;
    Vec2 A0, B0;
    Vec2 axis;  ///< of the prismatic joint, local to both the slider and g (they turn together)
};

RRPParts rrpParts(const Solver& s)
{
    const LinkId k = s.layout.bodies[0];
    const LinkId slider = s.layout.bodies[1];
    return {k,        slider,         otherLink(s.joint(0).links, k), otherLink(s.joint(2).links, slider), s.pin(0),
            s.pin(1), s.joint(2).axis};
}

Finding positionsRRP(const Solver& s)
{
    const RRPParts p = rrpParts(s);
    const Vec2 A = s.material(p.m, p.A0);
    const double L1 = s.layout.lengths[0];  // |B0 − A0| (fillGeometry)
    const Vec2 u = s.body(p.g).turn(p.axis);
    const CircleLine cl = rrpPosition(A, L1, s.material(p.g, p.B0), u, s.sigma);
    const double relative = cl.discriminant / (L1 * L1);
    const auto status = s.discriminantStatus(relative);
    if (status == StepStatus::cannotAssemble) return s.cannotAssemble(relative);
    s.placeShifted(p.slider, p.g, cl.along * u);
    setRotationBetween(s.body(p.k), p.B0 - p.A0, cl.point - A);
    s.placeAt(p.k, p.A0, A);
    if (status) return s.singular((cl.point - A).dot(u) / L1);
    return {};
}

Finding velocitiesRRP(const Solver& s)
{
    const RRPParts p = rrpParts(s);
    const Vec2 A = s.material(p.m, p.A0);
    const Vec2 B = s.material(p.k, p.B0);
    const Vec2 u = s.body(p.g).turn(p.axis);
    const Vec2 n = perp(u);
    const Vec2 r1 = B - A;
    const double den = r1.dot(u);
    const double sine = ratioOrZero(den, s.layout.lengths[0]);  // |r1| = |B0 − A0|
    if (Solver::singularSine(sine)) return s.singular(sine);
    const Vec2 vA = pointVelocity(s.body(p.m), A);
    // ω_k r1⊥ − ṡ u = v^g_B − v_A
    const Vec2 b = pointVelocity(s.body(p.g), B) - vA;
    const double omega = b.dot(n) / den;
    const double slide = omega * cross(r1, u) - b.dot(u);
    s.moveAbout(p.k, A, vA, omega);
    s.moveShifted(p.slider, p.g, slide * u);
    return {};
}

Finding accelerationsRRP(const Solver& s)
{
    const RRPParts p = rrpParts(s);
    const Vec2 A = s.material(p.m, p.A0);
    const Vec2 B = s.material(p.k, p.B0);
    const BodyState& g = s.body(p.g);
    const Vec2 u = g.turn(p.axis);
    const Vec2 n = perp(u);
    const Vec2 r1 = B - A;
    const double den = r1.dot(u);
    const double sine = ratioOrZero(den, s.layout.lengths[0]);  // |r1| = |B0 − A0|
    if (Solver::singularSine(sine)) return s.singular(sine);
    const double omega = s.body(p.k).omega;
    const double slide = s.relativeVelocity(p.slider, p.g).dot(u);
    const Vec2 aA = pointAcceleration(s.body(p.m), A);
    // α_k r1⊥ − s̈ u = a^g_B + 2ω_g ṡ n − a_A + ω_k² r1   (with Coriolis)
    const Vec2 b = pointAcceleration(g, B) + 2.0 * g.omega * slide * n - aA + omega * omega * r1;
    const double alpha = b.dot(n) / den;
    const double slideAcceleration = alpha * cross(r1, u) - b.dot(u);
    s.accelerateAbout(p.k, A, aA, alpha);
    s.accelerateShifted(p.slider, p.g, slide * u, slideAcceleration * u);
    return {};
}

// ----- RPR: i (A to a), P between i and j, j (C to c) -----------------------------------

struct RPRParts {
    LinkId i, j, a, c;
    Vec2 A0, C0, axis;
};

RPRParts rprParts(const Solver& s)
{
    const LinkId i = s.layout.bodies[0];
    const LinkId j = s.layout.bodies[1];
    return {i, j, otherLink(s.joint(0).links, i), otherLink(s.joint(2).links, j), s.pin(0), s.pin(2), s.joint(1).axis};
}

/// Position of a body turning about O whose line (drawn axis `axis`, through the body's
/// point drawn at P0) must pass through the known point P: the RPR / slotted-lever case.
/// Returns the rotation (c, s) or the failure.
struct LeverSolution {
    std::optional<StepStatus> status;
    bool degenerate = false;  ///< P on the pivot: no direction (the state is left as it was)
    double relative = 0.0;
    double sine = 0.0;
    Vec2 axis{1.0, 0.0};
};

LeverSolution solveLever(const Vec2& O0, const Vec2& P0, const Vec2& axis, const Vec2& O, const Vec2& P, int sigma)
{
    LeverSolution out;
    const double e = cross(axis, P0 - O0);  // signed offset of the line from the pivot
    const Vec2 d = P - O;
    const LineThroughPoint line = rprDirection(d, e, sigma);
    const double scale2 = std::max(d.squaredNorm(), e * e);
    if (line.degenerate || !(scale2 > 0.0)) {
        out.degenerate = true;
        out.status = e == 0.0 ? StepStatus::singular : StepStatus::cannotAssemble;
        out.relative = e == 0.0 ? 0.0 : -1.0;
        return out;
    }
    out.relative = line.discriminant / scale2;
    if (out.relative < -kClosedFormEpsilon)
        out.status = StepStatus::cannotAssemble;
    else if (out.relative <= kClosedFormEpsilon)
        out.status = StepStatus::singular;
    out.axis = line.axis;
    out.sine = line.rho / d.norm();
    return out;
}

Finding positionsRPR(const Solver& s)
{
    const RPRParts p = rprParts(s);
    const Vec2 A = s.material(p.a, p.A0);
    const Vec2 C = s.material(p.c, p.C0);
    const LeverSolution lever = solveLever(p.A0, p.C0, p.axis, A, C, s.sigma);
    if (lever.status == StepStatus::cannotAssemble) return s.cannotAssemble(lever.relative);
    if (lever.degenerate) return s.singular(0.0);
    setRotation(s.body(p.i), p.axis.dot(lever.axis), cross(p.axis, lever.axis));
    s.placeAt(p.i, p.A0, A);
    copyRotation(s.body(p.j), s.body(p.i));
    s.placeAt(p.j, p.C0, C);
    if (lever.status) return s.singular(lever.sine);
    return {};
}

/// Velocity / acceleration of a lever turning about O with the point P (known motion)
/// sliding along its line u (current): d = P−O = ρu + e·u⊥ (docs/numerics.md).
struct LeverRates {
    double omega = 0.0;
    double alpha = 0.0;
    double sine = 0.0;
    bool singular = false;
};

LeverRates leverOmega(const Vec2& O, const Vec2& vO, const Vec2& P, const Vec2& vP, const Vec2& u)
{
    LeverRates out;
    const Vec2 d = P - O;
    const double rho = d.dot(u);
    out.sine = ratioOrZero(rho, d.norm());
    if (Solver::singularSine(out.sine)) {
        out.singular = true;
        return out;
    }
    out.omega = (vP - vO).dot(perp(u)) / rho;  // ω = b·n/ρ
    return out;
}

LeverRates leverAlpha(const Vec2& O, const Vec2& vO, const Vec2& aO, const Vec2& P, const Vec2& vP, const Vec2& aP,
                      const Vec2& u, double omega)
{
    LeverRates out;
    const Vec2 d = P - O;
    const Vec2 n = perp(u);
    const double rho = d.dot(u);
    const double e = d.dot(n);
    out.sine = ratioOrZero(rho, d.norm());
    if (Solver::singularSine(out.sine)) {
        out.singular = true;
        return out;
    }
    const double rhoRate = (vP - vO).dot(u) + e * omega;  // ρ̇ = b·u + eω
    // b'·n = ρα + 2ρ̇ω − eω²
    out.alpha = ((aP - aO).dot(n) - 2.0 * rhoRate * omega + e * omega * omega) / rho;
    return out;
}

Finding velocitiesRPR(const Solver& s)
{
    const RPRParts p = rprParts(s);
    const Vec2 A = s.material(p.a, p.A0);
    const Vec2 C = s.material(p.c, p.C0);
    const Vec2 vA = pointVelocity(s.body(p.a), A);
    const Vec2 vC = pointVelocity(s.body(p.c), C);
    const LeverRates rates = leverOmega(A, vA, C, vC, s.body(p.i).turn(p.axis));
    if (rates.singular) return s.singular(rates.sine);
    s.moveAbout(p.i, A, vA, rates.omega);
    s.moveAbout(p.j, C, vC, rates.omega);
    return {};
}

Finding accelerationsRPR(const Solver& s)
{
    const RPRParts p = rprParts(s);
    const Vec2 A = s.material(p.a, p.A0);
    const Vec2 C = s.material(p.c, p.C0);
    const BodyState& a = s.body(p.a);
    const BodyState& c = s.body(p.c);
    const Vec2 aA = pointAcceleration(a, A);
    const Vec2 aC = pointAcceleration(c, C);
    const LeverRates rates =
        leverAlpha(A, pointVelocity(a, A), aA, C, pointVelocity(c, C), aC, s.body(p.i).turn(p.axis), s.body(p.i).omega);
    if (rates.singular) return s.singular(rates.sine);
    s.accelerateAbout(p.i, A, aA, rates.alpha);
    s.accelerateAbout(p.j, C, aC, rates.alpha);
    return {};
}

// ----- PRP: i slides on a, B, j slides on c ---------------------------------------------

struct PRPParts {
    LinkId i, j, a, c;
    Vec2 B0, axis1, axis2;
};

PRPParts prpParts(const Solver& s)
{
    const LinkId i = s.layout.bodies[0];
    const LinkId j = s.layout.bodies[1];
    return {i,
            j,
            otherLink(s.joint(0).links, i),
            otherLink(s.joint(2).links, j),
            s.pin(1),
            s.joint(0).axis,
            s.joint(2).axis};
}

Finding positionsPRP(const Solver& s)
{
    const PRPParts p = prpParts(s);
    const Vec2 u1 = s.body(p.a).turn(p.axis1);
    const Vec2 u2 = s.body(p.c).turn(p.axis2);
    // B = La + s1 u1 = Lc + s2 u2  ⇒  s1 u1 + (−s2) u2 = Lc − La
    const TwoSlides slides = twoSlides(s.material(p.c, p.B0) - s.material(p.a, p.B0), u1, u2);
    if (Solver::singularSine(slides.sine)) return s.singular(slides.sine);
    s.placeShifted(p.i, p.a, slides.s1 * u1);
    s.placeShifted(p.j, p.c, -slides.s2 * u2);
    return {};
}

Finding velocitiesPRP(const Solver& s)
{
    const PRPParts p = prpParts(s);
    const Vec2 u1 = s.body(p.a).turn(p.axis1);
    const Vec2 u2 = s.body(p.c).turn(p.axis2);
    const Vec2 B = s.material(p.i, p.B0);
    // ṡ1 u1 − ṡ2 u2 = v^c_B − v^a_B
    const TwoSlides rates = twoSlides(pointVelocity(s.body(p.c), B) - pointVelocity(s.body(p.a), B), u1, u2);
    if (Solver::singularSine(rates.sine)) return s.singular(rates.sine);
    s.moveShifted(p.i, p.a, rates.s1 * u1);
    s.moveShifted(p.j, p.c, -rates.s2 * u2);
    return {};
}

Finding accelerationsPRP(const Solver& s)
{
    const PRPParts p = prpParts(s);
    const BodyState& a = s.body(p.a);
    const BodyState& c = s.body(p.c);
    const Vec2 u1 = a.turn(p.axis1);
    const Vec2 u2 = c.turn(p.axis2);
    const Vec2 B = s.material(p.i, p.B0);
    const double rate1 = s.relativeVelocity(p.i, p.a).dot(u1);
    const double rate2 = s.relativeVelocity(p.j, p.c).dot(u2);
    const Vec2 b = (pointAcceleration(c, B) + 2.0 * c.omega * rate2 * perp(u2)) -
                   (pointAcceleration(a, B) + 2.0 * a.omega * rate1 * perp(u1));
    const TwoSlides acc = twoSlides(b, u1, u2);
    if (Solver::singularSine(acc.sine)) return s.singular(acc.sine);
    s.accelerateShifted(p.i, p.a, rate1 * u1, acc.s1 * u1);
    s.accelerateShifted(p.j, p.c, rate2 * u2, -acc.s2 * u2);
    return {};
}

// ----- RPP: X (R at Z to m) slides on Y, Y slides on K ----------------------------------

struct RPPParts {
    LinkId X, Y, m, K;
    Vec2 Z0, axisXY, axisYK;
};

RPPParts rppParts(const Solver& s)
{
    const LinkId X = s.layout.bodies[0];
    const LinkId Y = s.layout.bodies[1];
    return {X,
            Y,
            otherLink(s.joint(0).links, X),
            otherLink(s.joint(2).links, Y),
            s.pin(0),
            s.joint(1).axis,
            s.joint(2).axis};
}

Finding positionsRPP(const Solver& s)
{
    const RPPParts p = rppParts(s);
    const BodyState& K = s.body(p.K);
    const Vec2 uXY = K.turn(p.axisXY);
    const Vec2 uK = K.turn(p.axisYK);
    // Z = LZ + sY uK + sX uXY
    const TwoSlides slides = twoSlides(s.material(p.m, p.Z0) - s.material(p.K, p.Z0), uXY, uK);
    if (Solver::singularSine(slides.sine)) return s.singular(slides.sine);
    s.placeShifted(p.Y, p.K, slides.s2 * uK);
    s.placeShifted(p.X, p.K, slides.s2 * uK + slides.s1 * uXY);
    return {};
}

Finding velocitiesRPP(const Solver& s)
{
    const RPPParts p = rppParts(s);
    const BodyState& K = s.body(p.K);
    const Vec2 uXY = K.turn(p.axisXY);
    const Vec2 uK = K.turn(p.axisYK);
    const Vec2 Z = s.material(p.m, p.Z0);
    const TwoSlides rates = twoSlides(pointVelocity(s.body(p.m), Z) - pointVelocity(K, Z), uXY, uK);
    if (Solver::singularSine(rates.sine)) return s.singular(rates.sine);
    s.moveShifted(p.Y, p.K, rates.s2 * uK);
    s.moveShifted(p.X, p.K, rates.s2 * uK + rates.s1 * uXY);
    return {};
}

Finding accelerationsRPP(const Solver& s)
{
    const RPPParts p = rppParts(s);
    const BodyState& K = s.body(p.K);
    const Vec2 uXY = K.turn(p.axisXY);
    const Vec2 uK = K.turn(p.axisYK);
    const Vec2 Z = s.material(p.m, p.Z0);
    const double rateY = s.relativeVelocity(p.Y, p.K).dot(uK);
    const double rateX = s.relativeVelocity(p.X, p.Y).dot(uXY);
    const Vec2 relative = rateY * uK + rateX * uXY;
    // a_Z = a^K_Z + s̈Y uK + s̈X uXY + 2ω_K (ṡY uK + ṡX uXY)⊥
    const Vec2 b = pointAcceleration(s.body(p.m), Z) - pointAcceleration(K, Z) - 2.0 * K.omega * perp(relative);
    const TwoSlides acc = twoSlides(b, uXY, uK);
    if (Solver::singularSine(acc.sine)) return s.singular(acc.sine);
    s.accelerateShifted(p.Y, p.K, rateY * uK, acc.s2 * uK);
    s.accelerateShifted(p.X, p.K, relative, acc.s2 * uK + acc.s1 * uXY);
    return {};
}

// ----- Units ----------------------------------------------------------------------------

struct UnitParts {
    LinkId b, k;  ///< the body and the known body of joints[0]
    Vec2 O0;      ///< drawn point of joints[0]
};

UnitParts unitParts(const Solver& s)
{
    const LinkId b = s.layout.bodies[0];
    return {b, otherLink(s.joint(0).links, b), s.pin(0)};
}

/// Crank: the driver fixes phi; then the pin places the frame.
struct CrankAngle {
    LinkId reference;  ///< the body the angle is measured from (ground for orientation)
    double sign;       ///< phi_b = phi_reference + sign·(x − offset)
    double offset;
};

CrankAngle crankAngle(const Solver& s, const Row& row)
{
    const LinkId b = s.layout.bodies[0];
    if (row.kind == RowKind::driveOrientation) return {kGround, 1.0, s.layout.driverOffset};
    return {otherLink(row.links, b), row.links[1] == b ? 1.0 : -1.0, s.layout.driverOffset};
}

Finding positionsCrank(const Solver& s, const Row& row, double x)
{
    const UnitParts p = unitParts(s);
    const CrankAngle angle = crankAngle(s, row);
    s.body(p.b).setAngle(s.body(angle.reference).phi + angle.sign * (x - angle.offset));
    s.placeAt(p.b, p.O0, s.material(p.k, p.O0));
    return {};
}

Finding velocitiesCrank(const Solver& s, const Row& row, double xd)
{
    const UnitParts p = unitParts(s);
    const CrankAngle angle = crankAngle(s, row);
    const Vec2 O = s.material(p.k, p.O0);
    s.moveAbout(p.b, O, pointVelocity(s.body(p.k), O), s.body(angle.reference).omega + angle.sign * xd);
    return {};
}

Finding accelerationsCrank(const Solver& s, const Row& row, double xdd)
{
    const UnitParts p = unitParts(s);
    const CrankAngle angle = crankAngle(s, row);
    const Vec2 O = s.material(p.k, p.O0);
    s.accelerateAbout(p.b, O, pointAcceleration(s.body(p.k), O), s.body(angle.reference).alpha + angle.sign * xdd);
    return {};
}

/// Slider: the driver is the relative translation along the joint's axis.
double sliderSign(const Solver& s) { return s.joint(0).links[1] == s.layout.bodies[0] ? 1.0 : -1.0; }

Finding positionsSlider(const Solver& s, double x)
{
    const UnitParts p = unitParts(s);
    const Vec2 u = s.body(p.k).turn(s.joint(0).axis);
    s.placeShifted(p.b, p.k, sliderSign(s) * x * u);
    return {};
}

Finding velocitiesSlider(const Solver& s, double xd)
{
    const UnitParts p = unitParts(s);
    const Vec2 u = s.body(p.k).turn(s.joint(0).axis);
    s.moveShifted(p.b, p.k, sliderSign(s) * xd * u);
    return {};
}

Finding accelerationsSlider(const Solver& s, double xdd)
{
    const UnitParts p = unitParts(s);
    const Vec2 u = s.body(p.k).turn(s.joint(0).axis);
    s.accelerateShifted(p.b, p.k, s.relativeVelocity(p.b, p.k), sliderSign(s) * xdd * u);
    return {};
}

/// Revolute + distance driver: the driven point E of b on circle(O) ∩ circle(F, x).
struct DistanceParts {
    Vec2 E0, F0;
    LinkId far;  ///< the link of the other end F
};

DistanceParts distanceParts(const Solver& s, const Row& row)
{
    const int side = row.links[1] == s.layout.bodies[0] ? 1 : 0;
    return {s.layout.driverPoints[side], s.layout.driverPoints[1 - side], row.links[1 - side]};
}

Finding positionsRevoluteDistance(const Solver& s, const Row& row, double x)
{
    const UnitParts p = unitParts(s);
    const DistanceParts d = distanceParts(s, row);
    if (!(x >= 0.0)) return s.fail(StepStatus::cannotAssemble, "distance", x);
    const Vec2 O = s.material(p.k, p.O0);
    const Vec2 F = s.material(d.far, d.F0);
    const double L1 = (d.E0 - p.O0).norm();
    const CircleCircle cc = rrrPosition(O, L1, F, x, s.sigma);
    const double relative = cc.discriminant / (L1 * L1);
    const auto status = s.discriminantStatus(relative);
    if (cc.degenerate) return status == StepStatus::cannotAssemble ? s.cannotAssemble(relative) : s.singular(0.0);
    if (status == StepStatus::cannotAssemble) return s.cannotAssemble(relative);
    setRotationBetween(s.body(p.b), d.E0 - p.O0, cc.point - O);
    s.placeAt(p.b, p.O0, O);
    if (status) return s.singular(ratioOrZero(cross(cc.point - O, cc.point - F), L1 * x));
    return {};
}

/// d/dt |E − F| = ẋ with E turning about O: ω·(E−O)×e = ẋ − e·(v_O − v_F); `rate` is ẋ
/// (velocity stage) or ẍ (acceleration stage, ω known).
Finding ratesRevoluteDistance(const Solver& s, const Row& row, double rate, bool acceleration)
{
    const UnitParts p = unitParts(s);
    const DistanceParts d = distanceParts(s, row);
    const BodyState& k = s.body(p.k);
    const BodyState& far = s.body(d.far);
    const Vec2 O = s.material(p.k, p.O0);
    const Vec2 E = s.material(p.b, d.E0);
    const Vec2 F = s.material(d.far, d.F0);
    const Vec2 delta = E - F;
    const double length = delta.norm();
    const Vec2 arm = E - O;
    const Vec2 e = length > 0.0 ? Vec2(delta / length) : Vec2(0.0, 0.0);
    const double den = cross(arm, e);
    const double sine = ratioOrZero(den, arm.norm());
    if (!(length > 0.0) || Solver::singularSine(sine)) return s.singular(sine);
    const Vec2 vO = pointVelocity(k, O);
    const Vec2 vF = pointVelocity(far, F);
    if (!acceleration) {
        s.moveAbout(p.b, O, vO, (rate - e.dot(vO - vF)) / den);
        return {};
    }
    const double omega = s.body(p.b).omega;
    const Vec2 deltaRate = vO + omega * perp(arm) - vF;
    const double along = e.dot(deltaRate);
    const Vec2 aO = pointAcceleration(k, O);
    const Vec2 aF = pointAcceleration(far, F);
    // ẍ = e·δ̈ + (|δ̇|² − (e·δ̇)²)/|δ|,  δ̈ = a_O + α(E−O)⊥ − ω²(E−O) − a_F
    const double rhs = rate - (deltaRate.squaredNorm() - along * along) / length - e.dot(aO - omega * omega * arm - aF);
    s.accelerateAbout(p.b, O, aO, rhs / den);
    return {};
}

/// Revolute + slot. Pin on b (b = slot.links[1]): circle–line (RRP-like); slot in b:
/// lever through a known pin (RPR-like).
struct SlotParts {
    LinkId m;        ///< the other link of the slot
    bool pinOnBody;  ///< b carries the pin (the line is in m)
    Vec2 P0, axis;
};

SlotParts slotParts(const Solver& s)
{
    const ClosedFormJoint& slot = s.joint(1);
    const LinkId b = s.layout.bodies[0];
    const bool pinOnBody = slot.links[1] == b;
    return {pinOnBody ? slot.links[0] : slot.links[1], pinOnBody, slot.point, slot.axis};
}

Finding positionsRevoluteSlot(const Solver& s)
{
    const UnitParts p = unitParts(s);
    const SlotParts q = slotParts(s);
    const Vec2 O = s.material(p.k, p.O0);
    if (q.pinOnBody) {
        const double L1 = (q.P0 - p.O0).norm();
        const Vec2 u = s.body(q.m).turn(q.axis);
        const CircleLine cl = rrpPosition(O, L1, s.material(q.m, q.P0), u, s.sigma);
        const double relative = cl.discriminant / (L1 * L1);
        const auto status = s.discriminantStatus(relative);
        if (status == StepStatus::cannotAssemble) return s.cannotAssemble(relative);
        setRotationBetween(s.body(p.b), q.P0 - p.O0, cl.point - O);
        s.placeAt(p.b, p.O0, O);
        if (status) return s.singular((cl.point - O).dot(u) / L1);
        return {};
    }
    const Vec2 P = s.material(q.m, q.P0);
    const LeverSolution lever = solveLever(p.O0, q.P0, q.axis, O, P, s.sigma);
    if (lever.status == StepStatus::cannotAssemble) return s.cannotAssemble(lever.relative);
    if (lever.degenerate) return s.singular(0.0);
    setRotation(s.body(p.b), q.axis.dot(lever.axis), cross(q.axis, lever.axis));
    s.placeAt(p.b, p.O0, O);
    if (lever.status) return s.singular(lever.sine);
    return {};
}

Finding ratesRevoluteSlot(const Solver& s, bool acceleration)
{
    const UnitParts p = unitParts(s);
    const SlotParts q = slotParts(s);
    const BodyState& k = s.body(p.k);
    const BodyState& m = s.body(q.m);
    const Vec2 O = s.material(p.k, p.O0);
    const Vec2 vO = pointVelocity(k, O);
    const Vec2 aO = pointAcceleration(k, O);
    if (q.pinOnBody) {
        const Vec2 P = s.material(p.b, q.P0);
        const Vec2 u = m.turn(q.axis);
        const Vec2 n = perp(u);
        const Vec2 r1 = P - O;
        const double den = r1.dot(u);
        const double sine = ratioOrZero(den, r1.norm());
        if (Solver::singularSine(sine)) return s.singular(sine);
        if (!acceleration) {
            s.moveAbout(p.b, O, vO, (pointVelocity(m, P) - vO).dot(n) / den);
            return {};
        }
        const double omega = s.body(p.b).omega;
        const double slide = (vO + omega * perp(r1) - pointVelocity(m, P)).dot(u);  // pin along the slot
        const Vec2 b = pointAcceleration(m, P) + 2.0 * m.omega * slide * n - aO + omega * omega * r1;
        s.accelerateAbout(p.b, O, aO, b.dot(n) / den);
        return {};
    }
    const Vec2 P = s.material(q.m, q.P0);
    const Vec2 u = s.body(p.b).turn(q.axis);
    if (!acceleration) {
        const LeverRates rates = leverOmega(O, vO, P, pointVelocity(m, P), u);
        if (rates.singular) return s.singular(rates.sine);
        s.moveAbout(p.b, O, vO, rates.omega);
        return {};
    }
    const LeverRates rates =
        leverAlpha(O, vO, aO, P, pointVelocity(m, P), pointAcceleration(m, P), u, s.body(p.b).omega);
    if (rates.singular) return s.singular(rates.sine);
    s.accelerateAbout(p.b, O, aO, rates.alpha);
    return {};
}

/// Prismatic (to k, along uJ) + slot (with m). Pin on b: the pin's line meets the slot;
/// slot in b: two slides (b along uJ, the pin along the slot uS).
Finding positionsPrismaticSlot(const Solver& s)
{
    const UnitParts p = unitParts(s);
    const SlotParts q = slotParts(s);
    const BodyState& k = s.body(p.k);
    const Vec2 uJ = k.turn(s.joint(0).axis);
    const Vec2 pinAtRest = s.material(p.k, q.P0);  // where b's point P0 would be for s = 0
    double slide = 0.0;
    if (q.pinOnBody) {
        const Vec2 uS = s.body(q.m).turn(q.axis);
        const double den = cross(uS, uJ);  // nS·uJ
        if (Solver::singularSine(den)) return s.singular(den);
        slide = perp(uS).dot(s.material(q.m, q.P0) - pinAtRest) / den;
    }
    else {
        const TwoSlides slides = twoSlides(s.material(q.m, q.P0) - pinAtRest, uJ, k.turn(q.axis));
        if (Solver::singularSine(slides.sine)) return s.singular(slides.sine);
        slide = slides.s1;
    }
    s.placeShifted(p.b, p.k, slide * uJ);
    return {};
}

Finding ratesPrismaticSlot(const Solver& s, bool acceleration)
{
    const UnitParts p = unitParts(s);
    const SlotParts q = slotParts(s);
    const BodyState& k = s.body(p.k);
    const BodyState& m = s.body(q.m);
    const Vec2 uJ = k.turn(s.joint(0).axis);
    const Vec2 P = s.material(q.pinOnBody ? p.b : q.m, q.P0);
    if (q.pinOnBody) {
        const Vec2 uS = m.turn(q.axis);
        const Vec2 nS = perp(uS);
        const double den = nS.dot(uJ);
        if (Solver::singularSine(den)) return s.singular(den);
        if (!acceleration) {
            // nS·(v_P(b) − v^m_P) = 0 with v_P(b) = v^k_P + ṡ uJ
            s.moveShifted(p.b, p.k, (nS.dot(pointVelocity(m, P) - pointVelocity(k, P)) / den) * uJ);
            return {};
        }
        const double slide = s.relativeVelocity(p.b, p.k).dot(uJ);
        const double along = (pointVelocity(s.body(p.b), P) - pointVelocity(m, P)).dot(uS);  // pin in the slot
        // nS·(a_P(b) − a^m_P) = 2 ω_m (v_P − v^m_P)·uS
        const double slideAcceleration =
            (2.0 * m.omega * along -
             nS.dot(pointAcceleration(k, P) + 2.0 * k.omega * slide * perp(uJ) - pointAcceleration(m, P))) /
            den;
        s.accelerateShifted(p.b, p.k, slide * uJ, slideAcceleration * uJ);
        return {};
    }
    const Vec2 uS = k.turn(q.axis);
    if (!acceleration) {
        const TwoSlides rates = twoSlides(pointVelocity(m, P) - pointVelocity(k, P), uJ, uS);
        if (Solver::singularSine(rates.sine)) return s.singular(rates.sine);
        s.moveShifted(p.b, p.k, rates.s1 * uJ);
        return {};
    }
    const double slide = s.relativeVelocity(p.b, p.k).dot(uJ);
    const double along = (pointVelocity(m, P) - pointVelocity(s.body(p.b), P)).dot(uS);  // pin along b's slot
    const Vec2 b = pointAcceleration(m, P) - pointAcceleration(k, P) - 2.0 * k.omega * perp(slide * uJ + along * uS);
    const TwoSlides acc = twoSlides(b, uJ, uS);
    if (Solver::singularSine(acc.sine)) return s.singular(acc.sine);
    s.accelerateShifted(p.b, p.k, slide * uJ, acc.s1 * uJ);
    return {};
}

// ----- Dispatch -------------------------------------------------------------------------

void checkSpans(const Mechanism& mechanism, const ClosedFormLayout& layout, std::span<BodyState> bodies,
                std::span<const double> coordinates, const char* function)
{
    if (bodies.size() < mechanism.links().size())
        throw std::invalid_argument(fmt::format("{}: bodies has {} entries, the mechanism has {} links", function,
                                                bodies.size(), mechanism.links().size()));
    if (layout.hasDriver && coordinates.size() <= layout.driverIndex)
        throw std::invalid_argument(fmt::format("{}: the driver coordinates have {} entries, driver {} is needed",
                                                function, coordinates.size(), layout.driverIndex));
}

constexpr Finding kNoClosedForm{StepStatus::noConvergence, "no closed form", 0.0};

/// The closed form of the solver's kind at the solver's stage (`value`: the driver's
/// coordinate, rate or acceleration; `driver`: its row, or nullptr).
Finding dispatch(const Solver& s, const Row* driver, double value)
{
    switch (s.layout.kind) {
    case GroupKind::crank:
        if (s.stage == Stage::position) return positionsCrank(s, *driver, value);
        if (s.stage == Stage::velocity) return velocitiesCrank(s, *driver, value);
        return accelerationsCrank(s, *driver, value);
    case GroupKind::slider:
        if (s.stage == Stage::position) return positionsSlider(s, value);
        if (s.stage == Stage::velocity) return velocitiesSlider(s, value);
        return accelerationsSlider(s, value);
    case GroupKind::revoluteDistance:
        if (s.stage == Stage::position) return positionsRevoluteDistance(s, *driver, value);
        return ratesRevoluteDistance(s, *driver, value, s.stage == Stage::acceleration);
    case GroupKind::revoluteSlot:
        if (s.stage == Stage::position) return positionsRevoluteSlot(s);
        return ratesRevoluteSlot(s, s.stage == Stage::acceleration);
    case GroupKind::prismaticSlot:
        if (s.stage == Stage::position) return positionsPrismaticSlot(s);
        return ratesPrismaticSlot(s, s.stage == Stage::acceleration);
    case GroupKind::RRR:
        if (s.stage == Stage::position) return positionsRRR(s);
        if (s.stage == Stage::velocity) return velocitiesRRR(s);
        return accelerationsRRR(s);
    case GroupKind::RRP:
        if (s.stage == Stage::position) return positionsRRP(s);
        if (s.stage == Stage::velocity) return velocitiesRRP(s);
        return accelerationsRRP(s);
    case GroupKind::RPR:
        if (s.stage == Stage::position) return positionsRPR(s);
        if (s.stage == Stage::velocity) return velocitiesRPR(s);
        return accelerationsRPR(s);
    case GroupKind::PRP:
        if (s.stage == Stage::position) return positionsPRP(s);
        if (s.stage == Stage::velocity) return velocitiesPRP(s);
        return accelerationsPRP(s);
    case GroupKind::RPP:
        if (s.stage == Stage::position) return positionsRPP(s);
        if (s.stage == Stage::velocity) return velocitiesRPP(s);
        return accelerationsRPP(s);
    default: return kNoClosedForm;  // not a closed-form kind
    }
}

Outcome solveWithLayout(const Mechanism& mechanism, const Plan& plan, const Group& group,
                        const ClosedFormLayout& layout, std::span<BodyState> bodies,
                        std::span<const double> coordinates, Stage stage, const char* function)
{
    checkSpans(mechanism, layout, bodies, coordinates, function);
    const Solver s{mechanism, layout, bodies, group.branch < 0 ? -1 : 1, stage};
    const double value = layout.hasDriver ? coordinates[layout.driverIndex] : 0.0;
    const Finding finding = dispatch(s, layout.hasDriver ? &plan.rows[layout.driverRow] : nullptr, value);
    if (finding.ok()) return Outcome::success();
    return named(finding, group.label(mechanism), stageName(stage));
}

/// A plan without cached layouts: derive the layout for this call (kept off the hot path,
/// the optional layout is not built when the cache answers).
[[gnu::noinline]] Outcome solveDerived(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                       std::span<BodyState> bodies, std::span<const double> coordinates, Stage stage,
                                       const char* function)
{
    const std::optional<ClosedFormLayout> derived = closedFormLayout(mechanism, plan, group);
    if (!derived) return named(kNoClosedForm, group.label(mechanism), stageName(stage));
    return solveWithLayout(mechanism, plan, group, *derived, bodies, coordinates, stage, function);
}

Outcome solve(const Mechanism& mechanism, const Plan& plan, const Group& group, std::span<BodyState> bodies,
              std::span<const double> coordinates, Stage stage, const char* function)
{
    if (const ClosedFormLayout* layout = cachedClosedFormLayout(plan, group))
        return solveWithLayout(mechanism, plan, group, *layout, bodies, coordinates, stage, function);
    return solveDerived(mechanism, plan, group, bodies, coordinates, stage, function);
}

}  // namespace

Outcome solveClosedFormStages(const Mechanism& mechanism, const Plan& plan, const Group& group,
                              const ClosedFormLayout& layout, std::span<BodyState> bodies,
                              const std::array<std::span<const double>, 3>& values, KinematicStage first,
                              KinematicStage last, KinematicStage& failedStage)
{
    static constexpr const char* kFunction = "solveClosedFormStages";
    Solver s{mechanism, layout, bodies, group.branch < 0 ? -1 : 1, first};
    const Row* driver = layout.hasDriver ? &plan.rows[layout.driverRow] : nullptr;
    for (int k = static_cast<int>(first); k <= static_cast<int>(last); ++k) {
        const std::span<const double> coordinates = values[static_cast<std::size_t>(k)];
        checkSpans(mechanism, layout, bodies, coordinates, kFunction);
        s.stage = static_cast<Stage>(k);
        const Finding finding = dispatch(s, driver, layout.hasDriver ? coordinates[layout.driverIndex] : 0.0);
        if (!finding.ok()) {
            failedStage = s.stage;
            return named(finding, group.label(mechanism), stageName(s.stage));
        }
    }
    return Outcome::success();
}

Outcome solveClosedFormPositions(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                 const ClosedFormLayout& layout, std::span<BodyState> bodies, std::span<const double> x)
{
    return solveWithLayout(mechanism, plan, group, layout, bodies, x, Stage::position, "solveClosedFormPositions");
}

Outcome solveClosedFormVelocities(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                  const ClosedFormLayout& layout, std::span<BodyState> bodies,
                                  std::span<const double> xd)
{
    return solveWithLayout(mechanism, plan, group, layout, bodies, xd, Stage::velocity, "solveClosedFormVelocities");
}

Outcome solveClosedFormAccelerations(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                     const ClosedFormLayout& layout, std::span<BodyState> bodies,
                                     std::span<const double> xdd)
{
    return solveWithLayout(mechanism, plan, group, layout, bodies, xdd, Stage::acceleration,
                           "solveClosedFormAccelerations");
}

Outcome solveClosedFormPositions(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                 std::span<BodyState> bodies, std::span<const double> x)
{
    return solve(mechanism, plan, group, bodies, x, Stage::position, "solveClosedFormPositions");
}

Outcome solveClosedFormVelocities(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                  std::span<BodyState> bodies, std::span<const double> xd)
{
    return solve(mechanism, plan, group, bodies, xd, Stage::velocity, "solveClosedFormVelocities");
}

Outcome solveClosedFormAccelerations(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                     std::span<BodyState> bodies, std::span<const double> xdd)
{
    return solve(mechanism, plan, group, bodies, xdd, Stage::acceleration, "solveClosedFormAccelerations");
}

std::vector<ClosedFormAngle> closedFormAngles(const Plan& plan, const ClosedFormLayout& layout)
{
    using Rule = ClosedFormAngle::Rule;
    const LinkId first = layout.bodies[0], second = layout.bodies[1];
    const auto known = [&](int joint, LinkId body) { return otherLink(layout.geometry[joint].links, body); };
    switch (layout.kind) {
    case GroupKind::crank: {
        // As crankAngle: the orientation is measured from the ground, an angle from the
        // driver joint's other link.
        const Row& row = plan.rows[layout.driverRow];
        const LinkId reference = row.kind == RowKind::driveOrientation ? kGround : otherLink(row.links, first);
        return {{Rule::driven, first, reference}};
    }
    case GroupKind::slider:
    case GroupKind::prismaticSlot: return {{Rule::copied, first, known(0, first)}};
    case GroupKind::revoluteDistance:
    case GroupKind::revoluteSlot: return {{Rule::turned, first, first}};
    case GroupKind::RRR: return {{Rule::turned, first, first}, {Rule::turned, second, second}};
    case GroupKind::RRP: return {{Rule::copied, second, known(2, second)}, {Rule::turned, first, first}};
    case GroupKind::RPR: return {{Rule::turned, first, first}, {Rule::copied, second, first}};
    case GroupKind::PRP: return {{Rule::copied, first, known(0, first)}, {Rule::copied, second, known(2, second)}};
    case GroupKind::RPP: {
        const LinkId frame = known(2, second);
        return {{Rule::copied, second, frame}, {Rule::copied, first, frame}};
    }
    default: return {};
    }
}

}  // namespace dyad
