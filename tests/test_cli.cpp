// The dyad tool's own messages: --version, exit codes (2 bad input, 3 internal error),
// unknown --actuator, --animate with --forces, the same `--json FILE` for report and
// analyze with the loader's warnings, and what `check` prints (link lengths, joint axes in
// degrees, Grashof types, constructed points, the motion in the file's units).
#include <doctest/doctest.h>

#ifdef DYAD_TOOL
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fmt/format.h>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>

#include "dyad/core/errors.hpp"
#include "format.hpp"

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
#endif
