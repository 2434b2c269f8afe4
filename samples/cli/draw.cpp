// `dyad draw MODEL [--step K] [--actuator A] --svg F [--animate] [--forces]`: an SVG picture
// of the mechanism at one step of its sweep (or all of them, animated with SMIL):
// links as bars or plates coloured by the Assur group of the chosen actuator's plan (its kind
// written beside it), joint symbols (revolute circle, prismatic slider block on its line,
// slot outline with its pin), ground hatching under every ground attachment (pivots, guides,
// the ground end of a distance actuator), conditioning joints filled red and non-conditioning
// ones hollow, every actuator drawn with its name (the chosen one in magenta), and with
// --forces the reaction arrows and the chosen actuator's effort with their values.
// Labels are placed by a small collision-avoidance pass: each label tries a list of
// positions around its anchor and takes the one that overlaps the fewest links, joints and
// labels already placed (summed over every frame of an animation, so the offsets stay put).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <iostream>
#include <numbers>
#include <optional>
#include <sstream>
#include <utility>

#include "commands.hpp"
#include "dyad/core/load.hpp"
#include "dyad/dynamics/analysis.hpp"
#include "format.hpp"

namespace dyad::cli {
namespace {

constexpr double kWidth = 1000.0;  // picture width in px (height follows the sweep's extent)
constexpr double kLegendWidth = 330.0;
constexpr double kTop = 92.0;                              // room for the title lines
constexpr double kUnit = 0.018 * (kWidth - kLegendWidth);  // symbol size in px
constexpr double kPi = std::numbers::pi;
const std::vector<std::string> kPalette = {"#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e",
                                           "#8c564b", "#17becf", "#e377c2", "#bcbd22"};
const std::string kReactionColour = "#e6550d";
const std::string kActuatorColour = "#c51b7d";
const std::string kOtherActuatorColour = "#8a8a8a";

std::string escape(const std::string& text)
{
    std::string out;
    for (char c : text) {
        switch (c) {
        case '&': out += "&amp;"; break;
        case '<': out += "&lt;"; break;
        case '>': out += "&gt;"; break;
        case '"': out += "&quot;"; break;
        case '\'': out += "&apos;"; break;
        default: out += c;
        }
    }
    return out;
}

std::string num(double v) { return fmt::format("{:.2f}", v); }

/// A screen point (px, y down).
struct Px {
    double x = 0, y = 0;
};

/// An axis-aligned screen box.
struct Box {
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    [[nodiscard]] double overlap(const Box& o) const
    {
        const double w = std::min(x1, o.x1) - std::max(x0, o.x0), h = std::min(y1, o.y1) - std::max(y0, o.y0);
        return w > 0 && h > 0 ? w * h : 0.0;
    }
    [[nodiscard]] bool contains(Px p) const { return p.x >= x0 && p.x <= x1 && p.y >= y0 && p.y <= y1; }
};

double pointSegmentDistance(Px p, Px a, Px b)
{
    const double dx = b.x - a.x, dy = b.y - a.y, length2 = dx * dx + dy * dy;
    double t = length2 > 0 ? ((p.x - a.x) * dx + (p.y - a.y) * dy) / length2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    return std::hypot(p.x - a.x - t * dx, p.y - a.y - t * dy);
}

bool segmentsCross(Px a, Px b, Px c, Px d)
{
    const auto side = [](Px p, Px q, Px r) { return (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x); };
    const double d1 = side(c, d, a), d2 = side(c, d, b), d3 = side(a, b, c), d4 = side(a, b, d);
    return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
}

/// Distance from a segment to a box (0 when they touch).
double segmentBoxDistance(Px a, Px b, const Box& box)
{
    if (box.contains(a) || box.contains(b)) return 0.0;
    const Px corners[4] = {{box.x0, box.y0}, {box.x1, box.y0}, {box.x1, box.y1}, {box.x0, box.y1}};
    double best = 1e300;
    for (int k = 0; k < 4; ++k) {
        if (segmentsCross(a, b, corners[k], corners[(k + 1) % 4])) return 0.0;
        best = std::min(best, pointSegmentDistance(corners[k], a, b));
    }
    const auto toBox = [&](Px p) {
        const double dx = std::max({box.x0 - p.x, 0.0, p.x - box.x1}), dy = std::max({box.y0 - p.y, 0.0, p.y - box.y1});
        return std::hypot(dx, dy);
    };
    return std::min({best, toBox(a), toBox(b)});
}

/// What labels must keep clear of, in one frame.
struct Obstacles {
    struct Stroke {
        Px a, b;
        double halfWidth;
    };
    std::vector<Stroke> strokes;
    std::vector<Box> boxes;

    void stroke(Px a, Px b, double halfWidth) { strokes.push_back({a, b, halfWidth}); }
    void disc(Px c, double r) { boxes.push_back({c.x - r, c.y - r, c.x + r, c.y + r}); }

    /// How badly a label box collides (0: free).
    [[nodiscard]] double cost(const Box& box) const
    {
        double total = 0.0;
        for (const Stroke& s : strokes) {
            const double d = segmentBoxDistance(s.a, s.b, box);
            if (d < s.halfWidth + 2.0) total += 4.0 + (s.halfWidth + 2.0 - d) * 0.2;
        }
        const double area = (box.x1 - box.x0) * (box.y1 - box.y0);
        for (const Box& b : boxes) {
            const double o = box.overlap(b);
            if (o > 0) total += 30.0 + 30.0 * o / std::max(area, 1.0);  // text over text is the worst
        }
        return total;
    }
};

/// Rough width of a sans-serif text (DejaVu Sans averages about 0.6 em per character).
/// Three significant digits without an exponent (1050 N, 72.9 N, 0.43 N·m).
std::string value(double v)
{
    const double a = std::abs(v);
    if (a >= 100) return fmt::format("{:.0f}", v);
    if (a >= 10) return fmt::format("{:.1f}", v);
    if (a >= 1) return fmt::format("{:.2f}", v);
    return fmt::format("{:.3g}", v);
}

/// value() with a typographic minus for negative values ("−347").
std::string signedValue(double v)
{
    const std::string text = value(v);
    return !text.empty() && text[0] == '-' ? "−" + text.substr(1) : text;
}

double textWidth(const std::string& text, double fontSize)
{
    std::size_t characters = 0;
    for (unsigned char c : text)
        if ((c & 0xC0) != 0x80) ++characters;
    return 0.62 * fontSize * static_cast<double>(characters);
}

Box textBox(Px centre, const std::string& text, double fontSize)
{
    const double w = textWidth(text, fontSize) / 2 + 2, h = 0.62 * fontSize;
    return {centre.x - w, centre.y - h, centre.x + w, centre.y + h};
}

/// One label to place: text, and the positions (box centres per frame) it may take, best first.
struct LabelRequest {
    std::string text;
    double fontSize = 14;
    std::vector<std::vector<Px>> candidates;  ///< [candidate][frame]
};

/// Centres of the box around an anchor in 16 directions and two distances, starting up-right.
std::vector<Px> around(const std::string& text, double fontSize, double radius)
{
    std::vector<Px> offsets;
    const double w = textWidth(text, fontSize) / 2 + 2, h = 0.62 * fontSize;
    for (double scale : {1.0, 1.9, 3.0})
        for (int k = 0; k < 16; ++k) {
            const double t = kPi / 4 - k * kPi / 8;  // 45°, 22.5°, 0°, ... (screen y down: negate sin)
            const double cx = std::cos(t), cy = -std::sin(t);
            const double r = radius * scale;
            offsets.push_back({cx * (r + w), cy * (r + h)});
        }
    return offsets;
}

/// Greedy placement: each request takes its cheapest candidate over all frames; the chosen
/// box then becomes an obstacle for the next requests.
std::vector<std::vector<Px>> placeLabels(const std::vector<LabelRequest>& requests, std::vector<Obstacles>& frames,
                                         const Box& area)
{
    std::vector<std::vector<Px>> placed;
    for (const LabelRequest& request : requests) {
        double bestCost = 1e300;
        std::size_t best = 0;
        for (std::size_t c = 0; c < request.candidates.size(); ++c) {
            double cost = 0.002 * static_cast<double>(c);  // prefer earlier candidates
            for (std::size_t f = 0; f < frames.size(); ++f) {
                const Box box = textBox(request.candidates[c][f], request.text, request.fontSize);
                cost += frames[f].cost(box) / static_cast<double>(frames.size());
                if (box.x0 < area.x0 || box.x1 > area.x1 || box.y0 < area.y0 || box.y1 > area.y1)
                    cost += 20.0 / static_cast<double>(frames.size());
            }
            if (cost < bestCost - 1e-12) {
                bestCost = cost;
                best = c;
            }
        }
        placed.push_back(request.candidates.empty() ? std::vector<Px>(frames.size()) : request.candidates[best]);
        for (std::size_t f = 0; f < frames.size(); ++f)
            frames[f].boxes.push_back(textBox(placed.back()[f], request.text, request.fontSize));
    }
    return placed;
}

/// One SVG element; `geometry` holds the attributes that move with the mechanism.
struct Shape {
    std::string tag;
    std::string style;  ///< constant attributes, written as is
    std::vector<std::pair<std::string, std::string>> geometry;
    std::string text;
};

Shape textShape(Px centre, const std::string& text, double fontSize, const std::string& style)
{
    return {"text",
            fmt::format("font-size=\"{:.0f}\" font-family=\"sans-serif\" text-anchor=\"middle\" stroke=\"white\" "
                        "stroke-width=\"3\" paint-order=\"stroke\" {}",
                        fontSize, style),
            {{"x", num(centre.x)}, {"y", num(centre.y + 0.36 * fontSize)}},
            text};
}

/// Maps model coordinates (y up) to picture coordinates (y down).
struct View {
    double minX = 0, maxY = 0, scale = 1, pad = 40, top = kTop;
    [[nodiscard]] double x(double mx) const { return pad + (mx - minX) * scale; }
    [[nodiscard]] double y(double my) const { return top + (maxY - my) * scale; }
    [[nodiscard]] Px px(const Vec2& p) const { return {x(p.x()), y(p.y())}; }
    [[nodiscard]] std::string at(const Vec2& p) const { return fmt::format("{:.2f},{:.2f}", x(p.x()), y(p.y())); }
};

/// An arc arrow of radius r around c (screen), turning counter-clockwise as seen when
/// `counterClockwise`, as an SVG path (same commands for every frame, so it animates).
std::string arcPath(Px c, double r, bool counterClockwise, double startDeg = -50.0, double spanDeg = 250.0)
{
    const double t0 = startDeg * kPi / 180, t1 = (startDeg + spanDeg) * kPi / 180;
    const Px a{c.x + r * std::cos(t0), c.y - r * std::sin(t0)}, b{c.x + r * std::cos(t1), c.y - r * std::sin(t1)};
    const int large = spanDeg > 180 ? 1 : 0;
    // Screen y points down: a visually counter-clockwise arc has sweep-flag 0.
    if (counterClockwise)
        return fmt::format("M{:.2f},{:.2f} A{:.2f},{:.2f} 0 {} 0 {:.2f},{:.2f}", a.x, a.y, r, r, large, b.x, b.y);
    return fmt::format("M{:.2f},{:.2f} A{:.2f},{:.2f} 0 {} 1 {:.2f},{:.2f}", b.x, b.y, r, r, large, a.x, a.y);
}

class Painter {
public:
    /// `pair`: mark the joints predicted to differ between the pair's two sets (the pair
    /// rule) instead of the joints that condition `set` alone.
    Painter(const Mechanism& m, const Analysis& a, std::size_t set, bool forces, const PairComparison* pair = nullptr)
        : m_(m), a_(a), set_(set), forces_(forces)
    {
        conditioning_.assign(m.joints().size(), false);
        for (JointId j : pair ? pair->predictedConditioning : a.conditioning[set].conditioning)
            conditioning_[j.index()] = true;
        chosen_.assign(m.actuators().size(), false);
        for (ActuatorId id : a.sets[set].actuators) chosen_[id.index()] = true;
    }

