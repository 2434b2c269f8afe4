#include "commands.hpp"

#include <fmt/format.h>

#include <iostream>

#include "dyad/assur/plan.hpp"
#include "dyad/core/load.hpp"

namespace dyad::cli {

void registerCommands(CLI::App& app, Options& options)
{
    const auto methodOption = [&](CLI::App* command) {
        command->add_option("--method", options.method, "plan (closed form where possible), numeric, global")
            ->check(CLI::IsMember({"plan", "numeric", "global"}));
    };
    CLI::App* check = app.add_subcommand("check", "load a model and print its summary");
    check->add_option("model", options.model, "model file (YAML or JSON)")->required();
    check->callback([&] { options.command = "check"; });

    CLI::App* report = app.add_subcommand("report", "structure, conditioning per actuator, actuator comparison");
    report->add_option("model", options.model, "model file (YAML or JSON)")->required();
    report->add_flag("--json", options.json, "write the report as JSON to standard output");
    methodOption(report);
    report->callback([&] { options.command = "report"; });

    CLI::App* analyze = app.add_subcommand("analyze", "the sweep: kinematics, efforts and reactions per step");
    analyze->add_option("model", options.model, "model file (YAML or JSON)")->required();
    analyze->add_option("--csv", options.csvFile, "write the steps as CSV to this file ('-' = stdout)");
    analyze->add_option("--json", options.jsonFile, "write the steps as JSON to this file ('-' = stdout)");
    analyze->add_option("--actuator", options.actuators, "only these actuators' forces (repeatable)");
    methodOption(analyze);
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
    draw->add_flag("--animate", options.animate, "one SVG animating the whole sweep (SMIL)");
    draw->add_flag("--forces", options.forces, "draw the reaction arrows of the chosen actuator (not with --animate)");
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

int runCheck(const Options& options)
{
    const Mechanism m = loadMechanism(options.model);
    std::cout << fmt::format("{}\n  file: {}\n", m.name(), options.model);
    std::cout << fmt::format("  links: {} moving + ground\n", m.movingLinkCount());
    for (const Link& l : m.links().subspan(1)) {
        std::string mass = "massless";
        if (l.mass)
            mass = fmt::format("m = {:g} kg, I = {:g} kg·m², G = ({:g}, {:g})", l.mass->mass, l.mass->inertia,
                               l.mass->com.x(), l.mass->com.y());
        std::cout << fmt::format("    {:<12} {} point(s), {}\n", l.name, l.points.size(), mass);
    }
    std::cout << fmt::format("  joints: {}\n", m.joints().size());
    for (const Joint& j : m.joints())
        std::cout << fmt::format("    {:<12} {} [{}, {}] at {}\n", j.name, toString(j.type), m.link(j.links[0]).name,
                                 m.link(j.links[1]).name, m.point(j.at).name);
    std::cout << fmt::format("  actuators: {}\n", m.actuators().size());
    for (const Actuator& a : m.actuators()) std::cout << fmt::format("    {:<12} {}\n", a.name, toString(a.type));
    std::cout << fmt::format("  loads: {}\n", m.loads().size());
    const int dof = m.mobility();
    std::cout << fmt::format("  DOF (Grübler): {}\n", dof);
    const auto drivers = static_cast<int>(m.motion().drivers.size());
    for (const Driver& d : m.motion().drivers)
        std::cout << fmt::format("  motion: {} from {:g} to {:g} in {} steps, rate {:g}, acceleration {:g}\n",
                                 m.actuator(d.actuator).name, d.from, d.to, m.motion().steps, d.speed, d.acceleration);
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
