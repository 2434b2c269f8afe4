// Numerical honesty: no output of any sample or loadable corpus file contains NaN
// or inf. The library part walks every number the Analysis marks as valid; the tool part
// (when DYAD_TOOL is defined) runs check, report (text and JSON), analyze (CSV and JSON)
// and draw (SVG) and scans their output for the words nan and inf.
#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "dyad/core/load.hpp"
#include "dyad/dynamics/analysis.hpp"
#include "support/model_texts.hpp"

using namespace dyad;
namespace fs = std::filesystem;

namespace {

/// samples/*.yaml and every corpus file that loads (the exit1-* files and any other).
std::vector<fs::path> modelsThatLoad()
{
    std::vector<fs::path> files;
    for (const fs::path& dir : {fs::path(DYAD_SAMPLES_DIR), fs::path(DYAD_TESTS_DIR) / "bad"})
        for (const fs::directory_entry& f : fs::directory_iterator(dir)) {
            const std::string ext = f.path().extension().string();
            if (ext != ".yaml" && ext != ".json") continue;
            try {
                (void)loadMechanism(f.path().string());
                files.push_back(f.path());
            }
            catch (const ModelError&) {
            }
        }
    std::sort(files.begin(), files.end());
    return files;
}

/// Collects what is not finite, with where it stands.
struct Finder {
    std::vector<std::string> found;
    void operator()(double v, const std::string& where)
    {
        if (!std::isfinite(v)) found.push_back(where + " = " + std::to_string(v));
    }
    void operator()(const Vec2& v, const std::string& where)
    {
        (*this)(v.x(), where + ".x");
        (*this)(v.y(), where + ".y");
    }
};

std::vector<std::string> nonFinite(const Analysis& analysis)
{
    Finder check;
    for (std::size_t k = 0; k < analysis.steps.size(); ++k) {
        const AnalysisStep& step = analysis.steps[k];
        const std::string at = "steps[" + std::to_string(k) + "]";
        for (std::size_t d = 0; d < step.coordinates.size(); ++d)
            check(step.coordinates[d], at + ".coordinates[" + std::to_string(d) + "]");
        if (step.kinematics.ok())
            for (std::size_t l = 0; l < step.bodies.size(); ++l) {
                const BodyState& b = step.bodies[l];
                const std::string body = at + ".bodies[" + std::to_string(l) + "]";
                check(b.r, body + ".r");
                check(b.phi, body + ".phi");
                check(b.v, body + ".v");
                check(b.omega, body + ".omega");
                check(b.a, body + ".a");
                check(b.alpha, body + ".alpha");
            }
        else
            check(step.kinematics.measure, at + ".kinematics.measure");
        for (std::size_t s = 0; s < step.forces.size(); ++s) {
            const ForceStep& f = step.forces[s];
            const std::string set = at + ".forces[" + std::to_string(s) + "]";
            check(f.outcome.measure, set + ".outcome.measure");
            for (std::size_t e = 0; e < f.efforts.size(); ++e)
                if (f.efforts[e]) check(*f.efforts[e], set + ".efforts[" + std::to_string(e) + "]");
            if (!step.kinematics.ok()) continue;
            for (std::size_t r = 0; r < f.rateRatios.size(); ++r)
                check(f.rateRatios[r], set + ".rateRatios[" + std::to_string(r) + "]");
            if (f.virtualPowerResidual) check(*f.virtualPowerResidual, set + ".virtualPowerResidual");
            if (!f.outcome.ok()) continue;
            for (std::size_t j = 0; j < f.reactions.size(); ++j) {
                const std::string joint = set + ".reactions[" + std::to_string(j) + "]";
                check(f.reactions[j].force, joint + ".force");
                check(f.reactions[j].normal, joint + ".normal");
                check(f.reactions[j].moment, joint + ".moment");
            }
        }
    }
    for (std::size_t p = 0; p < analysis.pairs.size(); ++p) {
        const std::string pair = "pairs[" + std::to_string(p) + "]";
        check(analysis.pairs[p].scale, pair + ".scale");
        for (std::size_t j = 0; j < analysis.pairs[p].maxDifference.size(); ++j)
            check(analysis.pairs[p].maxDifference[j], pair + ".maxDifference[" + std::to_string(j) + "]");
    }
    return check.found;
}

/// The words nan, inf, infinity (any case, optional sign) standing alone in a text.
std::optional<std::string> nanOrInf(const std::string& text)
{
    static const std::regex word(R"((^|[^A-Za-z0-9_])([-+]?(nan|inf|infinity))([^A-Za-z0-9_]|$))", std::regex::icase);
    std::smatch match;
    if (!std::regex_search(text, match, word)) return std::nullopt;
    const auto at = static_cast<std::size_t>(match.position(2));
    const std::size_t from = at < 60 ? 0 : at - 60;
    return text.substr(from, 120);
}

}  // namespace