    /// Global position of point p on link l at a step.
    [[nodiscard]] Vec2 on(const AnalysisStep& s, LinkId l, PointId p) const
    {
        if (l.index() == 0) return m_.point(p).position;
        return s.bodies[l.index()].position(m_.local(l, p));
    }
    [[nodiscard]] Vec2 where(const AnalysisStep& s, PointId p) const
    {
        for (std::uint32_t l = 1; l < m_.links().size(); ++l)
            if (m_.links()[l].hasPoint(p)) return on(s, LinkId{l}, p);
        return m_.point(p).position;
    }
    [[nodiscard]] double angleOf(const AnalysisStep& s, LinkId l) const
    {
        return l.index() == 0 ? 0.0 : s.bodies[l.index()].phi;
    }
    [[nodiscard]] std::string colourOf(LinkId l) const
    {
        const Plan& plan = a_.forcePlans[set_];
        if (l.index() == 0 || l.index() >= plan.groupOfLink.size() || plan.groupOfLink[l.index()] < 0) return "#777777";
        return kPalette[static_cast<std::size_t>(plan.groupOfLink[l.index()]) % kPalette.size()];
    }
    [[nodiscard]] bool chosen(std::size_t actuator) const { return chosen_[actuator]; }

    /// The corners of link l at a step (its points, in file order).
    [[nodiscard]] std::vector<Vec2> corners(const AnalysisStep& s, std::uint32_t l) const
    {
        std::vector<Vec2> c;
        for (PointId p : m_.links()[l].points) c.push_back(on(s, LinkId{l}, p));
        return c;
    }
    [[nodiscard]] bool isPlate(const std::vector<Vec2>& c) const { return c.size() > 2 && !collinear(c); }

    /// The joint's axis in global axes at a step (prismatic, slot).
    [[nodiscard]] Vec2 axisOf(const AnalysisStep& s, const Joint& joint) const
    {
        return rotate(joint.axis, angleOf(s, joint.links[0]));
    }

    /// A force actuator's unit direction at a step (the README's Conventions: along X→Y, normal_to = that turned +90°).
    [[nodiscard]] Vec2 forceDirection(const AnalysisStep& s, const Actuator& act) const
    {
        if (act.directionMode == DirectionMode::fixed) return act.direction.normalized();
        Vec2 local = m_.point(act.points[1]).position - m_.point(act.points[0]).position;
        local.normalize();
        if (act.directionMode == DirectionMode::normalTo) local = perp(local);
        return rotate(local, angleOf(s, act.link));
    }

    /// The anchor of an actuator's symbol (screen): joint, link centroid, midpoint, point.
    [[nodiscard]] Px actuatorAnchor(const AnalysisStep& s, const View& v, const Actuator& act) const
    {
        switch (act.type) {
        case ActuatorType::angle:
        case ActuatorType::slide: {
            const Joint& joint = m_.joint(act.joint);
            return v.px(on(s, joint.links[1], joint.at));
        }
        case ActuatorType::orientation:
        case ActuatorType::torque: return v.px(centroid(s, act.link));
        case ActuatorType::distance:
            return v.px(0.5 * (on(s, act.links[0], act.points[0]) + on(s, act.links[1], act.points[1])));
        case ActuatorType::force: {
            const Vec2 p = on(s, act.link, act.at);
            const Px head = v.px(p);
            const Vec2 e = forceDirection(s, act);
            const double sign = effortSign(s, act);
            return {head.x - sign * 3.6 * kUnit * e.x(), head.y + sign * 3.6 * kUnit * e.y()};
        }
        }
        return {};
    }

    [[nodiscard]] Vec2 centroid(const AnalysisStep& s, LinkId l) const
    {
        Vec2 sum = Vec2::Zero();
        for (PointId p : m_.link(l).points) sum += on(s, l, p);
        return m_.link(l).points.empty() ? sum : Vec2(sum / static_cast<double>(m_.link(l).points.size()));
    }

    /// The chosen actuator's effort at a step (nullopt: not chosen, dead point, failed).
    [[nodiscard]] std::optional<double> effort(const AnalysisStep& s, std::size_t actuator) const
    {
        if (!forces_ || !chosen_[actuator] || s.forces.size() <= set_) return std::nullopt;
        const ActuatorSet& set = a_.sets[set_];
        for (std::size_t k = 0; k < set.actuators.size(); ++k)
            if (set.actuators[k].index() == actuator && k < s.forces[set_].efforts.size()) {
                const auto& e = s.forces[set_].efforts[k];
                if (e && std::isfinite(*e)) return e;
            }
        return std::nullopt;
    }
    [[nodiscard]] double effortSign(const AnalysisStep& s, const Actuator& act) const
    {
        const auto id = static_cast<std::size_t>(&act - m_.actuators().data());
        const auto e = effort(s, id);
        return e && *e < 0 ? -1.0 : 1.0;
    }

