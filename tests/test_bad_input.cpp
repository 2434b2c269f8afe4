// The bad-input corpus (tests/bad/, listed in tests/bad/README.md): every file is rejected
// by loadMechanism() + decompose() with the motion's actuators (+ the analysis of a
// two-step copy) with a ModelError whose message names the file, a line number and the
// documented problem; the exit1-* files load and decompose and their analysis reports the
// failure as a status, not an exception. The tool's side (exit codes, one-line messages)
// is tests/bad/run.cmake.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "dyad/assur/plan.hpp"
#include "dyad/core/load.hpp"
#include "dyad/dynamics/analysis.hpp"
#include "fuzz/model_copy.hpp"

using namespace dyad;
using dyad::testing::motionActuators;
using dyad::testing::withAtMostSteps;
namespace fs = std::filesystem;

namespace {

const fs::path kCorpus = fs::path(DYAD_TESTS_DIR) / "bad";

struct CorpusEntry {
    std::string name;      ///< file name in tests/bad
    std::string fragment;  ///< expected part of the message
};

/// The README's list: "- NAME: what it breaks. Expect: `FRAGMENT`".
std::vector<CorpusEntry> readCorpusList()
{
    std::ifstream in(kCorpus / "README.md");
    REQUIRE_MESSAGE(in.good(), "cannot read tests/bad/README.md");
    const std::regex entry(R"(^- ([^ :]+): .*Expect: `(.*)`$)");
    std::vector<CorpusEntry> entries;
    std::string line;
    std::smatch match;
    while (std::getline(in, line))
        if (std::regex_match(line, match, entry)) entries.push_back({match[1].str(), match[2].str()});
    return entries;
}

/// A corpus file with a line "#@repeat N TEXT" (N lines TEXT, {i} = 0 .. N-1; the files over
/// the model-size limits) expanded into a temporary folder named bad/ like the corpus (the
/// same rule as tests/bad/run.cmake); any other file as it is.
fs::path expanded(const fs::path& file)
{
    std::ifstream in(file, std::ios::binary);
    std::stringstream buffer;
    buffer << in.rdbuf();
    const std::string content = buffer.str();
    const std::string marker = "#@repeat ";
    std::size_t at = content.rfind(marker, 0) == 0 ? 0 : content.find("\n" + marker);
    if (at == std::string::npos) return file;
    if (at > 0) ++at;  // past the newline
    const std::size_t end = content.find('\n', at);
    const std::string directive = content.substr(at, end == std::string::npos ? std::string::npos : end - at);
    const std::size_t space = directive.find(' ', marker.size());
    REQUIRE(space != std::string::npos);
    const long count = std::stol(directive.substr(marker.size(), space - marker.size()));
    const std::string text = directive.substr(space + 1);
    std::string lines;
    for (long i = 0; i < count; ++i) {
        std::string line = text;
        for (std::size_t p = line.find("{i}"); p != std::string::npos; p = line.find("{i}", p))
            line.replace(p, 3, std::to_string(i));
        lines += line + "\n";
    }
    const fs::path folder = fs::temp_directory_path() / ("dyad-corpus-" + std::to_string(::getpid())) / "bad";
    fs::create_directories(folder);
    const fs::path out = folder / file.filename();
    std::ofstream(out, std::ios::binary) << content.substr(0, at) << lines
                                         << (end == std::string::npos ? std::string() : content.substr(end + 1));
    return out;
}

/// Loads, decomposes and analyses (two steps); the ModelError if one is thrown.
std::optional<ModelError> rejection(const fs::path& file)
{
    try {
        const Mechanism m = loadMechanism(file.string());
        (void)decompose(m, motionActuators(m));
        (void)analyze(withAtMostSteps(m, 2));
    }
    catch (const ModelError& e) {
        return e;
    }
    return std::nullopt;
}

}  // namespace

TEST_CASE("the corpus: at least 40 files, each listed once in the README")
{
    const std::vector<CorpusEntry> entries = readCorpusList();
    std::set<std::string> listed;
    for (const CorpusEntry& e : entries) {
        CAPTURE(e.name);
        CHECK(listed.insert(e.name).second);
        CHECK(fs::exists(kCorpus / e.name));
        CHECK_FALSE(e.fragment.empty());
    }
    std::size_t files = 0;
    for (const fs::directory_entry& f : fs::directory_iterator(kCorpus)) {
        const std::string ext = f.path().extension().string();
        if (ext != ".yaml" && ext != ".json" && ext != ".bin") continue;
        ++files;
        CHECK_MESSAGE(listed.count(f.path().filename().string()) == 1, f.path().filename().string(),
                      " is not listed in tests/bad/README.md");
    }
    CHECK(files >= 40);
}

TEST_CASE("every bad file is a ModelError naming the file, a line and the problem")
{
    for (const CorpusEntry& e : readCorpusList()) {
        if (e.name.rfind("exit1-", 0) == 0) continue;
        CAPTURE(e.name);
        const fs::path file = expanded(kCorpus / e.name);
        const std::optional<ModelError> error = rejection(file);
        REQUIRE_MESSAGE(error.has_value(), e.name, " was accepted");
        const std::string message = error->what();
        CAPTURE(message);
        CHECK(message.find(file.string()) == 0);
        CHECK(error->where().file == file.string());
        CHECK(error->where().line > 0);
        CHECK(error->where().column > 0);
        CHECK_MESSAGE(message.find(e.fragment) != std::string::npos, "expected the fragment '", e.fragment, "'");
        CHECK(message.find('\n') == std::string::npos);
    }
    fs::remove_all(fs::temp_directory_path() / ("dyad-corpus-" + std::to_string(::getpid())));
}

TEST_CASE("exit1 files load and their analysis reports the failure as a status")
{
    for (const CorpusEntry& e : readCorpusList()) {
        if (e.name.rfind("exit1-", 0) != 0) continue;
        CAPTURE(e.name);
        const Mechanism m = loadMechanism((kCorpus / e.name).string());
        const Analysis analysis = analyze(m);
        bool failed = false;
        std::string statuses;
        for (const AnalysisStep& step : analysis.steps) {
            failed = failed || !step.kinematics.ok();
            statuses += std::string(toString(step.kinematics.status)) + " ";
            for (const ForceStep& f : step.forces) {
                failed = failed || f.outcome.status == StepStatus::deadPoint;
                statuses += std::string(toString(f.outcome.status)) + " ";
            }
        }
        CAPTURE(statuses);
        CHECK(failed);
        CHECK(statuses.find(e.fragment) != std::string::npos);
    }
}