TEST_CASE("the scan finds nan and inf as words, not inside words")
{
    CHECK(nanOrInf("1,nan,2"));
    CHECK(nanOrInf("{\"x\": -inf}"));
    CHECK(nanOrInf("effort NaN N"));
    CHECK(nanOrInf("Infinity"));
    CHECK_FALSE(nanOrInf("info: infinite banana, nano"));
    CHECK_FALSE(nanOrInf("1.5e-3,2,null"));
}

TEST_CASE("there are models to check: every sample loads")
{
    const std::vector<fs::path> files = modelsThatLoad();
    std::size_t samples = 0;
    for (const fs::directory_entry& f : fs::directory_iterator(DYAD_SAMPLES_DIR))
        if (f.path().extension() == ".yaml") ++samples;
    std::size_t loaded = 0;
    for (const fs::path& f : files) loaded += f.parent_path() == fs::path(DYAD_SAMPLES_DIR) ? 1 : 0;
    CHECK(samples > 0);
    CHECK(loaded == samples);
}

TEST_CASE("analyze(): every valid number of every sample and loadable corpus file is finite")
{
    for (const fs::path& file : modelsThatLoad()) {
        CAPTURE(file.string());
        const Mechanism m = loadMechanism(file.string());
        std::optional<Analysis> analysis;
        try {
            analysis = analyze(m);
        }
        catch (const ModelError&) {
            continue;  // rejected by the decomposition: the bad-input tests cover it
        }
        const std::vector<std::string> bad = nonFinite(*analysis);
        CHECK_MESSAGE(bad.empty(), bad.size(), " non-finite values, first: ", bad.empty() ? "" : bad.front());
    }
}

#ifdef DYAD_TOOL
#include <fmt/format.h>

#include <nlohmann/json.hpp>

TEST_CASE("the tool: no output of any command contains nan or inf")
{
    const fs::path out = fs::temp_directory_path() / ("dyad-honesty-" + std::to_string(::getpid()) + ".txt");
    const std::vector<std::string> commands = {"check {}",
                                               "report {}",
                                               "report {} --json -",
                                               "analyze {} --csv - --json -",
                                               "draw {} --svg -",
                                               "draw {} --svg - --animate",
                                               "draw {} --svg - --forces"};
    for (const fs::path& file : modelsThatLoad()) {
        for (const std::string& pattern : commands) {
            std::string command = pattern;
            command.replace(command.find("{}"), 2, "'" + file.string() + "'");
            const std::string line = std::string("'") + DYAD_TOOL + "' " + command + " > '" + out.string() + "' 2>&1";
            CAPTURE(command);
            const int status = std::system(line.c_str());
            CHECK(WIFEXITED(status));
            std::ifstream in(out);
            std::stringstream text;
            text << in.rdbuf();
            const std::optional<std::string> found = nanOrInf(text.str());
            CHECK_MESSAGE(!found, "nan/inf in the output: ...", found.value_or(""), "...");
        }
    }
    fs::remove(out);
}