    /// The name an actuator's label shows (with its effort when forces are drawn).
    [[nodiscard]] std::string actuatorText(const AnalysisStep& s, std::size_t actuator) const
    {
        const Actuator& act = m_.actuators()[actuator];
        std::string text = act.name;
        if (!chosen_[actuator]) return text;
        if (const auto e = effort(s, actuator)) {
            // A cylinder pushes its ends apart (positive) or pulls them together; the others
            // carry the sign of their own direction (turning sense, axis, force direction).
            if (act.type == ActuatorType::distance)
                text += fmt::format(" = {} {} {}", value(std::abs(*e)), effortUnit(act), *e < 0 ? "pull" : "push");
            else
                text += fmt::format(" = {} {}", signedValue(*e), effortUnit(act));
        }
        else if (forces_ && s.forces.size() > set_ && s.forces[set_].outcome.status == StepStatus::deadPoint)
            text += " = ∞ (dead point)";
        return text;
    }

    /// Groups of points drawn at the same place throughout (e.g. an alias over its
    /// original): they get one label "Q, Qa".
    [[nodiscard]] std::vector<std::vector<PointId>> pointLabels(const std::vector<AnalysisStep>& steps,
                                                                const View& v) const
    {
        std::vector<std::vector<PointId>> groups;
        for (std::uint32_t p = 0; p < m_.points().size(); ++p) {
            bool merged = false;
            for (auto& g : groups) {
                bool same = true;
                for (const AnalysisStep& s : steps) {
                    const Px a = v.px(where(s, g[0])), b = v.px(where(s, PointId{p}));
                    if (std::hypot(a.x - b.x, a.y - b.y) > 1.5) same = false;
                }
                if (same) {
                    g.push_back(PointId{p});
                    merged = true;
                    break;
                }
            }
            if (!merged) groups.push_back({PointId{p}});
        }
        return groups;
    }

    /// The obstacles of one frame: links, joints, ground symbols, actuators.
    [[nodiscard]] Obstacles obstacles(const AnalysisStep& s, const View& v) const
    {
        Obstacles o;
        for (std::uint32_t l = 1; l < m_.links().size(); ++l) {
            const std::vector<Vec2> c = corners(s, l);
            if (c.size() == 1) {
                o.disc(v.px(c[0]), 1.4 * kUnit);
                continue;
            }
            const bool plate = isPlate(c);
            const double half = (plate ? 0.2 : 0.4) * kUnit;
            for (std::size_t k = 0; k + 1 < c.size(); ++k) o.stroke(v.px(c[k]), v.px(c[k + 1]), half);
            if (plate) o.stroke(v.px(c.back()), v.px(c[0]), half);
        }
        for (const Joint& joint : m_.joints()) {
            const Px c = v.px(on(s, joint.links[1], joint.at));
            o.disc(c, 0.7 * kUnit);
            const auto j = static_cast<std::size_t>(&joint - m_.joints().data());
            if (j < slots_.size() && slots_[j]) {
                const SlotShape& slot = *slots_[j];
                o.stroke(v.px(carried(s, joint.links[0], slot.a)), v.px(carried(s, joint.links[0], slot.b)),
                         0.8 * kUnit);
                if (slot.connector)
                    o.stroke(v.px(carried(s, joint.links[0], slot.connector->first)),
                             v.px(carried(s, joint.links[0], slot.connector->second)), 0.4 * kUnit);
            }
            else if (joint.type != JointType::revolute) {
                const Vec2 axis = axisOf(s, joint);
                const double reach = (joint.type == JointType::prismatic ? 5.0 : 3.5) * kUnit;
                o.stroke({c.x - reach * axis.x(), c.y + reach * axis.y()},
                         {c.x + reach * axis.x(), c.y - reach * axis.y()}, 1.0 * kUnit);
            }
        }
        for (const Px& g : groundSpots(v))
            o.boxes.push_back({g.x - 1.9 * kUnit, g.y, g.x + 1.9 * kUnit, g.y + 2.6 * kUnit});
        for (const Actuator& act : m_.actuators()) {
            if (act.type == ActuatorType::distance) {
                o.stroke(v.px(on(s, act.links[0], act.points[0])), v.px(on(s, act.links[1], act.points[1])),
                         0.6 * kUnit);
            }
            else if (act.type == ActuatorType::force) {
                const Px head = v.px(on(s, act.link, act.at));
                o.stroke(actuatorAnchor(s, v, act), head, 0.3 * kUnit);
            }
            else if (act.type != ActuatorType::slide) {
                o.disc(actuatorAnchor(s, v, act), 1.9 * kUnit);
            }
        }
        return o;
    }

    /// Label requests (point names, actuator names, group kinds); `frames` are the layout frames.
    [[nodiscard]] std::vector<LabelRequest> labelRequests(const std::vector<AnalysisStep>& steps, const View& v,
                                                          const std::vector<std::vector<PointId>>& points) const
    {
        std::vector<LabelRequest> requests;
        const auto offsetAll = [&](const std::function<Px(const AnalysisStep&)>& anchor, const std::vector<Px>& offsets,
                                   LabelRequest& r) {
            std::vector<Px> anchors;
            for (const AnalysisStep& s : steps) anchors.push_back(anchor(s));
            for (const Px& d : offsets) {
                std::vector<Px> c;
                for (const Px& a : anchors) c.push_back({a.x + d.x, a.y + d.y});
                r.candidates.push_back(std::move(c));
            }
        };
        for (const auto& group : points) {
            LabelRequest r;
            for (PointId p : group) r.text += (r.text.empty() ? "" : ", ") + m_.point(p).name;
            r.fontSize = 15;
            const PointId p = group[0];
            offsetAll([&](const AnalysisStep& s) { return v.px(where(s, p)); }, around(r.text, r.fontSize, 0.9 * kUnit),
                      r);
            requests.push_back(std::move(r));
        }
        for (std::size_t a = 0; a < m_.actuators().size(); ++a) {
            const Actuator& act = m_.actuators()[a];
            LabelRequest r;
            r.text = actuatorText(steps[0], a);
            r.fontSize = 14;
            const double radius = act.type == ActuatorType::distance ? 0.8 * kUnit
                                  : act.type == ActuatorType::force  ? 0.5 * kUnit
                                                                     : 1.8 * kUnit;
            offsetAll([&](const AnalysisStep& s) { return actuatorAnchor(s, v, act); },
                      around(r.text, r.fontSize, radius), r);
            requests.push_back(std::move(r));
        }
        const Plan& plan = a_.forcePlans[set_];
        for (std::size_t g = 0; g < plan.groups.size(); ++g) {
            LabelRequest r;
            r.text = groupText(plan.groups[g]);
            r.fontSize = 16;
            // Candidates: beside the middle of each of the group's bars, or the middle of a plate.
            for (LinkId l : plan.groups[g].links) {
                const std::vector<Vec2> c0 = corners(steps[0], l.index());
                if (c0.empty()) continue;
                if (c0.size() == 1 || isPlate(c0)) {
                    offsetAll([&](const AnalysisStep& s) { return v.px(centroid(s, l)); },
                              c0.size() == 1 ? around(r.text, r.fontSize, 1.6 * kUnit) : std::vector<Px>{{0, 0}}, r);
                    continue;
                }
                for (std::size_t k = 0; k + 1 < c0.size(); ++k)
                    for (double side : {1.0, -1.0})
                        for (double at : {0.5, 0.3, 0.7}) {
                            LabelRequest& req = r;
                            std::vector<Px> c;
                            for (const AnalysisStep& s : steps) {
                                const std::vector<Vec2> cs = corners(s, l.index());
                                const Px a = v.px(cs[k]), b = v.px(cs[k + 1]);
                                const double dx = b.x - a.x, dy = b.y - a.y,
                                             length = std::max(std::hypot(dx, dy), 1e-9);
                                const double nx = -dy / length * side, ny = dx / length * side;
                                const double w = textWidth(r.text, r.fontSize) / 2 + 2, h = 0.62 * r.fontSize;
                                const double reach = 0.6 * kUnit + 3 + std::abs(nx) * w + std::abs(ny) * h;
                                c.push_back({a.x + at * dx + reach * nx, a.y + at * dy + reach * ny});
                            }
                            req.candidates.push_back(std::move(c));
                        }
            }
            requests.push_back(std::move(r));
        }
        return requests;
    }

    [[nodiscard]] static std::string groupText(const Group& g) { return groupName(g); }

