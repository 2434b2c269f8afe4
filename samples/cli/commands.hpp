// The dyad tool's subcommands.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace dyad::cli {

struct Options {
    std::string command;  ///< check | report | analyze | draw
    std::string model;
    std::string csvFile;   ///< analyze --csv
    std::string jsonFile;  ///< report --json, analyze --json ('-' = stdout)
    std::string method = "plan";
    std::vector<std::string> actuators;  ///< analyze --actuator (default: all)
    int step = 0;                        ///< draw --step
    std::string svgFile;                 ///< draw --svg
    std::string drawActuator;            ///< draw --actuator
    std::string drawPair;                ///< draw --pair A,B (two actuator sets)
    bool animate = false;                ///< draw --animate
    bool forces = false;                 ///< draw --forces
    bool quiet = false;                  ///< report/analyze --quiet: no progress bar
    unsigned threads = 0;                ///< report/analyze --threads (0: every core)
};

void registerCommands(CLI::App& app, Options& options);
int run(const Options& options);

int runCheck(const Options& options);
int runReport(const Options& options);
int runAnalyze(const Options& options);
int runDraw(const Options& options);

}  // namespace dyad::cli