TEST_CASE("the tool: the JSON of analyze (streamed step by step) and report parse, one record per step")
{
    const fs::path out = fs::temp_directory_path() / ("dyad-json-" + std::to_string(::getpid()) + ".json");
    for (const fs::directory_entry& entry : fs::directory_iterator(DYAD_SAMPLES_DIR)) {
        if (entry.path().extension() != ".yaml") continue;
        const Mechanism m = loadMechanism(entry.path().string());
        for (const char* command : {"analyze '{}' --json '{}'", "report '{}' --json '{}'"}) {
            std::string line = std::string("'") + DYAD_TOOL + "' " + command;
            line.replace(line.find("{}"), 2, entry.path().string());
            line.replace(line.find("{}"), 2, out.string());
            CAPTURE(line);
            const int status = std::system((line + " 2>/dev/null").c_str());
            REQUIRE(WIFEXITED(status));
            std::ifstream in(out);
            nlohmann::json doc;
            REQUIRE_NOTHROW(doc = nlohmann::json::parse(in));
            if (std::string(command).starts_with("analyze")) {
                REQUIRE(doc.contains("steps"));
                CHECK(doc["steps"].size() == static_cast<std::size_t>(m.motion().steps));
                CHECK(doc["steps"].front()["step"] == 0);
                CHECK(doc["actuators"].is_array());
            }
        }
    }
    fs::remove(out);
}
#endif

#ifdef DYAD_TOOL
namespace {

struct ToolRun {
    int exitCode = -1;
    std::string out, err;
};

std::string slurp(const fs::path& path)
{
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

/// Runs `dyad ARGS` (ARGS already quoted as needed), standard output and error apart.
ToolRun runTool(const std::string& arguments)
{
    const std::string base = (fs::temp_directory_path() / ("dyad-tool-" + std::to_string(::getpid()))).string();
    const std::string line =
        std::string("'") + DYAD_TOOL + "' " + arguments + " > '" + base + ".out' 2> '" + base + ".err'";
    const int status = std::system(line.c_str());
    ToolRun run;
    run.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    run.out = slurp(base + ".out");
    run.err = slurp(base + ".err");
    fs::remove(base + ".out");
    fs::remove(base + ".err");
    return run;
}

/// A model file in the temporary folder (removed by the caller's ModelFile going out of scope).
struct ModelFile {
    fs::path path;
    ModelFile(const std::string& name, const std::string& text)
        : path(fs::temp_directory_path() / (std::to_string(::getpid()) + "-" + name))
    {
        std::ofstream(path) << text;
    }
    ~ModelFile() { fs::remove(path); }
    ModelFile(const ModelFile&) = delete;
    ModelFile& operator=(const ModelFile&) = delete;
    [[nodiscard]] std::string quoted() const { return "'" + path.string() + "'"; }
};

std::vector<std::vector<std::string>> csvRows(const std::string& text)
{
    std::vector<std::vector<std::string>> rows;
    std::stringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        std::vector<std::string> cells;
        std::string cell;
        bool quoted = false;
        for (char c : line) {
            if (c == '"')
                quoted = !quoted;
            else if (c == ',' && !quoted) {
                cells.push_back(cell);
                cell.clear();
            }
            else
                cell += c;
        }
        cells.push_back(cell);
        rows.push_back(cells);
    }
    return rows;
}

std::size_t column(const std::vector<std::string>& header, const std::string& name)
{
    const auto at = std::find(header.begin(), header.end(), name);
    REQUIRE_MESSAGE(at != header.end(), "no column ", name);
    return static_cast<std::size_t>(at - header.begin());
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::size_t count(const std::string& text, const std::string& part)
{
    std::size_t n = 0;
    for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + part.size())) ++n;
    return n;
}

}  // namespace