    /// Screen spots (pivot points) that get a ground symbol: ground pivots and the ground
    /// ends of distance actuators.
    [[nodiscard]] std::vector<Px> groundSpots(const View& v) const
    {
        std::vector<bool> done(m_.points().size(), false);
        std::vector<Px> spots;
        const auto add = [&](PointId p) {
            if (done[p.index()]) return;
            done[p.index()] = true;
            spots.push_back(v.px(m_.point(p).position));
        };
        for (const Joint& joint : m_.joints())
            if (joint.type == JointType::revolute && (joint.links[0].index() == 0 || joint.links[1].index() == 0))
                add(joint.at);
        for (const Actuator& act : m_.actuators())
            if (act.type == ActuatorType::distance)
                for (int k = 0; k < 2; ++k)
                    if (act.links[k].index() == 0) add(act.points[k]);
        return spots;
    }

    /// Ground symbols (triangle and hatching) under every ground pivot, hatching along fixed guides.
    [[nodiscard]] std::string ground(const View& v, const std::vector<AnalysisStep>& sweep) const
    {
        std::string out;
        const double u = kUnit;
        for (const Px& g : groundSpots(v)) {
            const double x = g.x, y = g.y;
            out += fmt::format(
                "<polygon points=\"{:.2f},{:.2f} {:.2f},{:.2f} {:.2f},{:.2f}\" fill=\"#ddd\" stroke=\"#444\" "
                "stroke-width=\"1.5\"/>\n",
                x, y, x - 1.2 * u, y + 1.8 * u, x + 1.2 * u, y + 1.8 * u);
            out += fmt::format(
                "<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"#444\" stroke-width=\"2\"/>\n",
                x - 1.8 * u, y + 1.8 * u, x + 1.8 * u, y + 1.8 * u);
            for (int k = 0; k < 6; ++k) {
                const double hx = x - 1.8 * u + (k + 1) * 0.6 * u;
                out += fmt::format(
                    "<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"#444\" "
                    "stroke-width=\"1.2\"/>\n",
                    hx, y + 1.8 * u, hx - 0.6 * u, y + 2.5 * u);
            }
        }
        // Fixed guides (slot or prismatic in ground): a line with hatching on one side.
        for (const Joint& joint : m_.joints()) {
            if (joint.type == JointType::revolute || joint.links[0].index() != 0) continue;
            const Vec2 c = m_.point(joint.at).position;
            const Vec2 n = perp(joint.axis);
            // The guide covers the pin's whole travel over the sweep.
            double lo = 0.0, hi = 0.0;
            for (const AnalysisStep& s : sweep) {
                const double t = (on(s, joint.links[1], joint.at) - c).dot(joint.axis);
                lo = std::min(lo, t);
                hi = std::max(hi, t);
            }
            const double reach = 3.0 * u / v.scale, below = 1.0 * u / v.scale;
            const Vec2 a = c + (lo - reach) * joint.axis - below * n, b = c + (hi + reach) * joint.axis - below * n;
            out += fmt::format(
                "<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"#444\" stroke-width=\"2\"/>\n",
                v.x(a.x()), v.y(a.y()), v.x(b.x()), v.y(b.y()));
            const int count = static_cast<int>((b - a).norm() / (0.8 * u / v.scale));
            for (int k = 1; k <= count; ++k) {
                const Vec2 base = a + (k * 0.8 * u / v.scale) * joint.axis;
                const Vec2 tip = base - (0.6 * u / v.scale) * (joint.axis + n);
                out += fmt::format(
                    "<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"#444\" "
                    "stroke-width=\"1.2\"/>\n",
                    v.x(base.x()), v.y(base.y()), v.x(tip.x()), v.y(tip.y()));
            }
        }
        return out;
    }

