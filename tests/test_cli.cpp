// The dyad tool's own messages: --version, exit codes (2 bad input, 3 internal error),
// unknown --actuator, --animate with --forces, the same `--json FILE` for report and
// analyze with the loader's warnings, and what `check` prints (link lengths, joint axes in
// degrees, Grashof types, constructed points, the motion in the file's units), the
// buffered `analyze` writers against the std::ostream reference writers of tests/support
// (the same bytes), and when the progress bar is drawn.
#include <doctest/doctest.h>

#ifdef DYAD_TOOL
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fmt/format.h>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <array>
#include <sstream>
#include <stdexcept>
#include <string>

#include "analysis_output.hpp"
#include "dyad/core/errors.hpp"
#include "dyad/core/load.hpp"
#include "format.hpp"
#include "progress.hpp"
#include "support/cli_reference_writers.hpp"

namespace fs = std::filesystem;

namespace {

struct Run {
    int code = -1;
    std::string out;
    std::string err;
};

std::string readFile(const fs::path& path)
{
    std::ifstream in(path, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

/// Runs the tool with `arguments` (shell words) from the folder `dir`.
Run tool(const std::string& arguments, const fs::path& dir = fs::temp_directory_path())
{
    const fs::path base = fs::temp_directory_path() / ("dyad-cli-" + std::to_string(::getpid()));
    const std::string line = "cd '" + dir.string() + "' && '" + DYAD_TOOL + "' " + arguments + " > '" + base.string() +
                             ".out' 2> '" + base.string() + ".err'";
    const int status = std::system(line.c_str());
    Run run;
    run.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    run.out = readFile(base.string() + ".out");
    run.err = readFile(base.string() + ".err");
    fs::remove(base.string() + ".out");
    fs::remove(base.string() + ".err");
    return run;
}

/// A folder of its own with the model file `name`.
fs::path withModel(const std::string& name, const std::string& text)
{
    const fs::path dir = fs::temp_directory_path() / ("dyad-cli-models-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    std::ofstream(dir / name) << text;
    return dir;
}

const std::string kSamples = DYAD_SAMPLES_DIR;

// A four-bar with a slot, points by construction, units, and three slips.
const std::string kModel = R"(points:
  O: [0, 0]
  R: [1.0, 0]
  P: {from: O, distance: 200 mm, angle: 60 deg}
  Q: {from: [P, R], distances: [1.0, 0.5], side: left}
  B: [50 mm, -0.3]
links:
  ground:  {points: [O, R]}
  crank:   {points: [O, P], mass: 1.0}
  coupler: {points: [P, Q]}
  rocker:  {points: [R, Q]}
  slider:  {points: [B]}
joints:
  O: {type: revolute, links: [ground, crank]}
  P: {type: revolute, links: [crank, coupler]}
  Q: {type: revolute, links: [coupler, rocker]}
  R: {type: revolute, links: [ground, rocker]}
  B: {type: prismatic, links: [ground, slider], axis: 30 deg}
actuators:
  motor: {type: angle, joint: O}
  ram: {type: slide, joint: B}
  push: {type: force, link: crank, at: P, direction: 180}
motion:
  steps: 3
  drivers:
    - {by: motor, from: 60 deg, to: 70 deg, speed: 60 rpm}
    - {by: ram, from: 0, to: 10 mm, speed: 5 mm/s, acceleration: 0.5}
)";

}  // namespace

TEST_CASE("--version prints the version and exits 0")
{
    const Run run = tool("--version");
    CHECK(run.code == 0);
    CHECK(run.out == "dyad 0.1.0\n");
}

TEST_CASE("exit codes: 2 for bad input, 3 for an internal error")
{
    std::ostringstream err;
    CHECK(dyad::cli::reportFailure(dyad::ModelError({"m.yaml", 3, 4}, "points.P", "bad"), err) == 2);
    CHECK(dyad::cli::reportFailure(dyad::cli::UsageError("--step 9 is outside the sweep (0 to 2)"), err) == 2);
    CHECK(dyad::cli::reportFailure(std::out_of_range("no link named 'x'"), err) == 3);
    CHECK(dyad::cli::reportFailure(std::invalid_argument("bad id"), err) == 3);
    CHECK(err.str() ==
          "dyad: error: m.yaml:3:4: points.P: bad\n"
          "dyad: error: --step 9 is outside the sweep (0 to 2)\n"
          "dyad: internal error: no link named 'x'\n"
          "dyad: internal error: bad id\n");
    const Run step = tool("draw '" + kSamples + "/fourbar.yaml' --step 99 --svg /dev/null");
    CHECK(step.code == 2);
    CHECK(step.err == "dyad: error: --step 99 is outside the sweep (0 to 48)\n");
    const Run write = tool("report '" + kSamples + "/fourbar.yaml' --json /nonexistent/dir/r.json");
    CHECK(write.code == 2);
    CHECK(write.err == "dyad: error: cannot write '/nonexistent/dir/r.json'\n");
}

TEST_CASE("an unknown --actuator lists the model's actuators")
{
    const std::string model = "'" + kSamples + "/fourbar.yaml'";
    const Run analyze = tool("analyze " + model + " --actuator motr");
    CHECK(analyze.code == 2);
    CHECK(analyze.err ==
          "dyad: error: --actuator: unknown actuator 'motr' (did you mean 'motor'? the model's actuators are "
          "'motor' and 'cylinder')\n");
    const Run draw = tool("draw " + model + " --actuator piston --svg /dev/null");
    CHECK(draw.code == 2);
    CHECK(draw.err ==
          "dyad: error: --actuator: unknown actuator 'piston' (the model's actuators are 'motor' and "
          "'cylinder')\n");
}

TEST_CASE("draw --animate --forces is rejected, as the help says")
{
    const Run run = tool("draw '" + kSamples + "/fourbar.yaml' --svg /dev/null --animate --forces");
    CHECK(run.code == 2);
    CHECK(run.err == "--animate excludes --forces\nRun with --help for more information.\n");
    CHECK(run.out.empty());
}

TEST_CASE("report --json FILE and analyze --json FILE: the same form, '-' for standard output, with the warnings")
{
    const fs::path dir = withModel("slips.yaml", kModel);
    const std::string warnings =
        "dyad: warning: slips.yaml:6:14: points.B[1]: '-0.3' has no unit beside '50 mm': a bare number is SI, so "
        "this is -0.3 m (write '-0.3 mm' if that is meant)\n"
        "dyad: warning: slips.yaml:22:54: actuators.push.direction: '180' is a bare number, taken as radians: "
        "10313.2°, more than a turn (write '180 deg' for degrees)\n";
    for (const char* command : {"report slips.yaml --json r.json", "analyze slips.yaml --json r.json",
                                "report slips.yaml --json -", "analyze slips.yaml --json -"}) {
        CAPTURE(command);
        fs::remove(dir / "r.json");
        const Run run = tool(command, dir);
        CHECK(run.code == 0);
        CHECK(run.err == warnings);
        const std::string text = std::string(command).ends_with("-") ? run.out : readFile(dir / "r.json");
        nlohmann::json doc;
        REQUIRE_NOTHROW(doc = nlohmann::json::parse(text));
        REQUIRE(doc["warnings"].size() == 2);
        CHECK(doc["warnings"][0] ==
              nlohmann::json{{"where", "slips.yaml:6:14"},
                             {"element", "points.B[1]"},
                             {"message",
                              "'-0.3' has no unit beside '50 mm': a bare number is SI, so this is -0.3 m "
                              "(write '-0.3 mm' if that is meant)"}});
        CHECK(doc["warnings"][1]["where"] == "slips.yaml:22:54");
    }
    const Run clean = tool("report '" + kSamples + "/fourbar.yaml' --json -");
    CHECK(nlohmann::json::parse(clean.out)["warnings"] == nlohmann::json::array());
    fs::remove_all(dir);
}

TEST_CASE("check: link lengths, axes in degrees, Grashof types, constructed points, the motion in the file's units")
{
    const fs::path dir = withModel("slips.yaml", kModel);
    const Run run = tool("check slips.yaml", dir);
    CHECK(run.code == 0);
    CHECK(run.out ==
          "slips\n"
          "  file: slips.yaml\n"
          "  points: 5 (constructed: P = (0.1, 0.1732051) m, Q = (1.04582, 0.4978961) m)\n"
          "  links: 4 moving + ground\n"
          "    ground       length O–R 1 m\n"
          "    crank        length O–P 0.2 m, m = 1 kg, I = 0.00333333 kg·m², G = (0.05, 0.0866025)\n"
          "    coupler      length P–Q 1 m, massless\n"
          "    rocker       length R–Q 0.5 m, massless\n"
          "    slider       1 point (B), massless\n"
          "  joints: 5\n"
          "    O            revolute [ground, crank] at O\n"
          "    P            revolute [crank, coupler] at P\n"
          "    Q            revolute [coupler, rocker] at Q\n"
          "    R            revolute [ground, rocker] at R\n"
          "    B            prismatic [ground, slider] at B, axis 30° (fixed in ground)\n"
          "  four-bar loops (Grashof):\n"
          "    ground, crank, coupler, rocker (joints O, P, Q, R): crank-rocker: 'crank' turns fully, 'rocker' "
          "rocks (s + l = 1.2 < p + q = 1.5)\n"
          "  actuators: 3\n"
          "    motor        angle\n"
          "    ram          slide\n"
          "    push         force\n"
          "  loads: 0\n"
          "  DOF (Grübler): 2\n"
          "  motion: motor from 60 deg to 70 deg in 3 steps, speed 60 rpm, acceleration 0 rad/s^2\n"
          "  motion: ram from 0 m to 10 mm in 3 steps, speed 5 mm/s, acceleration 0.5 m/s^2\n"
          "  analysis: kinetostatic\n"
          "  structure: 3 group(s) for the motion's actuator(s)\n");
    fs::remove_all(dir);
}

TEST_CASE("check: the Grashof types of four-bars relative to ground")
{
    // Link lengths (ground, crank, coupler, rocker) drawn as a loop O–P–Q–R.
    const auto typeOf = [](double ground, double crank, double coupler, double rocker) {
        // P on a circle about O, Q from P and R: a closed drawing of the loop.
        const std::string model = fmt::format(R"(points:
  O: [0, 0]
  R: [{}, 0]
  P: {{from: O, distance: {}, angle: 80 deg}}
  Q: {{from: [P, R], distances: [{}, {}], side: left}}
links:
  ground: {{points: [O, R]}}
  crank: {{points: [O, P]}}
  coupler: {{points: [P, Q]}}
  rocker: {{points: [R, Q]}}
joints:
  O: {{type: revolute, links: [ground, crank]}}
  P: {{type: revolute, links: [crank, coupler]}}
  Q: {{type: revolute, links: [coupler, rocker]}}
  R: {{type: revolute, links: [ground, rocker]}}
actuators:
  motor: {{type: angle, joint: O}}
motion: {{by: motor, from: 80 deg}}
)",
                                              ground, crank, coupler, rocker);
        const fs::path dir = withModel("four.yaml", model);
        const Run run = tool("check four.yaml", dir);
        fs::remove_all(dir);
        const std::size_t at = run.out.find("(joints O, P, Q, R): ");
        REQUIRE_MESSAGE(at != std::string::npos, run.out, run.err);
        return run.out.substr(at + 21, run.out.find('\n', at) - at - 21);
    };
    CHECK(typeOf(1.0, 0.3, 1.0, 0.8) ==
          "crank-rocker: 'crank' turns fully, 'rocker' rocks (s + l = 1.3 < p + q = 1.8)");
    CHECK(typeOf(0.3, 1.0, 1.0, 0.8) ==
          "double-crank (drag link): both links on ground turn fully (s + l = 1.3 < p + q = 1.8)");
    CHECK(typeOf(1.0, 0.8, 0.3, 1.0) ==
          "double-rocker (Grashof): the coupler 'coupler' turns fully, the links on ground rock (s + l = 1.3 < p + q "
          "= 1.8)");
    CHECK(typeOf(1.0, 0.7, 0.9, 0.75) ==
          "double-rocker (non-Grashof, triple-rocker): no link turns fully (s + l = 1.7 > p + q = 1.65)");
    CHECK(typeOf(1.0, 0.5, 1.0, 0.5) ==
          "change point: the loop can fold flat, where its motion may switch branch (s + l = 1.5 = p + q = 1.5)");
}

namespace {

/// The CSV and JSON of `analysis` by the buffered writers and by the reference stream writers.
void checkSameOutput(const dyad::Mechanism& m, const dyad::Analysis& analysis)
{
    std::ostringstream csv, referenceCsv, json, referenceJson;
    dyad::cli::writeCsv(csv, m, analysis);
    dyad::cli::reference::writeCsv(referenceCsv, m, analysis);
    dyad::cli::writeJson(json, m, analysis);
    dyad::cli::reference::writeJson(referenceJson, m, analysis);
    CHECK(csv.str().size() == referenceCsv.str().size());
    CHECK(csv.str() == referenceCsv.str());
    CHECK(json.str().size() == referenceJson.str().size());
    CHECK(json.str() == referenceJson.str());
}

std::vector<fs::path> modelsIn(const fs::path& dir)
{
    std::vector<fs::path> models;
    for (const auto& entry : fs::directory_iterator(dir))
        if (entry.path().extension() == ".yaml") models.push_back(entry.path());
    std::sort(models.begin(), models.end());
    return models;
}

}  // namespace

TEST_CASE("analyze --csv/--json: the buffered writers write the same bytes as the stream writers, for every sample")
{
    std::vector<fs::path> models = modelsIn(kSamples);
    // Steps that cannot be assembled, blocked steps and narrow gaps.
    for (const fs::path& p : modelsIn(fs::path(DYAD_TESTS_DIR) / "reference" / "cases")) models.push_back(p);
    REQUIRE(models.size() > 10);
    for (const fs::path& path : models) {
        CAPTURE(path.string());
        const dyad::Mechanism m = dyad::loadMechanism(path.string());
        for (const dyad::Method method : {dyad::Method::plan, dyad::Method::global}) {
            CAPTURE(static_cast<int>(method));
            dyad::AnalysisOptions options;
            options.method = method;
            checkSameOutput(m, dyad::analyze(m, options));
        }
    }
    // Two DOF with a slide, a prismatic joint and loader warnings (names and escapes in the header).
    const dyad::Mechanism slips = dyad::loadMechanismFromString(kModel, "slips \"quoted\".yaml");
    checkSameOutput(slips, dyad::analyze(slips));
}

TEST_CASE("analyze --csv/--json: the same bytes for any double, over more than one output block")
{
    // The four-bar's sweep with every value replaced by a random double: random bit patterns
    // (NaN, inf, subnormals, huge), whole numbers, short decimals, -0, powers of ten at the
    // switch to exponents; 2 000 steps make several megabyte blocks of JSON.
    std::string text = readFile(kSamples + "/fourbar.yaml");
    const std::size_t at = text.find("steps: 49");
    REQUIRE(at != std::string::npos);
    text.replace(at, 9, "steps: 2000");
    const dyad::Mechanism m = dyad::loadMechanismFromString(text, "fourbar-2000.yaml");
    dyad::Analysis analysis = dyad::analyze(m);
    std::mt19937_64 random(16);
    std::uniform_int_distribution<int> kind(0, 5);
    std::uniform_int_distribution<int> exponent(-30, 30);
    const auto value = [&]() -> double {
        switch (kind(random)) {
        case 0: return std::bit_cast<double>(random());
        case 1: return static_cast<double>(static_cast<std::int64_t>(random() % 2001) - 1000);
        case 2: return static_cast<double>(random() % 100000) / 1000.0;
        case 3: return random() % 2 ? -0.0 : 0.0;
        case 4: return std::pow(10.0, exponent(random)) * (random() % 2 ? 1.0 : -1.0);
        default: return std::uniform_real_distribution<double>(-1e3, 1e3)(random);
        }
    };
    const auto replace = [&](dyad::Vec2& v) { v = dyad::Vec2(value(), value()); };
    for (std::size_t k = 0; k < analysis.steps.size(); ++k) {
        const dyad::BasicAnalysisStep<true> step = analysis.steps.edit(k);
        for (double& c : step.coordinates) c = value();
        for (dyad::BodyState& b : step.bodies) {
            replace(b.r);
            replace(b.v);
            replace(b.a);
            b.setAngle(value());
            b.omega = value();
            b.alpha = value();
        }
        for (const dyad::BasicForceStep<true> f : step.forces) {
            for (auto& e : f.efforts) e = value();
            for (double& r : f.rateRatios) r = value();
            for (auto& c : f.convertedEfforts) c = value();
            if (f.virtualPowerResidual) f.virtualPowerResidual = value();
            for (dyad::JointReaction& r : f.reactions) {
                replace(r.force);
                r.normal = value();
                r.moment = value();
            }
        }
    }
    for (dyad::DeadPoint& d : analysis.deadPoints) {
        d.fraction = value();
        for (double& c : d.coordinates) c = value();
    }
    checkSameOutput(m, analysis);
}

TEST_CASE("formatGeneral12 writes what fmt's {:.12g} writes, for any double")
{
    std::mt19937_64 random(12);
    std::vector<double> values = {0.0,
                                  -0.0,
                                  1.0,
                                  -1.0,
                                  0.5,
                                  1e-4,
                                  9.99999999999e-5,
                                  1e-5,
                                  1e12,
                                  999999999999.0,
                                  999999999999.5,
                                  999999999999.4,
                                  0.1234567890125,
                                  0.1234567890135,
                                  1e308,
                                  5e-324,
                                  2.2250738585072014e-308,
                                  123456789012345678.0};
    for (int e = -310; e <= 308; ++e) {
        const double p = std::pow(10.0, e);
        values.insert(values.end(), {p, std::nextafter(p, 0.0), std::nextafter(p, 2 * p), 9.999999999995 * p,
                                     9.9999999999949 * p, 1.00000000000050 * p});
    }
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    std::uniform_int_distribution<int> exponent(-20, 20);
    for (int k = 0; k < 400000; ++k) {
        values.push_back(std::bit_cast<double>(random()));
        values.push_back(unit(random) * std::pow(10.0, exponent(random)));
        // Ties at the twelfth digit: a 13-digit decimal ending in 5.
        const auto digits = static_cast<double>(random() % 9'000'000'000'000ULL + 1'000'000'000'000ULL);
        values.push_back((std::floor(digits / 10.0) * 10.0 + 5.0) * std::pow(10.0, exponent(random) - 12));
    }
    std::size_t differ = 0;
    for (const double v : values) {
        std::array<char, 32> text{};
        const std::string mine(text.data(), dyad::cli::formatGeneral12(text.data(), v));
        const std::string reference = fmt::format("{:.12g}", v);
        if (mine != reference && ++differ < 10) CHECK_MESSAGE(mine == reference, fmt::format("{:a}", v));
    }
    CHECK(differ == 0);
}

TEST_CASE("the progress bar: only when enabled, from the first second on, at most ten times a second")
{
    using dyad::cli::ProgressBar;
    CHECK(ProgressBar::line("analyze", 5000, 20000) ==
          "dyad: analyze [#######.......................]  25% 5000/20000");
    CHECK(ProgressBar::line("write JSON", 20, 20) == "dyad: write JSON [##############################] 100% 20/20");
    CHECK(ProgressBar::line("analyze", 0, 0) == "dyad: analyze [##############################] 100% 0/0");

    ProgressBar off(false);
    for (const double elapsed : {0.0, 1.5, 10.0}) CHECK(off.update("analyze", 1, 2, elapsed).empty());
    CHECK(off.finish().empty());

    ProgressBar bar(true);
    CHECK(bar.update("analyze", 10, 100, 0.2).empty());  // not before a second
    CHECK(bar.finish().empty());                         // nothing drawn, nothing to clear
    CHECK(bar.update("analyze", 50, 100, 1.0) == "\r" + ProgressBar::line("analyze", 50, 100));
    CHECK(bar.update("analyze", 51, 100, 1.05).empty());  // within a tenth of a second
    CHECK(bar.update("analyze", 60, 100, 1.1) == "\r" + ProgressBar::line("analyze", 60, 100));
    CHECK(bar.update("analyze", 100, 100, 1.12) == "\r" + ProgressBar::line("analyze", 100, 100));  // the end
    // A shorter line overwrites the rest of the longer one.
    const std::string longer = ProgressBar::line("analyze", 100, 100);
    const std::string shorter = ProgressBar::line("w", 1, 9);
    CHECK(bar.update("w", 1, 9, 1.3) == "\r" + shorter + std::string(longer.size() - shorter.size(), ' '));
    CHECK(bar.finish() == "\r" + std::string(shorter.size(), ' ') + "\r");
    CHECK(bar.finish().empty());
}

TEST_CASE("--quiet: in the help of report and analyze; no bar when standard error is not a terminal")
{
    for (const char* command : {"report", "analyze"}) {
        CAPTURE(command);
        const Run help = tool(std::string(command) + " --help");
        CHECK(help.code == 0);
        CHECK(help.out.find("-q,--quiet") != std::string::npos);
    }
    const std::string model = "'" + kSamples + "/fourbar.yaml'";
    const Run quiet = tool("analyze " + model + " --quiet --csv /dev/null");
    CHECK(quiet.code == 0);
    CHECK(quiet.err.empty());
    // Standard error is a file here: never a bar, whatever the run's length.
    const Run redirected = tool("analyze " + model + " --json /dev/null --csv /dev/null");
    CHECK(redirected.code == 0);
    CHECK(redirected.err.find('\r') == std::string::npos);
    CHECK(redirected.err.empty());
}
TEST_CASE("--threads N: in the help of report and analyze; the same bytes on 1 and 2 threads")
{
    for (const char* command : {"report", "analyze"}) {
        CAPTURE(command);
        const Run help = tool(std::string(command) + " --help");
        CHECK(help.code == 0);
        CHECK(help.out.find("--threads") != std::string::npos);
    }
    // The paper's four-bar over a full turn in 2000 steps (several blocks of the force
    // pass), through the cylinder's dead points.
    std::string text = readFile(kSamples + "/fourbar.yaml");
    text.replace(text.find("steps: 49"), 9, "steps: 2000");
    text.replace(text.find("to: 140 deg"), 11, "to: 380 deg");
    const fs::path dir = withModel("turn.yaml", text);
    const Run one = tool("analyze turn.yaml --threads 1 --json - --csv one.csv", dir);
    const Run two = tool("analyze turn.yaml --threads 2 --json - --csv two.csv", dir);
    CHECK(one.code == 1);  // the dead points
    CHECK(two.code == one.code);
    CHECK(one.out.size() > 100000);
    CHECK(two.out == one.out);
    CHECK(two.err == one.err);
    CHECK(readFile(dir / "two.csv") == readFile(dir / "one.csv"));
    const Run reportOne = tool("report turn.yaml --threads 1 --json -", dir);
    const Run reportAll = tool("report turn.yaml --json -", dir);
    CHECK(reportAll.out == reportOne.out);
    CHECK(tool("analyze turn.yaml --threads -1", dir).code == 2);
}
#endif