TEST_CASE("the tool: report lists the dead points between steps, located by interpolation, and exits 1")
{
    const ModelFile model("quick-return-ram.yaml", dyad::test::kQuickReturnRam);
    const ToolRun text = runTool("report " + model.quoted());
    CHECK(text.exitCode == 1);
    CHECK(contains(text.out,
                   "  dead points: between steps 36 and 37 (motor ≈ 216.82°), between steps 57 and 58 "
                   "(motor ≈ 323.12°)\n"));
    CHECK(contains(text.out, "  effort: -171.2 … 355.7 N·m, no dead points\n"));
    CHECK(contains(text.err, "0 of 73 steps not solved, 0 dead-point step(s), 2 dead point(s) between steps"));

    const ToolRun json = runTool("report " + model.quoted() + " --json -");
    CHECK(json.exitCode == 1);
    const nlohmann::json doc = nlohmann::json::parse(json.out);
    const nlohmann::json& dead = doc["efforts"]["ram"]["dead_points"];
    REQUIRE(dead.size() == 2);
    CHECK(dead[0]["kind"] == "between steps");
    CHECK(dead[0]["steps"] == nlohmann::json::array({36, 37}));
    CHECK(dead[0]["coordinate"].get<double>() * 180 / 3.141592653589793 == doctest::Approx(216.82).epsilon(1e-4));
    CHECK(dead[0]["rate_ratios"][0].get<double>() * dead[0]["rate_ratios"][1].get<double>() < 0.0);
    CHECK(dead[1]["steps"] == nlohmann::json::array({57, 58}));
    CHECK(doc["efforts"]["motor"]["dead_points"].empty());
    // The motion's own set has no virtual-power cross-check: null, not 0.
    CHECK(doc["efforts"]["motor"]["virtual_power_residual"].is_null());
    CHECK(doc["efforts"]["ram"]["virtual_power_residual"].get<double>() < 1e-9);
    CHECK(doc["comparison"]["pairs"]["motor~ram"]["steps_compared"] == 73);
    CHECK(doc["comparison"]["pairs"]["motor~ram"]["prediction_confirmed"] == true);
}

TEST_CASE("the tool: analyze flags the dead points per step (CSV, JSON) and lists them (JSON)")
{
    const ModelFile model("quick-return-ram.yaml", dyad::test::kQuickReturnRam);
    const ToolRun csv = runTool("analyze " + model.quoted() + " --csv -");
    CHECK(csv.exitCode == 1);
    CHECK(contains(csv.err, "dyad: between steps 36 and 37: actuator ram: dead point (at motor ≈ 216.82°)\n"));
    CHECK(contains(csv.err, "dyad: between steps 57 and 58: actuator ram: dead point (at motor ≈ 323.12°)\n"));
    const auto rows = csvRows(csv.out);
    REQUIRE(rows.size() == 74);
    const std::size_t flag = column(rows[0], "ram.dead_point");
    const std::size_t next = column(rows[0], "ram.dead_point_before_next [rad]");
    const std::size_t x = column(rows[0], "motor [rad]");
    for (std::size_t k = 1; k < rows.size(); ++k) {
        CAPTURE(k - 1);
        CHECK(rows[k][flag] == "0");
        if (k - 1 == 36 || k - 1 == 57) {
            REQUIRE(!rows[k][next].empty());
            const double at = std::stod(rows[k][next]);
            CHECK(std::stod(rows[k][x]) < at);
            CHECK(at < std::stod(rows[k + 1][x]));
        }
        else
            CHECK(rows[k][next].empty());
    }
    CHECK(rows[1][column(rows[0], "motor.dead_point")] == "0");

    const ToolRun json = runTool("analyze " + model.quoted() + " --json -");
    CHECK(json.exitCode == 1);
    const nlohmann::json doc = nlohmann::json::parse(json.out);
    REQUIRE(doc["dead_points"].size() == 2);
    CHECK(doc["dead_points"][0]["actuator"] == "ram");
    CHECK(doc["dead_points"][0]["kind"] == "between steps");
    CHECK(doc["dead_points"][0]["steps"] == nlohmann::json::array({36, 37}));
    const double fraction = doc["dead_points"][0]["fraction"].get<double>();
    CHECK(fraction > 0.0);
    CHECK(fraction < 1.0);
    const nlohmann::json& step36 = doc["steps"][36]["actuators"]["ram"];
    CHECK(step36["dead_point"] == false);
    CHECK(step36["dead_point_before_next"]["steps"] == nlohmann::json::array({36, 37}));
    CHECK(doc["steps"][35]["actuators"]["ram"]["dead_point_before_next"].is_null());
    CHECK(std::stod(rows[37][next]) ==
          doctest::Approx(step36["dead_point_before_next"]["coordinates"][0].get<double>()));
}

