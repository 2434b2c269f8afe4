// `dyad draw MODEL [--step K] [--actuator A] --svg F [--animate] [--forces]`: an SVG picture
// of the mechanism at one step of its sweep (or all of them, animated with SMIL):
// links as bars or plates coloured by the Assur group of the chosen actuator's plan, joint
// symbols (revolute circle, prismatic slider block on its line, slot outline with its pin),
// ground hatching, conditioning joints filled red and non-conditioning ones hollow.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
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
const std::vector<std::string> kPalette = {"#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e",
                                           "#8c564b", "#17becf", "#e377c2", "#bcbd22"};

std::string escape(const std::string& text)
{
    std::string out;
    for (char c : text) {
        switch (c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            case '\'':
                out += "&apos;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

/// One SVG element; `geometry` holds the attributes that move with the mechanism.
struct Shape {
    std::string tag;
    std::string style;  ///< constant attributes, written as is
    std::vector<std::pair<std::string, std::string>> geometry;
    std::string text;
};

/// Maps model coordinates (y up) to picture coordinates (y down).
struct View {
    double minX = 0, maxY = 0, scale = 1, pad = 40;
    double height = 400;
    [[nodiscard]] double x(double mx) const { return pad + (mx - minX) * scale; }
    [[nodiscard]] double y(double my) const { return pad + (maxY - my) * scale; }
    [[nodiscard]] std::string at(const Vec2& p) const { return fmt::format("{:.2f},{:.2f}", x(p.x()), y(p.y())); }
};

std::string num(double v)
{
    return fmt::format("{:.2f}", v);
}

class Painter {
public:
    Painter(const Mechanism& m, const Analysis& a, std::size_t set) : m_(m), a_(a), set_(set)
    {
        const ConditioningSet& c = a.conditioning[set];
        conditioning_.assign(m.joints().size(), false);
        for (JointId j : c.conditioning) conditioning_[j.index()] = true;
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

    /// The moving part of the picture at one step, always the same shapes in the same order.
    [[nodiscard]] std::vector<Shape> scene(const AnalysisStep& s, const View& v) const
    {
        std::vector<Shape> shapes;
        const double unit = 0.018 * (kWidth - kLegendWidth);  // symbol size in px
        // Links: bars and plates.
        for (std::uint32_t l = 1; l < m_.links().size(); ++l) {
            const Link& link = m_.links()[l];
            const std::string colour = colourOf(LinkId{l});
            std::vector<Vec2> corners;
            for (PointId p : link.points) corners.push_back(on(s, LinkId{l}, p));
            std::string points;
            for (const Vec2& c : corners) points += v.at(c) + " ";
            if (corners.size() == 1) {
                const Vec2 c = corners[0];
                std::string box;
                for (auto [dx, dy] : {std::pair{-1.3, -0.9}, {1.3, -0.9}, {1.3, 0.9}, {-1.3, 0.9}})
                    box += fmt::format("{:.2f},{:.2f} ", v.x(c.x()) + dx * unit, v.y(c.y()) + dy * unit);
                shapes.push_back(
                    {"polygon",
                     fmt::format("fill=\"{}\" fill-opacity=\"0.35\" stroke=\"{}\" stroke-width=\"2\"", colour, colour),
                     {{"points", box}},
                     ""});
            }
            else if (corners.size() == 2 || collinear(corners)) {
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
                shapes.push_back({"polygon",
                                  fmt::format("fill=\"{}\" fill-opacity=\"0.3\" stroke=\"{}\" stroke-width=\"{:.1f}\" "
                                              "stroke-linejoin=\"round\"",
                                              colour, colour, 0.35 * unit),
                                  {{"points", points}},
                                  ""});
            }
        }
        // Distance actuators: a dashed line between their two end points.
        for (const Actuator& act : m_.actuators()) {
            if (act.type != ActuatorType::distance) continue;
            const Vec2 a = on(s, act.links[0], act.points[0]), b = on(s, act.links[1], act.points[1]);
            shapes.push_back(
                {"line",
                 "stroke=\"#e6550d\" stroke-width=\"3\" stroke-dasharray=\"8,4\" stroke-opacity=\"0.8\"",
                 {{"x1", num(v.x(a.x()))}, {"y1", num(v.y(a.y()))}, {"x2", num(v.x(b.x()))}, {"y2", num(v.y(b.y()))}},
                 ""});
            const Vec2 mid = 0.5 * (a + b);
            shapes.push_back({"text",
                              "font-size=\"13\" font-style=\"italic\" font-family=\"sans-serif\" fill=\"#e6550d\"",
                              {{"x", num(v.x(mid.x()) + 6)}, {"y", num(v.y(mid.y()) + 14)}},
                              act.name});
        }
        // Joints.
        for (std::uint32_t j = 0; j < m_.joints().size(); ++j) {
            const Joint& joint = m_.joints()[j];
            const Vec2 c = on(s, joint.links[1], joint.at);
            const bool conditioning = conditioning_[j];
            const std::string fill = conditioning ? "#d62728" : "white";
            if (joint.type != JointType::revolute) {
                const double phi = angleOf(s, joint.links[0]);
                const Vec2 axis(std::cos(phi) * joint.axis.x() - std::sin(phi) * joint.axis.y(),
                                std::sin(phi) * joint.axis.x() + std::cos(phi) * joint.axis.y());
                const Vec2 n(-axis.y(), axis.x());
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
                    shapes.push_back({"polygon",
                                      fmt::format("fill=\"{}\" stroke=\"#222\" stroke-width=\"2\"", fill),
                                      {{"points", rect(1.6 * unit, 0.9 * unit)}},
                                      ""});
                }
                else {
                    shapes.push_back({"polygon",
                                      "fill=\"none\" stroke=\"#222\" stroke-width=\"2\"",
                                      {{"points", rect(3.5 * unit, 0.7 * unit)}},
                                      ""});
                    shapes.push_back(
                        {"circle",
                         fmt::format("r=\"{:.1f}\" fill=\"{}\" stroke=\"#222\" stroke-width=\"2\"", 0.55 * unit, fill),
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
        // Point names.
        for (std::uint32_t p = 0; p < m_.points().size(); ++p) {
            const Vec2 c = where(s, PointId{p});
            shapes.push_back({"text",
                              "font-size=\"15\" font-family=\"sans-serif\" fill=\"#111\"",
                              {{"x", num(v.x(c.x()) + 0.8 * unit)}, {"y", num(v.y(c.y()) - 0.8 * unit)}},
                              m_.points()[p].name});
        }
        // Group kinds at the centroid of their links' points.
        const Plan& plan = a_.forcePlans[set_];
        for (std::size_t g = 0; g < plan.groups.size(); ++g) {
            Vec2 sum = Vec2::Zero();
            int count = 0;
            for (LinkId l : plan.groups[g].links)
                for (PointId p : m_.link(l).points) {
                    sum += on(s, l, p);
                    ++count;
                }
            if (count == 0) continue;
            const Vec2 c = sum / count;
            shapes.push_back(
                {"text",
                 fmt::format("font-size=\"16\" font-weight=\"bold\" font-family=\"sans-serif\" fill=\"{}\" "
                             "text-anchor=\"middle\" stroke=\"white\" stroke-width=\"4\" paint-order=\"stroke\"",
                             kPalette[g % kPalette.size()]),
                 {{"x", num(v.x(c.x()))}, {"y", num(v.y(c.y()) + 1.8 * unit)}},
                 std::string(toString(plan.groups[g].kind))});
        }
        return shapes;
    }

    /// Ground symbols (triangle and hatching) under every ground point a joint stands on.
    [[nodiscard]] std::string ground(const View& v) const
    {
        std::string out;
        const double u = 0.018 * (kWidth - kLegendWidth);
        std::vector<bool> done(m_.points().size(), false);
        for (const Joint& joint : m_.joints()) {
            if (joint.links[0].index() != 0 && joint.links[1].index() != 0) continue;
            PointId p = joint.at;
            if (joint.type != JointType::revolute) continue;  // guides get a line, drawn in the scene
            if (done[p.index()]) continue;
            done[p.index()] = true;
            const double x = v.x(m_.point(p).position.x()), y = v.y(m_.point(p).position.y());
            out += fmt::format(
                "<polygon points=\"{:.2f},{:.2f} {:.2f},{:.2f} {:.2f},{:.2f}\" fill=\"#ddd\" stroke=\"#444\" "
                "stroke-width=\"1.5\"/>\n",
                x, y, x - 1.2 * u, y + 1.8 * u, x + 1.2 * u, y + 1.8 * u);
            out += fmt::format(
                "<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"#444\" stroke-width=\"2\"/>\n",
                x - 1.8 * u, y + 1.8 * u, x + 1.8 * u, y + 1.8 * u);
            for (int k = 0; k < 6; ++k) {
                const double hx = x - 1.8 * u + k * 0.72 * u;
                out += fmt::format(
                    "<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"#444\" "
                    "stroke-width=\"1.2\"/>\n",
                    hx, y + 1.8 * u, hx - 0.6 * u, y + 2.5 * u);
            }
        }
        // Fixed guides (slot or prismatic in ground): hatch along a short line.
        for (const Joint& joint : m_.joints()) {
            if (joint.type == JointType::revolute || joint.links[0].index() != 0) continue;
            const Vec2 c = m_.point(joint.at).position;
            const Vec2 n(-joint.axis.y(), joint.axis.x());
            for (int k = -4; k <= 4; ++k) {
                const Vec2 base = c + (k * 0.7 * u / v.scale) * joint.axis - (1.2 * u / v.scale) * n;
                const Vec2 tip = base - (0.6 * u / v.scale) * (joint.axis + n);
                out += fmt::format(
                    "<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"#444\" "
                    "stroke-width=\"1.2\"/>\n",
                    v.x(base.x()), v.y(base.y()), v.x(tip.x()), v.y(tip.y()));
            }
        }
        return out;
    }

    /// Reaction arrows (force exerted by the joint's first link on its second).
    [[nodiscard]] std::string forces(const AnalysisStep& s, const View& v) const
    {
        if (s.forces.size() <= set_ || !s.forces[set_].outcome.ok()) return "";
        const auto& reactions = s.forces[set_].reactions;
        double largest = 0.0;
        for (const JointReaction& r : reactions) largest = std::max(largest, r.force.norm());
        if (!(largest > 0.0)) return "";
        const double length = 0.12 * (kWidth - kLegendWidth);
        std::string out;
        for (std::uint32_t j = 0; j < m_.joints().size(); ++j) {
            const JointReaction& r = reactions[j];
            const double magnitude = r.force.norm();
            if (!(magnitude > 1e-9 * largest) || !std::isfinite(magnitude)) continue;
            const Joint& joint = m_.joints()[j];
            const Vec2 c = on(s, joint.links[1], joint.at);
            const double x0 = v.x(c.x()), y0 = v.y(c.y());
            const double k = length * magnitude / largest;
            const double dx = r.force.x() / magnitude, dy = -r.force.y() / magnitude;
            const double x1 = x0 + k * dx, y1 = y0 + k * dy;
            out += fmt::format(
                "<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"#e6550d\" stroke-width=\"2.5\" "
                "marker-end=\"url(#arrow)\"/>\n",
                x0, y0, x1, y1);
            out += fmt::format(
                "<text x=\"{:.2f}\" y=\"{:.2f}\" font-size=\"13\" font-family=\"sans-serif\" fill=\"#e6550d\">{:.3g} "
                "N</text>\n",
                x1 + 4, y1 - 4, magnitude);
        }
        return out;
    }

private:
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
    std::vector<bool> conditioning_;
};

void writeShape(std::ostream& out, const Shape& first, const std::vector<const Shape*>& frames, double duration)
{
    out << '<' << first.tag << ' ' << first.style;
    for (const auto& [name, value] : first.geometry) out << ' ' << name << "=\"" << value << '"';
    out << '>';
    if (frames.size() > 1) {
        for (std::size_t g = 0; g < first.geometry.size(); ++g) {
            std::string values;
            for (std::size_t f = 0; f < frames.size(); ++f) values += (f ? ";" : "") + frames[f]->geometry[g].second;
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
        ActuatorId wanted;
        try {
            wanted = m.actuatorId(options.drawActuator);
        }
        catch (const std::out_of_range&) {
            throw ModelError(SourceLocation{m.sourceFile(), 0, 0}, "--actuator",
                             fmt::format("no actuator named '{}' in the model", options.drawActuator));
        }
        bool found = false;
        for (std::size_t s = 0; s < analysis.sets.size() && !found; ++s)
            for (ActuatorId id : analysis.sets[s].actuators)
                if (id == wanted) {
                    set = s;
                    found = true;
                }
        if (!found)
            throw ModelError(SourceLocation{m.sourceFile(), 0, 0}, "--actuator",
                             fmt::format("actuator '{}' is in no actuator set of the analysis", options.drawActuator));
    }
    if (options.step < 0 || static_cast<std::size_t>(options.step) >= analysis.steps.size())
        throw std::out_of_range(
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

    Painter painter(m, analysis, set);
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
    view.minX = minX - 0.08 * span;
    view.maxY = maxY + 0.08 * span;
    const double drawWidth = kWidth - kLegendWidth - 2 * view.pad;
    view.scale = drawWidth / (maxX - minX + 0.16 * span);
    view.height = (maxY - minY + 0.16 * span) * view.scale + 2 * view.pad + 40;
    const double height = std::max(view.height, 340.0);

    std::ostringstream svg;
    svg << fmt::format(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
        "width=\"{:.0f}\" height=\"{:.0f}\" viewBox=\"0 0 {:.0f} {:.0f}\">\n",
        kWidth, height, kWidth, height);
    svg << "<defs><marker id=\"arrow\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" markerWidth=\"4\" "
           "markerHeight=\"4\" "
           "orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"#e6550d\"/></marker></defs>\n";
    svg << fmt::format("<rect x=\"0\" y=\"0\" width=\"{:.0f}\" height=\"{:.0f}\" fill=\"white\"/>\n", kWidth, height);
    const ActuatorSet& actuatorSet = analysis.sets[set];
    const AnalysisStep& step = analysis.steps[shown];
    std::string where;
    for (std::size_t d = 0; d < m.motion().drivers.size(); ++d) {
        const Actuator& a = m.actuator(m.motion().drivers[d].actuator);
        where += fmt::format("{}{} = {}", d ? ", " : "", a.name, formatCoordinate(a, step.coordinates.at(d)));
    }
    svg << fmt::format(
        "<text x=\"20\" y=\"28\" font-size=\"18\" font-weight=\"bold\" font-family=\"sans-serif\">{}</text>\n",
        escape(m.name()));
    svg << fmt::format(
        "<text x=\"20\" y=\"50\" font-size=\"14\" font-family=\"sans-serif\" fill=\"#333\">groups and "
        "joint classes for actuator {}; {}</text>\n",
        escape(actuatorSet.name),
        options.animate ? fmt::format("animated sweep, {} steps", analysis.steps.size())
                        : fmt::format("step {}: {}", shown, escape(where)));
    svg << painter.ground(view);

    std::vector<std::vector<Shape>> scenes;
    if (options.animate)
        for (std::size_t k : frames) scenes.push_back(painter.scene(analysis.steps[k], view));
    else
        scenes.push_back(painter.scene(step, view));
    const double duration = 0.12 * static_cast<double>(scenes.size());
    for (std::size_t e = 0; e < scenes[0].size(); ++e) {
        std::vector<const Shape*> column;
        for (const auto& scene : scenes) column.push_back(&scene[e]);
        writeShape(svg, scenes[0][e], column, duration);
    }
    if (options.forces && !options.animate) svg << painter.forces(step, view);

    // Legend.
    const double lx = kWidth - kLegendWidth + 10;
    double ly = 80;
    svg << fmt::format(
        "<rect x=\"{:.0f}\" y=\"{:.0f}\" width=\"{:.0f}\" height=\"{:.0f}\" fill=\"#f7f7f7\" stroke=\"#bbb\"/>\n",
        lx - 8, ly - 22, kLegendWidth - 12,
        90.0 + 22.0 * static_cast<double>(analysis.forcePlans[set].groups.size()) + (options.forces ? 22.0 : 0.0));
    svg << fmt::format(
        "<circle cx=\"{:.0f}\" cy=\"{:.0f}\" r=\"7\" fill=\"#d62728\" stroke=\"#222\" stroke-width=\"2\"/>"
        "<text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"14\" font-family=\"sans-serif\">conditioning joint</text>\n",
        lx + 8, ly - 4, lx + 24, ly);
    ly += 24;
    svg << fmt::format(
        "<circle cx=\"{:.0f}\" cy=\"{:.0f}\" r=\"7\" fill=\"white\" stroke=\"#222\" stroke-width=\"2\"/>"
        "<text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"14\" font-family=\"sans-serif\">non-conditioning</text>\n",
        lx + 8, ly - 4, lx + 24, ly);
    ly += 28;
    svg << fmt::format(
        "<text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"14\" font-weight=\"bold\" font-family=\"sans-serif\">Assur "
        "groups, in order</text>\n",
        lx, ly);
    const Plan& plan = analysis.forcePlans[set];
    for (std::size_t g = 0; g < plan.groups.size(); ++g) {
        ly += 22;
        svg << fmt::format(
            "<rect x=\"{:.0f}\" y=\"{:.0f}\" width=\"14\" height=\"14\" fill=\"{}\"/>"
            "<text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"13\" font-family=\"sans-serif\">{}. {}</text>\n",
            lx, ly - 12, kPalette[g % kPalette.size()], lx + 20, ly, g + 1, escape(plan.groups[g].label(m)));
    }
    if (options.forces && !options.animate) {
        ly += 22;
        svg << fmt::format(
            "<line x1=\"{:.0f}\" y1=\"{:.0f}\" x2=\"{:.0f}\" y2=\"{:.0f}\" stroke=\"#e6550d\" stroke-width=\"2.5\" "
            "marker-end=\"url(#arrow)\"/>"
            "<text x=\"{:.0f}\" y=\"{:.0f}\" font-size=\"13\" font-family=\"sans-serif\">reaction on 2nd link</text>\n",
            lx, ly - 5, lx + 16, ly - 5, lx + 20, ly);
    }
    svg << "</svg>\n";

    if (options.svgFile == "-") {
        std::cout << svg.str();
    }
    else {
        std::ofstream file(options.svgFile);
        if (!file) throw std::invalid_argument(fmt::format("cannot write '{}'", options.svgFile));
        file << svg.str();
    }
    // Like `analyze`: exit 1, with one line on stderr, when some step did not solve or an
    // actuator met a dead point (the picture is written all the same).
    std::size_t failed = 0, dead = 0;
    for (const AnalysisStep& s : analysis.steps) {
        if (!s.kinematics.ok()) ++failed;
        for (const ForceStep& f : s.forces)
            if (f.outcome.status == StepStatus::deadPoint) ++dead;
    }
    if (failed + dead > 0) {
        std::cerr << fmt::format(
            "dyad: {}: {} of {} steps did not solve, {} dead-point step(s) (drawn anyway; see "
            "dyad report)\n",
            m.sourceFile(), failed, analysis.steps.size(), dead);
        return 1;
    }
    return 0;
}

}  // namespace dyad::cli
