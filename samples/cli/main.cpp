// dyad — the command-line tool: check, report, analyze, draw a mechanism model.
// Exit codes: 0 ok; 1 the analysis found problems (unassemblable steps, dead points);
// 2 bad input (the message names file, line, element; or the option at fault); 3 an
// internal error (misuse of the library by the tool: a bug).
#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <iostream>

#include "commands.hpp"
#include "format.hpp"

int main(int argc, char** argv)
{
    CLI::App app{"dyad: Assur-group analysis of planar mechanisms (actuators and constraint forces)"};
    app.require_subcommand(1);
    app.set_version_flag("--version", std::string("dyad ") + DYAD_VERSION);
    int verbosity = 0;
    app.add_flag("-v,--verbose", verbosity, "more log output (-v info, -vv debug, -vvv trace)");

    dyad::cli::Options options;
    dyad::cli::registerCommands(app, options);

    try {
        app.parse(argc, argv);
    }
    catch (const CLI::ParseError& error) {
        const int code = app.exit(error);
        return code == 0 ? 0 : 2;
    }

    auto log = spdlog::stderr_color_mt("dyad");
    log->set_pattern("dyad: %l: %v");
    log->set_level(verbosity >= 3   ? spdlog::level::trace
                   : verbosity == 2 ? spdlog::level::debug
                   : verbosity == 1 ? spdlog::level::info
                                    : spdlog::level::warn);

    try {
        return dyad::cli::run(options);
    }
    catch (const std::exception& error) {
        return dyad::cli::reportFailure(error, std::cerr);
    }
}