TEST_CASE("the tool: dead points at a step read 'at step', once, in report and analyze")
{
    const std::string model = std::string("'") + DYAD_SAMPLES_DIR + "/slider-crank.yaml'";
    const ToolRun text = runTool("report " + model);
    CHECK(text.exitCode == 1);
    CHECK(contains(text.out, "  dead points: at step 18 (motor = 180.00°), at step 54 (motor = 360.00°)\n"));
    const ToolRun csv = runTool("analyze " + model + " --csv -");
    const auto rows = csvRows(csv.out);
    const std::size_t flag = column(rows[0], "ram.dead_point");
    const std::size_t next = column(rows[0], "ram.dead_point_before_next [rad]");
    for (std::size_t k = 1; k < rows.size(); ++k) {
        CHECK(rows[k][flag] == (k - 1 == 18 || k - 1 == 54 ? "1" : "0"));
        CHECK(rows[k][next].empty());
    }
}

TEST_CASE("the tool: a pair over no solved step reads 'not compared', with nulls in the JSON")
{
    const std::string model = std::string("'") + DYAD_TESTS_DIR + "/bad/exit1-from-unreachable.yaml'";
    const ToolRun text = runTool("report " + model);
    CHECK(text.exitCode == 1);
    CHECK(contains(text.out, "  cylinder ~ motor: not compared (no step solved under both)\n"));
    CHECK(contains(text.out, "    verdict: not compared\n"));
    CHECK_FALSE(contains(text.out, "prediction confirmed"));
    CHECK_FALSE(contains(text.out, "same (as predicted)"));
    CHECK_FALSE(contains(text.out, "conditioning but equal"));
    CHECK_FALSE(contains(text.out, "virtual power residual"));

    const ToolRun json = runTool("report " + model + " --json -");
    const nlohmann::json doc = nlohmann::json::parse(json.out);
    const nlohmann::json& pair = doc["comparison"]["pairs"]["cylinder~motor"];
    CHECK(pair["steps_compared"] == 0);
    CHECK(pair["prediction_confirmed"].is_null());
    CHECK(pair["tolerance"].is_null());
    for (const auto& [joint, verdict] : pair["joints"].items()) {
        CAPTURE(joint);
        CHECK(verdict == "not compared");
        CHECK(doc["comparison"]["joints"][joint]["cylinder~motor"].is_null());
    }
    for (const char* set : {"cylinder", "motor"}) {
        CHECK(doc["efforts"][set]["virtual_power_residual"].is_null());
        CHECK(doc["efforts"][set]["min"].is_null());
    }
}