    /// The moving part of the picture at one step, always the same shapes in the same order.
    /// `labels` are the placed label centres of this frame (points, actuators, groups).
    [[nodiscard]] std::vector<Shape> scene(const AnalysisStep& s, const View& v, const std::vector<Px>& labels,
                                           const std::vector<std::vector<PointId>>& pointGroups) const
    {
        std::vector<Shape> shapes;
        const double unit = kUnit;
        // Links: bars and plates.
        for (std::uint32_t l = 1; l < m_.links().size(); ++l) {
            const Link& link = m_.links()[l];
            const std::string colour = colourOf(LinkId{l});
            const std::vector<Vec2> c = corners(s, l);
            std::string points;
            for (const Vec2& p : c) points += v.at(p) + " ";
            if (c.size() == 1) {
                std::string box;
                for (auto [dx, dy] : {std::pair{-1.3, -0.9}, {1.3, -0.9}, {1.3, 0.9}, {-1.3, 0.9}})
                    box += fmt::format("{:.2f},{:.2f} ", v.x(c[0].x()) + dx * unit, v.y(c[0].y()) + dy * unit);
                shapes.push_back(
                    {"polygon",
                     fmt::format("fill=\"{}\" fill-opacity=\"0.35\" stroke=\"{}\" stroke-width=\"2\"", colour, colour),
                     {{"points", box}},
                     ""});
            }
            else if (!isPlate(c)) {
                // Massless links (e.g. an alias or auxiliary mechanism) are drawn thin and dashed.
                const std::string dash =
                    link.mass ? "" : fmt::format(" stroke-dasharray=\"{:.1f},{:.1f}\"", 1.2 * unit, 0.6 * unit);
                shapes.push_back(
                    {"polyline",
                     fmt::format("fill=\"none\" stroke=\"{}\" stroke-width=\"{:.1f}\" stroke-linecap=\"round\" "
                                 "stroke-linejoin=\"round\" stroke-opacity=\"0.85\"{}",
                                 colour, (link.mass ? 0.7 : 0.4) * unit, dash),
                     {{"points", points}},
                     ""});
            }
            else {
                const std::string dash =
                    link.mass ? "" : fmt::format(" stroke-dasharray=\"{:.1f},{:.1f}\"", 1.2 * unit, 0.6 * unit);
                shapes.push_back({"polygon",
                                  fmt::format("fill=\"{}\" fill-opacity=\"{}\" stroke=\"{}\" stroke-width=\"{:.1f}\" "
                                              "stroke-linejoin=\"round\"{}",
                                              colour, link.mass ? "0.3" : "0.08", colour, 0.35 * unit, dash),
                                  {{"points", points}},
                                  ""});
            }
        }
        // Actuators: the chosen set in magenta, the others grey.
        for (std::size_t a = 0; a < m_.actuators().size(); ++a) {
            const Actuator& act = m_.actuators()[a];
            const bool mine = chosen_[a];
            const std::string colour = mine ? kActuatorColour : kOtherActuatorColour;
            const std::string marker = mine ? "url(#arrowA)" : "url(#arrowG)";
            const std::string opacity = mine ? "1" : "0.75";
            const Px anchor = actuatorAnchor(s, v, act);
            switch (act.type) {
            case ActuatorType::distance: {
                // A cylinder: a wide barrel from the first point, a thin rod to the second.
                const Px p = v.px(on(s, act.links[0], act.points[0])), q = v.px(on(s, act.links[1], act.points[1]));
                const Px m1{p.x + 0.55 * (q.x - p.x), p.y + 0.55 * (q.y - p.y)};
                const Px m2{p.x + 0.45 * (q.x - p.x), p.y + 0.45 * (q.y - p.y)};
                shapes.push_back({"line",
                                  fmt::format("stroke=\"{}\" stroke-width=\"{:.1f}\" stroke-opacity=\"{}\" "
                                              "stroke-linecap=\"round\"",
                                              colour, 0.3 * unit, opacity),
                                  {{"x1", num(m2.x)}, {"y1", num(m2.y)}, {"x2", num(q.x)}, {"y2", num(q.y)}},
                                  ""});
                shapes.push_back({"line",
                                  fmt::format("stroke=\"{}\" stroke-width=\"{:.1f}\" stroke-opacity=\"{}\"", colour,
                                              1.1 * unit, opacity),
                                  {{"x1", num(p.x)}, {"y1", num(p.y)}, {"x2", num(m1.x)}, {"y2", num(m1.y)}},
                                  ""});
                for (const Px& end : {p, q})
                    shapes.push_back({"circle",
                                      fmt::format("r=\"{:.1f}\" fill=\"white\" stroke=\"{}\" stroke-width=\"2\"",
                                                  0.4 * unit, colour),
                                      {{"cx", num(end.x)}, {"cy", num(end.y)}},
                                      ""});
                // Its force on each end (pushing apart when positive).
                const auto e = effort(s, a);
                const double sign = e && *e < 0 ? -1.0 : 1.0;
                const double dx = q.x - p.x, dy = q.y - p.y, length = std::max(std::hypot(dx, dy), 1e-9);
                const double ux = dx / length, uy = dy / length, arrow = 3.4 * unit;
                for (int end = 0; end < 2; ++end) {
                    const Px at = end ? q : p;
                    const double out = (end ? 1.0 : -1.0) * sign;
                    const Px from = sign > 0 ? at : Px{at.x - out * arrow * ux, at.y - out * arrow * uy};
                    const Px to = sign > 0 ? Px{at.x + out * arrow * ux, at.y + out * arrow * uy} : at;
                    shapes.push_back({"line",
                                      fmt::format("stroke=\"{}\" stroke-width=\"2.5\" marker-end=\"{}\"{}",
                                                  kActuatorColour, "url(#arrowA)", e ? "" : " visibility=\"hidden\""),
                                      {{"x1", num(from.x)}, {"y1", num(from.y)}, {"x2", num(to.x)}, {"y2", num(to.y)}},
                                      ""});
                }
                break;
            }
            case ActuatorType::force: {
                const Px head = v.px(on(s, act.link, act.at));
                shapes.push_back(
                    {"line",
                     fmt::format("stroke=\"{}\" stroke-width=\"3\" stroke-opacity=\"{}\" marker-end=\"{}\"", colour,
                                 opacity, marker),
                     {{"x1", num(anchor.x)}, {"y1", num(anchor.y)}, {"x2", num(head.x)}, {"y2", num(head.y)}},
                     ""});
                break;
            }
            case ActuatorType::slide: {
                // A double arrow along the guide beside the block.
                const Joint& joint = m_.joint(act.joint);
                const Vec2 axis = axisOf(s, joint);
                const Vec2 n = perp(axis);
                const double off = 1.6 * unit, reach = 2.4 * unit;
                const Px a0{anchor.x - reach * axis.x() + off * n.x(), anchor.y + reach * axis.y() - off * n.y()};
                const Px a1{anchor.x + reach * axis.x() + off * n.x(), anchor.y - reach * axis.y() - off * n.y()};
                const auto e = effort(s, a);
                const bool backwards = e && *e < 0;
                shapes.push_back({"line",
                                  fmt::format("stroke=\"{}\" stroke-width=\"2.5\" stroke-opacity=\"{}\" "
                                              "marker-end=\"{}\"",
                                              colour, opacity, marker),
                                  {{"x1", num(backwards ? a1.x : a0.x)},
                                   {"y1", num(backwards ? a1.y : a0.y)},
                                   {"x2", num(backwards ? a0.x : a1.x)},
                                   {"y2", num(backwards ? a0.y : a1.y)}},
                                  ""});
                break;
            }
            case ActuatorType::angle:
            case ActuatorType::orientation:
            case ActuatorType::torque: {
                const auto e = effort(s, a);
                shapes.push_back({"path",
                                  fmt::format("fill=\"none\" stroke=\"{}\" stroke-width=\"2.5\" stroke-opacity=\"{}\" "
                                              "marker-end=\"{}\"",
                                              colour, opacity, marker),
                                  {{"d", arcPath(anchor, 1.5 * unit, !(e && *e < 0))}},
                                  ""});
                break;
            }
            }
        }
        // Joints.
        for (std::uint32_t j = 0; j < m_.joints().size(); ++j) {
            const Joint& joint = m_.joints()[j];
            const Vec2 c = on(s, joint.links[1], joint.at);
            const std::string fill = conditioning_[j] ? "#d62728" : "white";
            if (joint.type != JointType::revolute) {
                const Vec2 axis = axisOf(s, joint);
                const Vec2 n = perp(axis);
                const double px = v.x(c.x()), py = v.y(c.y());
                // Screen directions (y flipped).
                const double ax = axis.x(), ay = -axis.y(), nx = n.x(), ny = -n.y();
                const auto rect = [&](double along, double across) {
                    std::string r;
                    for (auto [sa, sn] : {std::pair{-1.0, -1.0}, {1.0, -1.0}, {1.0, 1.0}, {-1.0, 1.0}})
                        r += fmt::format("{:.2f},{:.2f} ", px + sa * along * ax + sn * across * nx,
                                         py + sa * along * ay + sn * across * ny);
                    return r;
                };
                if (joint.type == JointType::prismatic) {
                    shapes.push_back({"line",
                                      "stroke=\"#444\" stroke-width=\"1.5\" stroke-dasharray=\"6,3\"",
                                      {{"x1", num(px - 5 * unit * ax)},
                                       {"y1", num(py - 5 * unit * ay)},
                                       {"x2", num(px + 5 * unit * ax)},
                                       {"y2", num(py + 5 * unit * ay)}},
                                      ""});
                    shapes.push_back(
                        {"polygon",
                         fmt::format("fill=\"{}\" fill-opacity=\"0.85\" stroke=\"#222\" stroke-width=\"2\"", fill),
                         {{"points", rect(1.6 * unit, 0.9 * unit)}},
                         ""});
                }
                else if (j < slots_.size() && slots_[j]) {
                    // The slotted link through its slot: a bar in the link's colour along the
                    // pin's whole travel (joined to the link's nearest point if off it), the
                    // slot's opening in it, the pin.
                    const SlotShape& slot = *slots_[j];
                    const LinkId slotted = joint.links[0];
                    const std::string colour = colourOf(slotted);
                    const Px a = v.px(carried(s, slotted, slot.a)), b = v.px(carried(s, slotted, slot.b));
                    if (slot.connector) {
                        const Px p = v.px(carried(s, slotted, slot.connector->first));
                        const Px q = v.px(carried(s, slotted, slot.connector->second));
                        shapes.push_back({"line",
                                          fmt::format("stroke=\"{}\" stroke-width=\"{:.1f}\" stroke-linecap=\"round\" "
                                                      "stroke-opacity=\"0.85\"",
                                                      colour, 0.7 * unit),
                                          {{"x1", num(p.x)}, {"y1", num(p.y)}, {"x2", num(q.x)}, {"y2", num(q.y)}},
                                          ""});
                    }
                    shapes.push_back({"line",
                                      fmt::format("stroke=\"{}\" stroke-width=\"{:.1f}\" stroke-linecap=\"round\" "
                                                  "stroke-opacity=\"0.85\"",
                                                  colour, 1.5 * unit),
                                      {{"x1", num(a.x)}, {"y1", num(a.y)}, {"x2", num(b.x)}, {"y2", num(b.y)}},
                                      ""});
                    shapes.push_back({"line",
                                      fmt::format("stroke=\"{}\" stroke-width=\"{:.1f}\" stroke-linecap=\"round\"",
                                                  conditioning_[j] ? "#f4b6b6" : "white", 0.8 * unit),
                                      {{"x1", num(a.x)}, {"y1", num(a.y)}, {"x2", num(b.x)}, {"y2", num(b.y)}},
                                      ""});
                    shapes.push_back(
                        {"circle",
                         fmt::format("r=\"{:.1f}\" fill=\"{}\" stroke=\"#222\" stroke-width=\"2\"", 0.5 * unit, fill),
                         {{"cx", num(px)}, {"cy", num(py)}},
                         ""});
                }
                else {
                    shapes.push_back(
                        {"polygon",
                         fmt::format("fill=\"{}\" fill-opacity=\"0.25\" stroke=\"#222\" stroke-width=\"2\"",
                                     conditioning_[j] ? "#d62728" : "white"),
                         {{"points", rect(3.5 * unit, 0.7 * unit)}},
                         ""});
                    shapes.push_back(
                        {"circle",
                         fmt::format("r=\"{:.1f}\" fill=\"{}\" stroke=\"#222\" stroke-width=\"2\"", 0.5 * unit, fill),
                         {{"cx", num(px)}, {"cy", num(py)}},
                         ""});
                }
                continue;
            }
            shapes.push_back(
                {"circle",
                 fmt::format("r=\"{:.1f}\" fill=\"{}\" stroke=\"#222\" stroke-width=\"2\"", 0.55 * unit, fill),
                 {{"cx", num(v.x(c.x()))}, {"cy", num(v.y(c.y()))}},
                 ""});
        }
        // Labels: point names, actuator names, group kinds.
        std::size_t k = 0;
        for (const auto& group : pointGroups) {
            std::string text;
            for (PointId p : group) text += (text.empty() ? "" : ", ") + m_.point(p).name;
            shapes.push_back(textShape(labels[k++], text, 15, "fill=\"#111\""));
        }
        for (std::size_t a = 0; a < m_.actuators().size(); ++a)
            shapes.push_back(textShape(
                labels[k++], actuatorText(s, a), 14,
                fmt::format("font-style=\"italic\" fill=\"{}\"", chosen_[a] ? kActuatorColour : kOtherActuatorColour)));
        const Plan& plan = a_.forcePlans[set_];
        for (std::size_t g = 0; g < plan.groups.size(); ++g)
            shapes.push_back(textShape(labels[k++], groupText(plan.groups[g]), 16,
                                       fmt::format("font-weight=\"bold\" fill=\"{}\"", kPalette[g % kPalette.size()])));
        return shapes;
    }

