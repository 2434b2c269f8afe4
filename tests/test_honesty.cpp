// Numerical honesty (issue 8): no output of any sample or loadable corpus file contains NaN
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
#include <nlohmann/json.hpp>

TEST_CASE("the tool: no output of any command contains nan or inf")
{
    const fs::path out = fs::temp_directory_path() / ("dyad-honesty-" + std::to_string(::getpid()) + ".txt");
    const std::vector<std::string> commands = {"check {}",
                                               "report {}",
                                               "report --json {}",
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
        for (const char* command : {"analyze '{}' --json '{}'", "report --json '{}' > '{}'"}) {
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