TEST_CASE("the tool: wording per actuator and per pair, groups named by class")
{
    const std::string fourbar = std::string("'") + DYAD_SAMPLES_DIR + "/fourbar.yaml'";
    const ToolRun text = runTool("report " + fourbar);
    CHECK(contains(text.out, "  conditioning joints:              O\n"));
    CHECK(contains(text.out, "  not conditioned by this actuator: P, Q, R\n"));
    CHECK(
        contains(text.out, "  pair rule: the reaction at a joint is the same under the two actuators of a pair when"));
    CHECK(
        contains(text.out, fmt::format("  motor ~ cylinder: compared over {0} of {0} steps\n",
                                       loadMechanism(std::string(DYAD_SAMPLES_DIR) + "/fourbar.yaml").motion().steps)));
    CHECK(contains(text.out, "    predicted to differ (conditioning for the pair): O\n"));
    CHECK(contains(text.out, "    predicted the same (invariant for the pair):     P, Q, R\n"));
    CHECK_FALSE(contains(text.out, "non-conditioning"));
    const nlohmann::json doc = nlohmann::json::parse(runTool("report " + fourbar + " --json -").out);
    CHECK(doc["comparison"]["pairs"]["motor~cylinder"]["predicted_invariant"] ==
          nlohmann::json::array({"P", "Q", "R"}));

    const std::string triad = std::string("'") + DYAD_SAMPLES_DIR + "/triad.yaml'";
    CHECK(contains(runTool("report " + triad).out, ". class-III triad{"));
    const nlohmann::json triadJson = nlohmann::json::parse(runTool("report " + triad + " --json -").out);
    bool found = false;
    for (const auto& group : triadJson["plans"]["motor"]) {
        if (group["kind"] != "triad") continue;
        found = true;
        CHECK(group["name"] == "class-III triad");
        CHECK(group["class"] == 3);
    }
    CHECK(found);
    // A group holding its driver is no Assur group: no class (null, never 0).
    const std::string coupler = std::string("'") + DYAD_SAMPLES_DIR + "/fourbar-coupler.yaml'";
    const nlohmann::json couplerJson = nlohmann::json::parse(runTool("report " + coupler + " --json -").out);
    CHECK(couplerJson["plans"]["tilt"][0]["name"] == "driven group");
    CHECK(couplerJson["plans"]["tilt"][0]["class"].is_null());
    const ToolRun drawn = runTool("draw " + triad + " --svg -");
    CHECK(contains(drawn.out, ">class-III triad</text>"));
    CHECK_FALSE(contains(drawn.out, "class 0"));
}

TEST_CASE("the tool: the drawing's legend per actuator and per pair; draw --pair marks the pair's joints")
{
    const std::string slider = std::string("'") + DYAD_SAMPLES_DIR + "/slider-crank.yaml'";
    const ToolRun single = runTool("draw " + slider + " --svg -");
    CHECK(contains(single.out, ">not conditioned by this actuator</text>"));
    CHECK_FALSE(contains(single.out, "for every actuator"));
    const ToolRun pair = runTool("draw " + slider + " --pair motor,ram --svg -");
    CHECK(pair.exitCode == 1);  // the ram's dead points, drawn anyway
    CHECK(contains(pair.out, ">Joints for the pair motor ~ ram</text>"));
    CHECK(contains(pair.out, ">invariant for the pair (the same</text>"));
    CHECK(contains(pair.out, "joints for the pair motor ~ ram"));
    // The motor alone conditions O; for the pair every joint differs (the ram acts on the
    // piston, in the dyad): more joints are filled red.
    CHECK(count(pair.out, "fill=\"#d62728\"") > count(single.out, "fill=\"#d62728\""));
    // The fourbar's pair motor ~ cylinder: only O differs, as for the motor alone.
    const std::string fourbar = std::string("'") + DYAD_SAMPLES_DIR + "/fourbar.yaml'";
    CHECK(count(runTool("draw " + fourbar + " --pair motor,cylinder --svg -").out, "fill=\"#d62728\"") ==
          count(runTool("draw " + fourbar + " --svg -").out, "fill=\"#d62728\""));

    const ToolRun one = runTool("draw " + slider + " --pair motor --svg -");
    CHECK(one.exitCode == 2);
    CHECK(contains(one.err, "--pair: expected two actuator sets as A,B, got 'motor'\n"));
    const ToolRun unknown = runTool("draw " + slider + " --pair motor,piston --svg -");
    CHECK(unknown.exitCode == 2);
    CHECK(contains(unknown.err, "--pair: no actuator set named 'piston' (the sets: motor, ram)\n"));
    const ToolRun twice = runTool("draw " + slider + " --pair ram,ram --svg -");
    CHECK(twice.exitCode == 2);
    CHECK(contains(twice.err, "--pair: a pair needs two different actuator sets, got 'ram' twice\n"));
    const ToolRun both = runTool("draw " + slider + " --pair motor,ram --actuator ram --svg -");
    CHECK(both.exitCode != 0);
    CHECK(contains(both.err, "--actuator excludes --pair"));
    const ModelFile kinematic("kinematic.yaml",
                              std::regex_replace(slurp(std::string(DYAD_SAMPLES_DIR) + "/slider-crank.yaml"),
                                                 std::regex("analysis: kinetostatic"), "analysis: kinematic"));
    const ToolRun none = runTool("draw " + kinematic.quoted() + " --pair motor,ram --svg -");
    CHECK(none.exitCode == 2);
    CHECK(contains(none.err, "--pair: a kinematic analysis compares no pair of actuators"));
}