    /// Reaction arrows (force exerted by the joint's first link on its second), their labels
    /// placed clear of the drawing.
    [[nodiscard]] std::string forces(const AnalysisStep& s, const View& v, Obstacles& obstacles, const Box& area,
                                     double& largestOut) const
    {
        largestOut = 0.0;
        if (s.forces.size() <= set_ || !s.forces[set_].outcome.ok()) return "";
        const auto& reactions = s.forces[set_].reactions;
        double largest = 0.0;
        for (const JointReaction& r : reactions) largest = std::max(largest, r.force.norm());
        if (!(largest > 0.0) || !std::isfinite(largest)) return "";
        largestOut = largest;
        const double length = 0.12 * (kWidth - kLegendWidth);
        std::string out;
        std::vector<LabelRequest> requests;
        for (std::uint32_t j = 0; j < m_.joints().size(); ++j) {
            const JointReaction& r = reactions[j];
            const double magnitude = r.force.norm();
            if (!(magnitude > 1e-9 * largest) || !std::isfinite(magnitude)) continue;
            const Joint& joint = m_.joints()[j];
            const Px c = v.px(on(s, joint.links[1], joint.at));
            // Length ∝ force, at least 2 symbol units so that the head stays visible.
            const double k = std::max(length * magnitude / largest, 2.2 * kUnit);
            const double dx = r.force.x() / magnitude, dy = -r.force.y() / magnitude;
            const Px tip{c.x + k * dx, c.y + k * dy};
            out += fmt::format(
                "<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"{}\" stroke-width=\"2.5\" "
                "marker-end=\"url(#arrowR)\"/>\n",
                c.x, c.y, tip.x, tip.y, kReactionColour);
            obstacles.stroke(c, tip, 2.0);
            LabelRequest label;
            label.text = fmt::format("{}: {} N", joint.name, value(magnitude));
            label.fontSize = 13;
            for (double radius : {4.0, 1.6 * kUnit})
                for (const Px& d : around(label.text, label.fontSize, radius))
                    label.candidates.push_back({{tip.x + d.x, tip.y + d.y}});
            for (double at : {0.5, 0.7, 0.3})
                for (double side : {1.0, -1.0}) {
                    const double w = textWidth(label.text, label.fontSize) / 2 + 2, h = 0.62 * label.fontSize;
                    const double nx = -dy * side, ny = dx * side;
                    const double reach = 4 + std::abs(nx) * w + std::abs(ny) * h;
                    label.candidates.push_back({{c.x + at * k * dx + reach * nx, c.y + at * k * dy + reach * ny}});
                }
            requests.push_back(std::move(label));
        }
        // Arrows first (all of them are obstacles), then their labels.
        std::vector<Obstacles> frames{obstacles};
        const auto placed = placeLabels(requests, frames, area);
        for (std::size_t r = 0; r < requests.size(); ++r) {
            const Shape t = textShape(placed[r][0], requests[r].text, requests[r].fontSize,
                                      fmt::format("fill=\"{}\"", kReactionColour));
            out += fmt::format("<text {} x=\"{}\" y=\"{}\">{}</text>\n", t.style, t.geometry[0].second,
                               t.geometry[1].second, escape(t.text));
        }
        obstacles = frames[0];
        return out;
    }

    /// The slots' extents over the sweep (the pin's whole travel along each slot, in the
    /// slotted link's frame) and, where the slotted link's points do not reach its slot, the
    /// bar that joins them: the link is drawn through its slot.
    void prepareSlots(const std::vector<AnalysisStep>& sweep, double margin)
    {
        slots_.assign(m_.joints().size(), std::nullopt);
        for (std::uint32_t j = 0; j < m_.joints().size(); ++j) {
            const Joint& joint = m_.joints()[j];
            if (joint.type != JointType::slot) continue;
            const LinkId slotted = joint.links[0];
            double lo = 0.0, hi = 0.0;
            for (const AnalysisStep& s : sweep) {
                const double t = (on(s, joint.links[1], joint.at) - on(s, slotted, joint.at)).dot(axisOf(s, joint));
                lo = std::min(lo, t);
                hi = std::max(hi, t);
            }
            SlotShape slot;
            const Vec2 origin = m_.local(slotted, joint.at);
            slot.a = origin + (lo - margin) * joint.axis;
            slot.b = origin + (hi + margin) * joint.axis;
            // The link's point nearest to the slot, joined to the slot when it is off the slot's line segment.
            double nearest = 1e300;
            for (PointId p : m_.link(slotted).points) {
                const Vec2 q = m_.local(slotted, p);
                const double t = std::clamp((q - slot.a).dot(joint.axis), 0.0, (slot.b - slot.a).norm());
                const Vec2 foot = slot.a + t * joint.axis;
                if ((q - foot).norm() < nearest) {
                    nearest = (q - foot).norm();
                    slot.connector = {q, foot};
                }
            }
            if (!(nearest > 1e-6 * m_.lengthScale())) slot.connector.reset();
            slots_[j] = slot;
        }
    }

    /// A point given in the drawn frame of link l (m.local), where it is at a step.
    [[nodiscard]] Vec2 carried(const AnalysisStep& s, LinkId l, const Vec2& local) const
    {
        if (l.index() == 0) return local + m_.link(l).origin;
        return s.bodies[l.index()].position(local);
    }

private:
    struct SlotShape {
        Vec2 a, b;                                       ///< the slot's ends in the slotted link's frame
        std::optional<std::pair<Vec2, Vec2>> connector;  ///< link point → slot, same frame
    };

    static bool collinear(const std::vector<Vec2>& c)
    {
        double size = 0.0, area = 0.0;
        for (std::size_t i = 1; i < c.size(); ++i) size = std::max(size, (c[i] - c[0]).norm());
        for (std::size_t i = 1; i + 1 < c.size(); ++i)
            area = std::max(area, std::abs(cross(c[i] - c[0], c[i + 1] - c[0])));
        return area <= 1e-6 * size * size;
    }

