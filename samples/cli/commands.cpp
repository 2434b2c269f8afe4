#include "commands.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <map>
#include <numbers>
#include <optional>

#include "dyad/assur/plan.hpp"
#include "dyad/core/load.hpp"
#include "dyad/core/units.hpp"
#include "format.hpp"

namespace dyad::cli {

void registerCommands(CLI::App& app, Options& options)
{
    const auto methodOption = [&](CLI::App* command) {
        command->add_option("--method", options.method, "plan (closed form where possible), numeric, global")
            ->check(CLI::IsMember({"plan", "numeric", "global"}));
    };
    const auto quietOption = [&](CLI::App* command) {
        command->add_flag("-q,--quiet", options.quiet,
                          "no progress bar on standard error (it is shown only on a terminal, for runs over a second)");
    };
    const auto threadsOption = [&](CLI::App* command) {
        command
            ->add_option("--threads", options.threads,
                         "threads for the force solves, run beside the sweep (default 0: every core; 1: none)")
            ->check(CLI::NonNegativeNumber);
    };
    CLI::App* check = app.add_subcommand("check", "load a model and print its summary");
    check->add_option("model", options.model, "model file (YAML or JSON)")->required();
    check->callback([&] { options.command = "check"; });

    CLI::App* report = app.add_subcommand("report", "structure, conditioning per actuator, actuator comparison");
    report->add_option("model", options.model, "model file (YAML or JSON)")->required();
    report->add_option("--json", options.jsonFile, "write the report as JSON to this file ('-' = stdout)");
    methodOption(report);
    quietOption(report);
    threadsOption(report);
    report->callback([&] { options.command = "report"; });

    CLI::App* analyze = app.add_subcommand("analyze", "the sweep: kinematics, efforts and reactions per step");
    analyze->add_option("model", options.model, "model file (YAML or JSON)")->required();
    analyze->add_option("--csv", options.csvFile, "write the steps as CSV to this file ('-' = stdout)");
    analyze->add_option("--json", options.jsonFile, "write the steps as JSON to this file ('-' = stdout)");
    analyze->add_option("--actuator", options.actuators, "only these actuators' forces (repeatable)");
    methodOption(analyze);
    quietOption(analyze);
    threadsOption(analyze);
    analyze->callback([&] { options.command = "analyze"; });

    CLI::App* draw = app.add_subcommand("draw", "draw the mechanism, its groups and joint classes as SVG");
    draw->add_option("model", options.model, "model file (YAML or JSON)")->required();
    draw->add_option("--step", options.step, "the sweep step to draw (default 0)");
    draw->add_option("--svg", options.svgFile, "output SVG file ('-' = stdout)")->required();
    CLI::Option* drawActuator =
        draw->add_option("--actuator", options.drawActuator, "mark conditioning joints for this actuator");
    draw->add_option("--pair", options.drawPair,
                     "mark the joints invariant for this pair of actuators (A,B; the first one's plan is drawn)")
        ->excludes(drawActuator);
    CLI::Option* animate = draw->add_flag("--animate", options.animate, "one SVG animating the whole sweep (SMIL)");
    draw->add_flag("--forces", options.forces, "draw the reaction arrows of the chosen actuator (not with --animate)")
        ->excludes(animate);
    draw->callback([&] { options.command = "draw"; });
}

int run(const Options& options)
{
    if (options.command == "check") return runCheck(options);
    if (options.command == "report") return runReport(options);
    if (options.command == "analyze") return runAnalyze(options);
    if (options.command == "draw") return runDraw(options);
    throw std::invalid_argument("unknown command '" + options.command + "'");
}

namespace {

constexpr double kDegree = 180.0 / std::numbers::pi;

/// A value in the unit the file wrote it in (bare numbers: the SI unit).
std::string inFileUnit(double value, const std::string& unit, Quantity quantity)
{
    if (unit.empty()) return fmt::format("{:g} {}", value, siUnit(quantity));
    return fmt::format("{:g} {}", value / unitInSI(unit, quantity).value_or(1.0), unit);
}

std::string metres(double length) { return fmt::format("{:.6g} m", length); }

/// "length 0.3606 m (O–P)", or the sides of a plate in file order.
std::string linkGeometry(const Mechanism& m, const Link& link)
{
    const auto& points = link.points;
    if (points.empty()) return "no points";
    if (points.size() == 1) return fmt::format("1 point ({})", m.point(points[0]).name);
    const auto side = [&](std::size_t a, std::size_t b) {
        return fmt::format("{}–{} {}", m.point(points[a]).name, m.point(points[b]).name,
                           metres((m.point(points[b]).position - m.point(points[a]).position).norm()));
    };
    if (points.size() == 2) return "length " + side(0, 1);
    constexpr std::size_t kListedSides = 8;
    std::string text = fmt::format("{} points, sides", points.size());
    for (std::size_t k = 0; k < points.size() && k < kListedSides; ++k)
        text += (k == 0 ? " " : ", ") + side(k, (k + 1) % points.size());
    if (points.size() > kListedSides) text += fmt::format(" and {} more", points.size() - kListedSides);
    return text;
}

/// A loop of four links joined by four revolute joints: links[k] and links[k+1] meet at joints[k].
struct FourBarLoop {
    std::array<LinkId, 4> links;
    std::array<JointId, 4> joints;
};

/// The loops of four links and four revolute joints, at most `limit` of them. Each 4-cycle of
/// the graph of links (edges: revolute joints) is found once from its vertex of highest rank
/// (degree order), going only to lower ranks: O(edges × arboricity) (Chiba and Nishizeki 1985).
std::vector<FourBarLoop> fourBarLoops(const Mechanism& m, std::size_t limit)
{
    const std::size_t n = m.links().size();
    std::map<std::pair<std::uint32_t, std::uint32_t>, JointId> edge;  // one revolute joint per pair of links
    std::vector<std::vector<std::uint32_t>> neighbours(n);
    for (std::uint32_t j = 0; j < m.joints().size(); ++j) {
        const Joint& joint = m.joints()[j];
        if (joint.type != JointType::revolute) continue;
        auto [a, b] = std::pair{joint.links[0].index(), joint.links[1].index()};
        if (a == b) continue;
        if (a > b) std::swap(a, b);
        if (edge.emplace(std::pair{a, b}, JointId{j}).second) {
            neighbours[a].push_back(b);
            neighbours[b].push_back(a);
        }
    }
    const auto jointOf = [&](std::uint32_t a, std::uint32_t b) { return edge.at({std::min(a, b), std::max(a, b)}); };
    std::vector<std::uint32_t> rank(n);
    {
        std::vector<std::uint32_t> order(n);
        for (std::uint32_t v = 0; v < n; ++v) order[v] = v;
        std::stable_sort(order.begin(), order.end(),
                         [&](std::uint32_t a, std::uint32_t b) { return neighbours[a].size() < neighbours[b].size(); });
        for (std::uint32_t k = 0; k < n; ++k) rank[order[k]] = k;
    }
    std::vector<FourBarLoop> loops;
    std::vector<std::vector<std::uint32_t>> via(n);  // via[w]: the u of paths v–u–w
    std::vector<std::uint32_t> touched;
    for (std::uint32_t v = 0; v < n && loops.size() < limit; ++v) {
        for (std::uint32_t u : neighbours[v]) {
            if (rank[u] >= rank[v]) continue;
            for (std::uint32_t w : neighbours[u]) {
                if (w == v || rank[w] >= rank[v]) continue;
                if (via[w].empty()) touched.push_back(w);
                via[w].push_back(u);
            }
        }
        for (std::uint32_t w : touched) {
            for (std::size_t i = 0; i < via[w].size() && loops.size() < limit; ++i)
                for (std::size_t k = i + 1; k < via[w].size() && loops.size() < limit; ++k) {
                    const std::uint32_t a = via[w][i], b = via[w][k];
                    FourBarLoop loop{{LinkId{v}, LinkId{a}, LinkId{w}, LinkId{b}},
                                     {jointOf(v, a), jointOf(a, w), jointOf(w, b), jointOf(b, v)}};
                    // The first link in file order (ground if it is in the loop) first, then
                    // around the loop towards the joint that comes first in file order.
                    const auto shift = std::min_element(loop.links.begin(), loop.links.end()) - loop.links.begin();
                    std::rotate(loop.links.begin(), loop.links.begin() + shift, loop.links.end());
                    std::rotate(loop.joints.begin(), loop.joints.begin() + shift, loop.joints.end());
                    if (loop.joints[3] < loop.joints[0]) {
                        std::swap(loop.links[1], loop.links[3]);
                        loop.joints = {loop.joints[3], loop.joints[2], loop.joints[1], loop.joints[0]};
                    }
                    loops.push_back(loop);
                }
            via[w].clear();
        }
        touched.clear();
    }
    return loops;
}

/// The Grashof type of a four-bar loop (Grashof's rule: with s the shortest link, l the
/// longest and p, q the others, some link turns fully iff s + l ≤ p + q; Norton, Design of
/// Machinery, §2.12), relative to ground when ground is in the loop.
std::string grashof(const Mechanism& m, const FourBarLoop& loop)
{
    std::array<double, 4> length{};
    for (int k = 0; k < 4; ++k)  // links[k] runs from joints[k-1] to joints[k]
        length[k] =
            (m.point(m.joint(loop.joints[k]).at).position - m.point(m.joint(loop.joints[(k + 3) % 4]).at).position)
                .norm();
    std::string names, joints, lengths;
    for (int k = 0; k < 4; ++k) {
        names += (k == 0 ? "" : ", ") + m.link(loop.links[k]).name;
        joints += (k == 0 ? "" : ", ") + m.joint(loop.joints[k]).name;
    }
    if (std::any_of(length.begin(), length.end(), [](double l) { return !(l > 0.0); }))
        return fmt::format("{} (joints {}): two joints of a link coincide, no Grashof type", names, joints);
    const int s = static_cast<int>(std::min_element(length.begin(), length.end()) - length.begin());
    const int l = static_cast<int>(std::max_element(length.begin(), length.end()) - length.begin());
    double others = 0.0;
    for (int k = 0; k < 4; ++k)
        if (k != s && k != l) others += length[k];
    if (s == l) others = 2.0 * length[s];  // all four equal
    const double sum = length[s] + length[l];
    const double tolerance = 1e-9 * (sum + others);
    const std::string rule = fmt::format("s + l = {:.6g} {} p + q = {:.6g}", sum,
                                         std::abs(sum - others) <= tolerance ? "="
                                         : sum < others                      ? "<"
                                                                             : ">",
                                         others);
    const std::string shortest = m.link(loop.links[s]).name;
    std::string type;
    if (std::abs(sum - others) <= tolerance)
        type = "change point: the loop can fold flat, where its motion may switch branch";
    else if (sum > others)
        type = "double-rocker (non-Grashof, triple-rocker): no link turns fully";
    else if (loop.links[0] != kGround)
        type = fmt::format("Grashof: '{}' (the shortest) turns fully relative to its neighbours", shortest);
    else if (s == 0)
        type = "double-crank (drag link): both links on ground turn fully";
    else if (s == 2)
        type = fmt::format("double-rocker (Grashof): the coupler '{}' turns fully, the links on ground rock", shortest);
    else
        type = fmt::format("crank-rocker: '{}' turns fully, '{}' rocks", shortest, m.link(loop.links[4 - s]).name);
    return fmt::format("{} (joints {}): {} ({})", names, joints, type, rule);
}

}  // namespace

int runCheck(const Options& options)
{
    const Mechanism m = loadMechanism(options.model);
    std::cout << fmt::format("{}\n  file: {}\n", m.name(), options.model);
    std::string constructed;
    for (const Point& p : m.points())
        if (p.constructed)
            constructed += fmt::format("{}{} = ({:.7g}, {:.7g}) m", constructed.empty() ? "" : ", ", p.name,
                                       p.position.x(), p.position.y());
    std::cout << fmt::format("  points: {}{}\n", m.points().size(),
                             constructed.empty() ? "" : fmt::format(" (constructed: {})", constructed));
    std::cout << fmt::format("  links: {} moving + ground\n", m.movingLinkCount());
    for (const Link& l : m.links()) {
        if (l.name == "ground" && l.points.empty()) continue;
        std::string mass = l.name == "ground" ? "" : ", massless";
        if (l.mass)
            mass = fmt::format(", m = {:g} kg, I = {:g} kg·m², G = ({:g}, {:g})", l.mass->mass, l.mass->inertia,
                               l.mass->com.x(), l.mass->com.y());
        std::cout << fmt::format("    {:<12} {}{}\n", l.name, linkGeometry(m, l), mass);
    }
    std::cout << fmt::format("  joints: {}\n", m.joints().size());
    for (const Joint& j : m.joints()) {
        const std::string axis =
            j.type == JointType::revolute
                ? std::string()
                : fmt::format(", axis {:.6g}° (fixed in {})", std::atan2(j.axis.y(), j.axis.x()) * kDegree,
                              m.link(j.links[0]).name);
        std::cout << fmt::format("    {:<12} {} [{}, {}] at {}{}\n", j.name, toString(j.type), m.link(j.links[0]).name,
                                 m.link(j.links[1]).name, m.point(j.at).name, axis);
    }
    constexpr std::size_t kListedLoops = 20;
    const std::vector<FourBarLoop> loops = fourBarLoops(m, kListedLoops + 1);
    if (!loops.empty()) {
        std::cout << "  four-bar loops (Grashof):\n";
        for (std::size_t k = 0; k < loops.size() && k < kListedLoops; ++k)
            std::cout << fmt::format("    {}\n", grashof(m, loops[k]));
        if (loops.size() > kListedLoops) std::cout << "    (more not listed)\n";
    }
    std::cout << fmt::format("  actuators: {}\n", m.actuators().size());
    for (const Actuator& a : m.actuators()) std::cout << fmt::format("    {:<12} {}\n", a.name, toString(a.type));
    std::cout << fmt::format("  loads: {}\n", m.loads().size());
    const int dof = m.mobility();
    std::cout << fmt::format("  DOF (Grübler): {}\n", dof);
    const auto drivers = static_cast<int>(m.motion().drivers.size());
    for (const Driver& d : m.motion().drivers) {
        const Actuator& a = m.actuator(d.actuator);
        const bool angular = a.type == ActuatorType::angle || a.type == ActuatorType::orientation;
        const Quantity coordinate = angular ? Quantity::angle : Quantity::length;
        std::cout << fmt::format(
            "  motion: {} from {} to {} in {} steps, speed {}, acceleration {}\n", a.name,
            inFileUnit(d.from, d.fromUnit, coordinate), inFileUnit(d.to, d.toUnit, coordinate), m.motion().steps,
            inFileUnit(d.speed, d.speedUnit, angular ? Quantity::angularSpeed : Quantity::linearSpeed),
            inFileUnit(d.acceleration, d.accelerationUnit,
                       angular ? Quantity::angularAcceleration : Quantity::linearAcceleration));
    }
    std::cout << fmt::format("  analysis: {}\n", toString(m.analysis()));
    // The count that decides is the decomposition's (pebble game + rank check): it names
    // the element at fault; Grübler is only the generic estimate printed above.
    std::vector<ActuatorId> motion;
    for (const Driver& d : m.motion().drivers) motion.push_back(d.actuator);
    const Plan plan = decompose(m, motion);
    std::cout << fmt::format("  structure: {} group(s) for the motion's actuator(s)\n", plan.groups.size());
    if (motion.size() == 1)
        for (std::uint32_t a = 0; a < m.actuators().size(); ++a) {
            if (ActuatorId{a} == motion[0]) continue;
            const ActuatorId alternative[] = {ActuatorId{a}};
            const Plan other = decompose(m, alternative);
            std::cout << fmt::format("  actuator {}: {} group(s)\n", m.actuators()[a].name, other.groups.size());
        }
    if (dof != drivers)
        std::cout << fmt::format(
            "  note: Grübler counts {} DOF for {} prescribed coordinate(s); the decomposition "
            "accepts the model (special geometry)\n",
            dof, drivers);
    return 0;
}

}  // namespace dyad::cli