TEST_CASE("the tool: effort labels carry their sign, a cylinder pushes or pulls")
{
    // The library's efforts at the step drawn decide the expected text.
    const std::string path = std::string(DYAD_SAMPLES_DIR) + "/fourbar.yaml";
    const Mechanism m = loadMechanism(path);
    const Analysis a = analyze(m);
    std::size_t cylinder = 0;
    for (std::size_t s = 0; s < a.sets.size(); ++s)
        if (a.sets[s].name == "cylinder") cylinder = s;
    bool pushed = false, pulled = false;
    for (std::size_t k = 0; k < a.steps.size(); k += 4) {
        const auto& e = a.steps[k].forces[cylinder].efforts[0];
        if (!e) continue;
        CAPTURE(k);
        const ToolRun drawn =
            runTool("draw '" + path + "' --actuator cylinder --forces --step " + std::to_string(k) + " --svg -");
        const std::string word = *e < 0 ? " N pull</text>" : " N push</text>";
        CHECK(contains(drawn.out, word));
        (*e < 0 ? pulled : pushed) = true;
        // The motor's torque, drawn for the motor, carries its sign.
        const auto& torque = a.steps[k].forces[0].efforts[0];
        REQUIRE(torque);
        const ToolRun motor = runTool("draw '" + path + "' --forces --step " + std::to_string(k) + " --svg -");
        CHECK(contains(motor.out, *torque < 0 ? "motor = −" : "motor = "));
        if (*torque < 0)
            CHECK(contains(motor.out, "motor = −"));
        else
            CHECK_FALSE(contains(motor.out, "motor = −"));
    }
    CHECK(pushed);
    CHECK(pulled);
}

TEST_CASE("the tool: a slotted link is drawn through its slot, over the pin's whole travel")
{
    // samples/quick-return.yaml: the crank pin A slides along the lever from 0.12 m to 0.48 m from O4.
    const ToolRun drawn = runTool(std::string("draw '") + DYAD_SAMPLES_DIR + "/quick-return.yaml' --svg -");
    // The ground pivots O2 and O4 (0.3 m apart, one above the other) give the scale.
    static const std::regex circle(R"re(<circle r="6\.6" [^>]*cx="([-0-9.]+)" cy="([-0-9.]+)")re");
    std::vector<std::pair<double, double>> pins;
    for (auto it = std::sregex_iterator(drawn.out.begin(), drawn.out.end(), circle); it != std::sregex_iterator(); ++it)
        pins.emplace_back(std::stod((*it)[1]), std::stod((*it)[2]));
    double scale = 0.0;
    for (std::size_t i = 0; i < pins.size(); ++i)
        for (std::size_t j = i + 1; j < pins.size(); ++j)
            if (std::abs(pins[i].first - pins[j].first) < 0.02) scale = std::abs(pins[i].second - pins[j].second) / 0.3;
    REQUIRE(scale > 0.0);
    // The slot: the lever's colour, 1.5 symbol units wide (18.1 px), spanning the travel and 1.2 units beyond each end.
    static const std::regex bar(
        R"re(<line stroke="[^"]*" stroke-width="18\.1"[^>]*x1="([-0-9.]+)" y1="([-0-9.]+)" x2="([-0-9.]+)" y2="([-0-9.]+)")re");
    std::smatch match;
    REQUIRE(std::regex_search(drawn.out, match, bar));
    const double length =
        std::hypot(std::stod(match[3]) - std::stod(match[1]), std::stod(match[4]) - std::stod(match[2]));
    const double unit = 0.018 * (1000.0 - 330.0);
    CHECK(length == doctest::Approx(0.36 * scale + 2 * 1.2 * unit).epsilon(0.01));
}
#endif