    const Mechanism& m_;
    const Analysis& a_;
    std::size_t set_;
    bool forces_;
    std::vector<bool> conditioning_;
    std::vector<bool> chosen_;
    std::vector<std::optional<SlotShape>> slots_;  ///< by joint (prepareSlots)
};

void writeShape(std::ostream& out, const Shape& first, const std::vector<const Shape*>& frames, double duration)
{
    out << '<' << first.tag << ' ' << first.style;
    for (const auto& [name, value] : first.geometry) out << ' ' << name << "=\"" << value << '"';
    out << '>';
    if (frames.size() > 1) {
        for (std::size_t g = 0; g < first.geometry.size(); ++g) {
            std::string values;
            bool moves = false;
            for (std::size_t f = 0; f < frames.size(); ++f) {
                values += (f ? ";" : "") + frames[f]->geometry[g].second;
                moves = moves || frames[f]->geometry[g].second != first.geometry[g].second;
            }
            if (!moves) continue;
            out << fmt::format(
                "<animate attributeName=\"{}\" dur=\"{:.2f}s\" repeatCount=\"indefinite\" values=\"{}\"/>",
                first.geometry[g].first, duration, values);
        }
    }
    out << escape(first.text) << "</" << first.tag << ">\n";
}

}  // namespace

int runDraw(const Options& options)
{
    const Mechanism m = loadMechanism(options.model);
    const Analysis analysis = analyze(m);
    if (analysis.steps.empty()) throw std::invalid_argument("the motion has no steps");

    // The actuator set to show: the one containing --actuator, or the motion's.
    std::size_t set = 0;
    if (!options.drawActuator.empty()) {
        const ActuatorId wanted = findActuator(m, options.drawActuator, "--actuator");
        bool found = false;
        for (std::size_t s = 0; s < analysis.sets.size() && !found; ++s)
            for (ActuatorId id : analysis.sets[s].actuators)
                if (id == wanted) {
                    set = s;
                    found = true;
                }
        if (!found)
            throw UsageError(fmt::format("--actuator: actuator {} is in no actuator set of the analysis",
                                         echoed(options.drawActuator)));
    }
    // --pair A,B: the sets named A and B (an actuator's name, or n DOF a set's name "m1+cyl");
    // the drawing is A's plan, its joints marked by the pair rule.
    const PairComparison* pair = nullptr;
    if (!options.drawPair.empty()) {
        const auto comma = options.drawPair.find(',');
        const auto setNamed = [&](const std::string& name) {
            for (std::size_t s = 0; s < analysis.sets.size(); ++s)
                if (analysis.sets[s].name == name) return s;
            std::vector<std::string> names;
            for (const ActuatorSet& a : analysis.sets) names.push_back(a.name);
            throw ModelError(SourceLocation{m.sourceFile(), 0, 0}, "--pair",
                             fmt::format("no actuator set named '{}' (the sets: {})", name, joinNames(names)));
        };
        if (comma == std::string::npos || options.drawPair.find(',', comma + 1) != std::string::npos)
            throw ModelError(SourceLocation{m.sourceFile(), 0, 0}, "--pair",
                             fmt::format("expected two actuator sets as A,B, got '{}'", options.drawPair));
        const std::size_t first = setNamed(options.drawPair.substr(0, comma));
        const std::size_t second = setNamed(options.drawPair.substr(comma + 1));
        if (first == second)
            throw ModelError(
                SourceLocation{m.sourceFile(), 0, 0}, "--pair",
                fmt::format("a pair needs two different actuator sets, got '{}' twice", analysis.sets[first].name));
        for (const PairComparison& p : analysis.pairs)
            if ((p.first == first && p.second == second) || (p.first == second && p.second == first)) pair = &p;
        if (!pair)
            throw ModelError(SourceLocation{m.sourceFile(), 0, 0}, "--pair",
                             "a kinematic analysis compares no pair of actuators (set `analysis: static` or "
                             "`kinetostatic`)");
        set = first;
    }
    if (options.step < 0 || static_cast<std::size_t>(options.step) >= analysis.steps.size())
        throw UsageError(
            fmt::format("--step {} is outside the sweep (0 to {})", options.step, analysis.steps.size() - 1));

    // Steps to draw; failed steps reuse the last solved configuration.
    std::vector<std::size_t> frames;
    std::optional<std::size_t> lastOk;
    for (std::size_t k = 0; k < analysis.steps.size(); ++k) {
        if (analysis.steps[k].kinematics.ok()) lastOk = k;
        if (lastOk) frames.push_back(*lastOk);
    }
    const std::size_t shown = static_cast<std::size_t>(options.step);
    // A valid model whose analysis fails is exit 1 (like report and analyze), not bad input.
    if (frames.empty() || !analysis.steps[shown].kinematics.ok()) {
        std::cerr << fmt::format("dyad: {}: step {} did not solve ({}); nothing drawn, choose another --step\n",
                                 m.sourceFile(), shown, describe(analysis.steps[shown].kinematics));
        return 1;
    }

    const bool drawForces = options.forces && !options.animate;
    Painter painter(m, analysis, set, drawForces, pair);
    // The view box: every point over the whole sweep.
    double minX = 1e300, maxX = -1e300, minY = 1e300, maxY = -1e300;
    for (std::size_t k : frames)
        for (std::uint32_t p = 0; p < m.points().size(); ++p) {
            const Vec2 c = painter.where(analysis.steps[k], PointId{p});
            minX = std::min(minX, c.x());
            maxX = std::max(maxX, c.x());
            minY = std::min(minY, c.y());
            maxY = std::max(maxY, c.y());
        }
    const double span = std::max({maxX - minX, maxY - minY, 1e-9});
    View view;
    view.pad = 60;
    view.minX = minX - 0.1 * span;
    view.maxY = maxY + 0.1 * span;
    const double drawWidth = kWidth - kLegendWidth - 2 * view.pad;
    view.scale = std::min(drawWidth / (maxX - minX + 0.2 * span), 560.0 / (maxY - minY + 0.2 * span));
    // Centre the mechanism horizontally in its area when the height limits the scale.
    view.minX -= (drawWidth / view.scale - (maxX - minX + 0.2 * span)) / 2;
    const double drawingHeight = view.top + (maxY - minY + 0.2 * span) * view.scale + view.pad;
    {
        // Each slot spans the pin's travel over the sweep and runs on by a little more than the pin.
        std::vector<AnalysisStep> solved;
        for (std::size_t k : frames) solved.push_back(analysis.steps[k]);
        painter.prepareSlots(solved, 1.2 * kUnit / view.scale);
    }

    // The animation plays the sweep forwards, then backwards unless it closes on itself.
    std::vector<std::size_t> played = frames;
    if (options.animate && frames.size() > 2) {
        double gap = 0.0;
        for (std::uint32_t p = 0; p < m.points().size(); ++p)
            gap = std::max(gap, (painter.where(analysis.steps[frames.front()], PointId{p}) -
                                 painter.where(analysis.steps[frames.back()], PointId{p}))
                                    .norm());
        if (gap > 1e-6 * span)
            for (std::size_t k = frames.size() - 1; k-- > 1;) played.push_back(frames[k]);
    }
    std::vector<AnalysisStep> steps;
    if (options.animate)
        for (std::size_t k : played) steps.push_back(analysis.steps[k]);
    else
        steps.push_back(analysis.steps[shown]);

    // Lay out the labels over every frame drawn.
    const Box area{4, kTop - 12, kWidth - kLegendWidth - 4, drawingHeight + 60};
    std::vector<Obstacles> obstacles;
    for (const AnalysisStep& s : steps) obstacles.push_back(painter.obstacles(s, view));
    const auto pointGroups = painter.pointLabels(steps, view);
    const auto requests = painter.labelRequests(steps, view, pointGroups);
    // With --forces the reaction arrows are obstacles for every label.
    if (drawForces) {
        double ignored = 0.0;
        Obstacles scratch = obstacles[0];
        (void)painter.forces(analysis.steps[shown], view, scratch, area, ignored);
        for (std::size_t k = obstacles[0].strokes.size(); k < scratch.strokes.size(); ++k)
            obstacles[0].strokes.push_back(scratch.strokes[k]);
    }
    const auto placed = placeLabels(requests, obstacles, area);

    std::vector<std::vector<Shape>> scenes;
    for (std::size_t f = 0; f < steps.size(); ++f) {
        std::vector<Px> labels;
        for (const auto& p : placed) labels.push_back(p[f]);
        scenes.push_back(painter.scene(steps[f], view, labels, pointGroups));
    }
    double largestReaction = 0.0;
    const AnalysisStep& step = analysis.steps[shown];
    const std::string forceArrows =
        drawForces ? painter.forces(step, view, obstacles[0], area, largestReaction) : std::string();

    // Legend entries.
    const ActuatorSet& actuatorSet = analysis.sets[set];
    const Plan& plan = analysis.forcePlans[set];
    bool hasPrismatic = false, hasSlot = false, hasMassless = false;
    for (const Joint& j : m.joints()) {
        hasPrismatic = hasPrismatic || j.type == JointType::prismatic;
        hasSlot = hasSlot || j.type == JointType::slot;
    }
    for (std::uint32_t l = 1; l < m.links().size(); ++l) hasMassless = hasMassless || !m.links()[l].mass;
    std::ostringstream legend;
    const double lx = kWidth - kLegendWidth + 10;
    double ly = kTop;
    const auto line = [&](double advance) { ly += advance; };
    const std::string other = pair ? analysis.sets[pair->first == set ? pair->second : pair->first].name : "";
    const auto entry = [&](const std::string& fill, const std::string& first, const std::string& second) {
        legend << fmt::format(
            "<circle cx=\"{:.0f}\" cy=\"{:.0f}\" r=\"7\" fill=\"{}\" stroke=\"#222\" stroke-width=\"2\"/>"
            "<text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"13\" font-family=\"sans-serif\">{}</text>\n<text "
            "x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"13\" font-family=\"sans-serif\">{}</text>\n",
            lx + 8, ly - 4, fill, lx + 24, ly, escape(first), lx + 24, ly + 16, escape(second));
        line(40);
    };
    if (pair) {
        legend << fmt::format(
            "<text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"14\" font-weight=\"bold\" font-family=\"sans-serif\">Joints "
            "for the pair {} ~ {}</text>\n",
            lx, ly, escape(actuatorSet.name), escape(other));
        line(24);
        entry("#d62728", "differ between the two (pair rule:", "conditioning for the pair)");
        entry("white", "invariant for the pair (the same", "reaction under both actuators)");
    }
    else {
        legend << fmt::format(
            "<text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"14\" font-weight=\"bold\" font-family=\"sans-serif\">Joints "
            "for actuator {}</text>\n",
            lx, ly, escape(actuatorSet.name));
        line(24);
        entry("#d62728", "conditioning (reaction may depend", "on the actuator chosen)");
        entry("white", "not conditioned by this actuator", "(invariance is per pair: --pair)");
    }
    std::string symbols = "○ revolute";
    if (hasPrismatic) symbols += ", ▭ prismatic block";
    if (hasSlot) symbols += ", pin in slot";
    legend << fmt::format("<text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"13\" font-family=\"sans-serif\">{}</text>\n", lx,
                          ly, symbols);
    line(30);
    legend << fmt::format(
        "<text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"14\" font-weight=\"bold\" font-family=\"sans-serif\">Assur "
        "groups, solved in order</text>\n",
        lx, ly);
    for (std::size_t g = 0; g < plan.groups.size(); ++g) {
        line(21);
        std::string label = fmt::format("{}. {}", g + 1, groupLabel(m, plan.groups[g]));
        if (label.size() > 40) label = label.substr(0, 38) + "…";
        legend << fmt::format(
            "<rect x=\"{:.0f}\" y=\"{:.0f}\" width=\"14\" height=\"14\" fill=\"{}\"/>"
            "<text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"13\" font-family=\"sans-serif\">{}</text>\n",
            lx, ly - 12, kPalette[g % kPalette.size()], lx + 20, ly, escape(label));
    }
    if (hasMassless) {
        line(21);
        legend << fmt::format(
            "<line x1=\"{:.0f}\" y1=\"{:.0f}\" x2=\"{:.0f}\" y2=\"{:.0f}\" stroke=\"#777\" stroke-width=\"4\" "
            "stroke-dasharray=\"8,4\"/><text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"13\" "
            "font-family=\"sans-serif\">massless link</text>\n",
            lx, ly - 5, lx + 16, ly - 5, lx + 20, ly);
    }
    line(28);
    legend << fmt::format(
        "<text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"14\" font-weight=\"bold\" font-family=\"sans-serif\">Actuators"
        "</text>\n",
        lx, ly);
    line(21);
    legend << fmt::format(
        "<line x1=\"{:.0f}\" y1=\"{:.0f}\" x2=\"{:.0f}\" y2=\"{:.0f}\" stroke=\"{}\" stroke-width=\"3\" "
        "marker-end=\"url(#arrowA)\"/><text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"13\" "
        "font-family=\"sans-serif\">{} (chosen){}</text>\n",
        lx, ly - 5, lx + 16, ly - 5, kActuatorColour, lx + 20, ly, escape(actuatorSet.name),
        drawForces ? ", with its signed effort" : "");
    if (m.actuators().size() > actuatorSet.actuators.size()) {
        line(21);
        legend << fmt::format(
            "<line x1=\"{:.0f}\" y1=\"{:.0f}\" x2=\"{:.0f}\" y2=\"{:.0f}\" stroke=\"{}\" stroke-width=\"3\" "
            "marker-end=\"url(#arrowG)\"/><text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"13\" "
            "font-family=\"sans-serif\">other actuators (not acting)</text>\n",
            lx, ly - 5, lx + 16, ly - 5, kOtherActuatorColour, lx + 20, ly);
    }
    if (drawForces && largestReaction > 0) {
        line(28);
        legend << fmt::format(
            "<line x1=\"{:.0f}\" y1=\"{:.0f}\" x2=\"{:.0f}\" y2=\"{:.0f}\" stroke=\"{}\" stroke-width=\"2.5\" "
            "marker-end=\"url(#arrowR)\"/><text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"13\" "
            "font-family=\"sans-serif\">joint reaction, by 1st link on 2nd</text>\n"
            "<text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"13\" font-family=\"sans-serif\">length ∝ force (longest "
            "{} N)</text>\n",
            lx, ly - 5, lx + 16, ly - 5, kReactionColour, lx + 20, ly, lx + 20, ly + 17, value(largestReaction));
        line(17);
    }
    const double legendBottom = ly + 14;
    const double height = std::ceil(std::max(drawingHeight, legendBottom + 20));

    std::ostringstream svg;
    svg << fmt::format(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
        "width=\"{:.0f}\" height=\"{:.0f}\" viewBox=\"0 0 {:.0f} {:.0f}\">\n",
        kWidth, height, kWidth, height);
    svg << "<defs>";
    for (const auto& [id, colour] :
         {std::pair{"arrowR", kReactionColour}, {"arrowA", kActuatorColour}, {"arrowG", kOtherActuatorColour}})
        svg << fmt::format(
            "<marker id=\"{}\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" markerWidth=\"4\" markerHeight=\"4\" "
            "orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"{}\"/></marker>",
            id, colour);
    svg << "</defs>\n";
    svg << fmt::format("<rect x=\"0\" y=\"0\" width=\"{:.0f}\" height=\"{:.0f}\" fill=\"white\"/>\n", kWidth, height);
    std::string where;
    for (std::size_t d = 0; d < m.motion().drivers.size(); ++d) {
        const Actuator& a = m.actuator(m.motion().drivers[d].actuator);
        where += fmt::format("{}{} = {}", d ? ", " : "", a.name, formatCoordinate(a, step.coordinates[d]));
    }
    std::string range;
    for (std::size_t d = 0; d < m.motion().drivers.size(); ++d) {
        const Driver& driver = m.motion().drivers[d];
        const Actuator& a = m.actuator(driver.actuator);
        range += fmt::format("{}{} from {} to {}", d ? ", " : "", a.name, formatCoordinate(a, driver.from),
                             formatCoordinate(a, driver.to));
    }
    std::string file = m.sourceFile();
    if (const auto slash = file.find_last_of('/'); slash != std::string::npos) file = file.substr(slash + 1);
    svg << fmt::format(
        "<text x=\"20\" y=\"28\" font-size=\"18\" font-weight=\"bold\" font-family=\"sans-serif\">{}</text>\n",
        escape(m.name()));
    svg << fmt::format(
        "<text x=\"20\" y=\"50\" font-size=\"14\" font-family=\"sans-serif\" fill=\"#333\">{} · {}</text>\n",
        escape(file),
        options.animate ? fmt::format("animated sweep of {} steps: {}", analysis.steps.size(), escape(range))
                        : fmt::format("step {} of {}: {}", shown, analysis.steps.size() - 1, escape(where)));
    svg << fmt::format(
        "<text x=\"20\" y=\"70\" font-size=\"14\" font-family=\"sans-serif\" fill=\"#333\">{}{}</text>\n",
        pair ? fmt::format("Assur groups for actuator {}; joints for the pair {} ~ {}", escape(actuatorSet.name),
                           escape(actuatorSet.name), escape(other))
             : fmt::format("Assur groups and joint classes for actuator {}", escape(actuatorSet.name)),
        drawForces ? "; forces at this step" : "");
    std::vector<AnalysisStep> sweep;
    for (std::size_t k : frames) sweep.push_back(analysis.steps[k]);
    svg << painter.ground(view, sweep);

    const double duration = 0.12 * static_cast<double>(scenes.size());
    for (std::size_t e = 0; e < scenes[0].size(); ++e) {
        std::vector<const Shape*> column;
        for (const auto& scene : scenes) column.push_back(&scene[e]);
        writeShape(svg, scenes[0][e], column, duration);
    }
    svg << forceArrows;
    svg << fmt::format(
        "<rect x=\"{:.0f}\" y=\"{:.0f}\" width=\"{:.0f}\" height=\"{:.0f}\" fill=\"#f7f7f7\" fill-opacity=\"0.9\" "
        "stroke=\"#bbb\"/>\n",
        lx - 8, kTop - 22, kLegendWidth - 12, legendBottom - (kTop - 22));
    svg << legend.str();
    svg << "</svg>\n";

    if (options.svgFile == "-") {
        std::cout << svg.str();
    }
    else {
        std::ofstream out(options.svgFile);
        if (!out) throw UsageError(fmt::format("cannot write {}", echoed(options.svgFile)));
        out << svg.str();
    }
    // Like `analyze`: exit 1, with one line on stderr, when some step did not solve or an
    // actuator met a dead point (the picture is written all the same).
    std::size_t failed = 0, dead = 0, between = 0;
    for (const AnalysisStep& s : analysis.steps) {
        if (!s.kinematics.ok()) ++failed;
        for (const ForceStep& f : s.forces)
            if (f.outcome.status == StepStatus::deadPoint) ++dead;
    }
    for (const DeadPoint& d : analysis.deadPoints) between += d.betweenSteps ? 1 : 0;
    if (failed + dead + between > 0) {
        std::cerr << fmt::format(
            "dyad: {}: {} of {} steps did not solve, {} dead-point step(s), {} dead point(s) between steps (drawn "
            "anyway; see dyad report)\n",
            m.sourceFile(), failed, analysis.steps.size(), dead, between);
        return 1;
    }
    return 0;
}

}  // namespace dyad::cli
