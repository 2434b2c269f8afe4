// The model-file loader: YAML (or JSON) text → MechanismSpec → Mechanism.
//
// Every problem is a ModelError at the 1-based line:column of the offending node, with the
// element path (`joints.Q.links[1]`, `loads[2].stiffness`, `motion.by`), what was found and
// what is expected. The format is documented in docs/model-format.md. The structural checks
// that need the whole model (points on links, self-joints, actuator kinds, ...) are the
// Mechanism constructor's; this file checks the form of the file and the values.
#include "dyad/core/load.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include "dyad/core/log.hpp"
#include "dyad/core/units.hpp"
#include "dyad/core/variant.hpp"

namespace dyad {

namespace {
char lowerAscii(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }
}  // namespace

std::size_t editDistance(std::string_view a, std::string_view b)
{
    // Optimal string alignment: insertions, deletions, substitutions and transpositions of
    // two adjacent letters ("angel" → "angle" is one edit), on three rolling rows.
    std::vector<std::size_t> before(b.size() + 1), previous(b.size() + 1), current(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) previous[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        current[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const bool same = lowerAscii(a[i - 1]) == lowerAscii(b[j - 1]);
            current[j] = std::min({previous[j] + 1, current[j - 1] + 1, previous[j - 1] + (same ? 0 : 1)});
            if (i > 1 && j > 1 && lowerAscii(a[i - 1]) == lowerAscii(b[j - 2]) &&
                lowerAscii(a[i - 2]) == lowerAscii(b[j - 1]))
                current[j] = std::min(current[j], before[j - 2] + 1);
        }
        std::swap(before, previous);
        std::swap(previous, current);
    }
    return previous[b.size()];
}

std::string didYouMean(std::string_view word, const std::vector<std::string>& candidates)
{
    const std::string* best = nullptr;
    std::size_t bestDistance = std::numeric_limits<std::size_t>::max();
    for (const std::string& candidate : candidates) {
        const std::size_t d = editDistance(word, candidate);
        if (d < bestDistance) {
            bestDistance = d;
            best = &candidate;
        }
    }
    if (best == nullptr || *best == word) return {};
    // A likely typo: a few edits, fewer than the length of the longer word (so that a
    // one-letter name is never "corrected" into another one-letter name).
    const std::size_t allowed = std::clamp<std::size_t>(best->size() / 3, 1, 3);
    if (bestDistance <= allowed && bestDistance < std::max(word.size(), best->size())) return *best;
    return {};
}

namespace {

using YAML::Node;

/// "100 000" for messages.
std::string thousands(std::uint64_t value)
{
    std::string digits = std::to_string(value);
    for (int i = static_cast<int>(digits.size()) - 3; i > 0; i -= 3) digits.insert(static_cast<std::size_t>(i), " ");
    return digits;
}

/// "1.5 GiB", "12.3 MiB", "512 KiB".
std::string bytesText(std::uint64_t bytes)
{
    const double b = static_cast<double>(bytes);
    if (bytes >= (std::uint64_t{1} << 30)) return fmt::format("{:.1f} GiB", b / double(std::uint64_t{1} << 30));
    if (bytes >= (std::uint64_t{1} << 20)) return fmt::format("{:.1f} MiB", b / double(std::uint64_t{1} << 20));
    return fmt::format("{:.0f} KiB", b / 1024.0);
}

/// Rejects the element past the limit of kMaxElements (`count` elements of `kind`, the
/// first extra one at `extra`).
void requireWithinElementLimit(std::size_t count, std::string_view kind, const SourceLocation& extra,
                               const std::string& path)
{
    if (count <= kMaxElements) return;
    throw ModelError(extra, path,
                     fmt::format("too many {}s ({}; a model holds at most {} {}s, which keeps loading within "
                                 "seconds and the analysis within its memory budget)",
                                 kind, thousands(count), thousands(kMaxElements), kind));
}

/// "a, b or c" (quoted: "'a', 'b' or 'c'").
std::string alternatives(const std::vector<std::string>& words, std::string_view conjunction = "or")
{
    std::string text;
    for (std::size_t i = 0; i < words.size(); ++i) {
        if (i > 0) text += i + 1 == words.size() ? fmt::format(" {} ", conjunction) : ", ";
        text += words[i];
    }
    return text;
}

std::vector<std::string> strings(std::initializer_list<std::string_view> words)
{
    return std::vector<std::string>(words.begin(), words.end());
}

/// "a joint type", "an actuator type".
std::string withArticle(std::string_view noun)
{
    const bool vowel = !noun.empty() && std::string_view("aeiou").find(noun.front()) != std::string_view::npos;
    return fmt::format("{} {}", vowel ? "an" : "a", noun);
}

/// What a node is, for "got ..." in messages.
std::string describe(const Node& node)
{
    switch (node.Type()) {
    case YAML::NodeType::Scalar: return echoed(node.Scalar());
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a map";
    default: return "nothing";
    }
}

/// A value of the file: its node, its element path and where it stands.
struct Item {
    Node node;
    std::string path;
    SourceLocation where;
};

/// A name in an element path: whole, or cut to 77 characters and "…" (a path stays short).
std::string pathName(std::string_view name)
{
    const std::string shown = echoed(name);
    if (shown.size() == name.size() + 2) return std::string(name);
    return shown.substr(1, shown.find("…'") + std::string_view("…").size() - 1);
}

std::string childPath(const std::string& path, std::string_view key)
{
    return path.empty() ? pathName(key) : fmt::format("{}.{}", path, pathName(key));
}

/// One entry of a map.
struct Entry {
    std::string key;
    SourceLocation keyWhere;
    Item value;
};

/// Names and keys are printable text: a control character (a newline, a NUL) would break
/// the one-line messages and every output format.
void requirePrintable(const std::string& text, const SourceLocation& where, const std::string& path)
{
    for (const char c : text) {
        const auto code = static_cast<unsigned char>(c);
        if (code < 0x20 || code == 0x7f) {
            std::string escaped;
            for (const char d : text) {
                const auto u = static_cast<unsigned char>(d);
                escaped += (u < 0x20 || u == 0x7f) ? fmt::format("\\u{:04X}", u) : std::string(1, d);
            }
            throw ModelError(where, path,
                             fmt::format("the name {} contains a control character (U+{:04X}); names are "
                                         "printable text",
                                         echoed(escaped), code));
        }
    }
}

class Reader {
public:
    explicit Reader(std::string file) : file_(std::move(file)) {}

    [[nodiscard]] SourceLocation fileOnly() const { return SourceLocation{file_, 0, 0}; }

    /// Where a node stands; `fallback` for nodes without a useful mark (yaml-cpp marks an
    /// empty value at the next token, so an empty value is reported where its key is).
    [[nodiscard]] SourceLocation locate(const Node& node, const SourceLocation& fallback) const
    {
        if (!node.IsDefined() || node.IsNull()) return fallback;
        const YAML::Mark mark = node.Mark();
        if (mark.is_null()) return fallback;
        return SourceLocation{file_, mark.line + 1, mark.column + 1};
    }

    [[nodiscard]] Item child(const Item& parent, const Node& node, std::string path) const
    {
        return Item{node, std::move(path), locate(node, parent.where)};
    }

    [[noreturn]] static void fail(const Item& item, const std::string& problem)
    {
        throw ModelError(item.where, item.path, problem);
    }

    /// The elements of a list (`form` shows what is expected, e.g. "[O, P]").
    [[nodiscard]] std::vector<Item> list(const Item& item, std::string_view form) const
    {
        if (!item.node.IsSequence()) fail(item, fmt::format("expected a list {}, got {}", form, describe(item.node)));
        std::vector<Item> items;
        std::size_t i = 0;
        for (auto it = item.node.begin(); it != item.node.end(); ++it, ++i)
            items.push_back(child(item, *it, fmt::format("{}[{}]", item.path, i)));
        return items;
    }

    /// A list of exactly `count` elements.
    [[nodiscard]] std::vector<Item> list(const Item& item, std::size_t count, std::string_view form) const
    {
        std::vector<Item> items = list(item, form);
        if (items.size() != count)
            fail(item, fmt::format("expected {}, got a list of {} value{}", form, items.size(),
                                   items.size() == 1 ? "" : "s"));
        return items;
    }

    static double quantity(const Item& item, Quantity expected) { return written(item, expected).value; }

    /// A value and the unit it was written with.
    static WrittenQuantity written(const Item& item, Quantity expected)
    {
        if (!item.node.IsScalar())
            fail(item, fmt::format("expected {}, got {}", describeExpected(expected), describe(item.node)));
        try {
            return parseWrittenQuantity(std::string_view(item.node.Scalar()), expected);
        }
        catch (const std::invalid_argument& e) {
            fail(item, e.what());
        }
    }

    /// [x, y]: two values of a quantity.
    [[nodiscard]] Vec2 pair(const Item& item, Quantity expected, std::string_view form) const
    {
        const std::vector<Item> items = list(item, 2, form);
        return Vec2(quantity(items[0], expected), quantity(items[1], expected));
    }

    /// A name (of a point, link, ...); `what` says which, for messages.
    static std::string name(const Item& item, std::string_view what)
    {
        if (!item.node.IsScalar()) fail(item, fmt::format("expected {} name, got {}", what, describe(item.node)));
        const std::string& text = item.node.Scalar();
        if (text.empty()) fail(item, fmt::format("expected {} name, got an empty string", what));
        requirePrintable(text, item.where, item.path);
        return text;
    }

    /// One of a fixed set of words (a type); returns its index. `what`: "joint type".
    static std::size_t choice(const Item& item, std::string_view what, const std::vector<std::string>& options)
    {
        if (!item.node.IsScalar())
            fail(item, fmt::format("expected {} ({}), got {}", withArticle(what), alternatives(options),
                                   describe(item.node)));
        const std::string& word = item.node.Scalar();
        for (std::size_t i = 0; i < options.size(); ++i)
            if (options[i] == word) return i;
        const std::string suggestion = didYouMean(word, options);
        fail(item, fmt::format("unknown {} {} (expected {}{})", what, echoed(word), alternatives(options),
                               suggestion.empty() ? "" : fmt::format("; did you mean '{}'?", suggestion)));
    }

private:
    std::string file_;
};

/// A map of the file, read once: scalar keys, no duplicates (yaml-cpp keeps both entries
/// of a duplicated key without a word).
class Fields {
public:
    Fields(const Reader& reader, const Item& map, std::string_view form) : map_(map)
    {
        if (!map.node.IsMap()) Reader::fail(map, fmt::format("expected a map {}, got {}", form, describe(map.node)));
        for (auto it = map.node.begin(); it != map.node.end(); ++it) {
            const Node key = it->first;
            const SourceLocation keyWhere = reader.locate(key, map.where);
            if (!key.IsScalar() || key.Scalar().empty())
                throw ModelError(keyWhere, map.path,
                                 fmt::format("expected a name as key, got {}",
                                             key.IsScalar() ? std::string("an empty string") : describe(key)));
            const std::string& text = key.Scalar();
            requirePrintable(text, keyWhere, map.path);
            const auto [earlier, fresh] = index_.emplace(text, entries_.size());
            if (!fresh)
                throw ModelError(
                    keyWhere, map.path,
                    fmt::format("duplicate key {} (first given at line {}, column {})", echoed(text),
                                entries_[earlier->second].keyWhere.line, entries_[earlier->second].keyWhere.column));
            entries_.push_back(Entry{text, keyWhere,
                                     Item{it->second, childPath(map.path, text), reader.locate(it->second, keyWhere)}});
        }
    }

    [[nodiscard]] const std::vector<Entry>& entries() const { return entries_; }
    [[nodiscard]] const Item& item() const { return map_; }

    [[nodiscard]] const Entry* find(std::string_view key) const
    {
        const auto found = index_.find(std::string(key));
        return found == index_.end() ? nullptr : &entries_[found->second];
    }
    [[nodiscard]] const Item* get(std::string_view key) const
    {
        const Entry* entry = find(key);
        return entry ? &entry->value : nullptr;
    }
    [[nodiscard]] const Item& require(std::string_view key, std::string_view hint) const
    {
        if (const Item* value = get(key)) return *value;
        throw ModelError(map_.where, map_.path,
                         fmt::format("missing key '{}'{}", key, hint.empty() ? "" : fmt::format(" ({})", hint)));
    }

    /// Rejects keys outside `allowed`, with a did-you-mean hint.
    void allowOnly(const std::vector<std::string>& allowed) const
    {
        for (const Entry& entry : entries_) {
            if (std::find(allowed.begin(), allowed.end(), entry.key) != allowed.end()) continue;
            const std::string suggestion = didYouMean(entry.key, allowed);
            throw ModelError(entry.keyWhere, map_.path,
                             suggestion.empty()
                                 ? fmt::format("unknown key {} (expected {})", echoed(entry.key), alternatives(allowed))
                                 : fmt::format("unknown key {} (did you mean '{}'?)", echoed(entry.key), suggestion));
        }
    }

    /// Once the element's type is known: rejects the keys that belong to other types.
    /// `why` replaces the default explanation "(its keys are ...)".
    void allowOnlyFor(const std::vector<std::string>& allowed, std::string_view owner, std::string_view why = {}) const
    {
        for (const Entry& entry : entries_)
            if (std::find(allowed.begin(), allowed.end(), entry.key) == allowed.end())
                throw ModelError(entry.keyWhere, map_.path,
                                 fmt::format("key '{}' does not apply to {} ({})", entry.key, owner,
                                             why.empty() ? fmt::format("its keys are {}", alternatives(allowed, "and"))
                                                         : std::string(why)));
    }

private:
    Item map_;
    std::vector<Entry> entries_;
    std::unordered_map<std::string, std::size_t> index_;
};

/// Names of one kind of element, in file order, for references.
template <class IdType>
class NameTable {
public:
    explicit NameTable(std::string kind) : kind_(std::move(kind)) {}

    void add(const std::string& name)
    {
        index_.emplace(name, static_cast<std::uint32_t>(names_.size()));
        names_.push_back(name);
    }
    [[nodiscard]] std::optional<IdType> find(const std::string& name) const
    {
        const auto found = index_.find(name);
        if (found == index_.end()) return std::nullopt;
        return IdType{found->second};
    }
    /// Resolves a reference, or fails with "unknown link 'rocker2' (did you mean 'rocker'?)".
    IdType resolve(const Item& item) const
    {
        const std::string name = Reader::name(item, article());
        if (const auto id = find(name)) return *id;
        Reader::fail(item, unknown(name));
    }
    [[nodiscard]] std::string unknown(const std::string& name) const
    {
        const std::string suggestion = didYouMean(name, names_);
        const std::string shown = echoed(name);
        if (!suggestion.empty())
            return fmt::format("unknown {} {} (did you mean {}?)", kind_, shown, echoed(suggestion));
        if (names_.empty()) return fmt::format("unknown {} {} (there are no {}s)", kind_, shown, kind_);
        if (names_.size() <= 12) {
            std::vector<std::string> names;
            for (const std::string& n : names_) names.push_back(echoed(n));
            return fmt::format("unknown {} {} (expected {})", kind_, shown, alternatives(names));
        }
        return fmt::format("unknown {} {} (no {} has that name)", kind_, shown, kind_);
    }
    [[nodiscard]] std::string article() const { return withArticle(kind_); }

private:
    std::string kind_;
    std::vector<std::string> names_;
    std::unordered_map<std::string, std::uint32_t> index_;
};

// ---- the model reader -------------------------------------------------------------------

const std::vector<std::string> kTopLevelKeys =
    strings({"name", "gravity", "points", "links", "joints", "actuators", "motion", "analysis", "loads"});
const std::vector<std::string> kLinkKeys = strings({"points", "mass", "com", "inertia", "line"});
const std::vector<std::string> kJointTypes = strings({"revolute", "prismatic", "slot"});
const std::vector<std::string> kJointKeys = strings({"type", "links", "at", "axis"});
const std::vector<std::string> kActuatorTypes =
    strings({"angle", "orientation", "distance", "slide", "force", "torque"});
const std::vector<std::string> kActuatorKeys =
    strings({"type", "joint", "link", "points", "links", "at", "direction", "along", "normal_to"});
const std::vector<std::string> kLoadTypes = strings({"force", "torque", "spring"});
const std::vector<std::string> kLoadKeys =
    strings({"type", "link", "at", "value", "frame", "links", "points", "stiffness", "rest_length", "damping"});
const std::vector<std::string> kDriverKeys = strings({"by", "from", "to", "speed", "acceleration"});
const std::vector<std::string> kAnalysisModes = strings({"kinematic", "static", "kinetostatic"});
const std::vector<std::string> kConstructionKeys = strings({"from", "distances", "side", "on", "distance", "angle"});
constexpr double kTurn = 2.0 * std::numbers::pi;

std::string_view trimmed(std::string_view text)
{
    while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
    while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
    return text;
}

class ModelReader {
public:
    ModelReader(const std::string& file, std::string defaultName) : reader_(file)
    {
        spec_.sourceFile = file;
        spec_.name = std::move(defaultName);
    }

    MechanismSpec read(const Node& root)
    {
        const Item top{root, "", reader_.locate(root, reader_.fileOnly())};
        if (!root.IsMap())
            Reader::fail(top, fmt::format("expected a map with points, links, joints, actuators and motion at the top "
                                          "level, got {}",
                                          describe(root)));
        const Fields fields(reader_, top, "");
        fields.allowOnly(kTopLevelKeys);
        const auto section = [&](std::string_view key, std::string_view hint) -> const Item& {
            if (const Item* item = fields.get(key)) return *item;
            throw ModelError(top.where, "", fmt::format("missing section '{}' ({})", key, hint));
        };

        if (const Item* name = fields.get("name")) {
            if (!name->node.IsScalar() || name->node.Scalar().empty())
                Reader::fail(*name, fmt::format("expected the model's name, got {}", describe(name->node)));
            spec_.name = name->node.Scalar();
        }
        if (const Item* gravity = fields.get("gravity"))
            spec_.gravity = pairWithUnits(*gravity, Quantity::linearAcceleration, "[gx, gy]");

        readPoints(section("points", "the points of the drawn configuration: name: [x, y]"));
        readLinks(section("links", "the rigid bodies: name: {points: [...]}"));
        readJoints(section("joints", "name: {type: revolute, links: [A, B]}"));
        readActuators(section("actuators", "name: {type: angle, joint: J}"));
        if (const Item* loads = fields.get("loads")) readLoads(*loads);
        readMotion(section("motion", "the prescribed motion: by, from, to, steps"));
        if (const Item* analysis = fields.get("analysis")) {
            constexpr std::array modes{AnalysisMode::kinematic, AnalysisMode::statics, AnalysisMode::kinetostatic};
            spec_.analysis = modes.at(Reader::choice(*analysis, "analysis", kAnalysisModes));
        }
        return std::move(spec_);
    }

private:
    /// kMaxElements for a section's entries (`already`: elements not listed, like ground),
    /// checked before the entries are read.
    void limitEntries(const Item& section, std::string_view kind, std::size_t already = 0) const
    {
        const Node& node = section.node;
        if (!node.IsMap() || node.size() + already <= kMaxElements) return;
        auto extra = node.begin();
        std::advance(extra, static_cast<std::ptrdiff_t>(kMaxElements - already));
        const Node key = extra->first;
        requireWithinElementLimit(node.size() + already, kind, reader_.locate(key, section.where),
                                  childPath(section.path, key.IsScalar() ? key.Scalar() : std::string("?")));
    }

    /// A warning at an item of the file.
    void warn(const Item& item, std::string message)
    {
        spec_.warnings.push_back(Warning{item.where, item.path, std::move(message)});
    }

    /// An angle: a bare number is radians; beyond a turn that is most likely degrees
    /// written without their unit, which gets a warning.
    double angle(const Item& item, std::string* unit = nullptr)
    {
        const WrittenQuantity value = Reader::written(item, Quantity::angle);
        if (value.unit.empty() && std::abs(value.value) > kTurn) {
            const std::string text(trimmed(item.node.Scalar()));
            warn(item, fmt::format("{} is a bare number, taken as radians: {:.6g}°, more than a turn (write {} for "
                                   "degrees)",
                                   echoed(text), value.value * 180.0 / std::numbers::pi, echoed(text + " deg")));
        }
        if (unit) *unit = value.unit;
        return value.value;
    }

    /// [x, y] of a quantity with units: a unit on one value and a bare non-zero number
    /// beside it is most likely a unit left out, which gets a warning.
    Vec2 pairWithUnits(const Item& item, Quantity expected, std::string_view form)
    {
        const std::vector<Item> items = reader_.list(item, 2, form);
        const WrittenQuantity x = Reader::written(items[0], expected);
        const WrittenQuantity y = Reader::written(items[1], expected);
        for (int k = 0; k < 2; ++k) {
            const WrittenQuantity& bare = k == 0 ? x : y;
            const WrittenQuantity& other = k == 0 ? y : x;
            if (!bare.unit.empty() || other.unit.empty() || bare.value == 0.0) continue;
            const std::string text(trimmed(items[k].node.Scalar()));
            warn(items[k], fmt::format("{} has no unit beside {}: a bare number is SI, so this is {:g} {} (write "
                                       "{} if that is meant)",
                                       echoed(text), echoed(trimmed(items[1 - k].node.Scalar())), bare.value,
                                       siUnit(expected), echoed(fmt::format("{} {}", text, other.unit))));
        }
        return Vec2(x.value, y.value);
    }

    /// How a point is given: [x, y] or a construction from other points (docs/model-format.md,
    /// "Points by construction").
    struct Construction {
        enum class Kind { given, circles, line, polar };
        Kind kind = Kind::given;
        Vec2 given{0.0, 0.0};
        std::vector<std::pair<PointId, Item>> from;  ///< the points it is built from, with their items
        std::array<double, 2> distances{};           ///< circles: the two radii; line, polar: [distance]
        std::optional<Item> distancesItem;
        double angle = 0.0;
        bool left = true;
    };

    Construction readConstruction(const Item& item)
    {
        Construction c;
        if (item.node.IsSequence()) {
            c.given = pairWithUnits(item, Quantity::length, "[x, y]");
            return c;
        }
        constexpr std::string_view kForms =
            "[x, y], or a construction: {from: [A, B], distances: [dA, dB], side: left}, {on: [A, B], distance: d} "
            "or {from: A, distance: d, angle: a}";
        if (!item.node.IsMap()) Reader::fail(item, fmt::format("expected {}, got {}", kForms, describe(item.node)));
        const Fields f(reader_, item, kForms);
        f.allowOnly(kConstructionKeys);
        const auto names = [&](const Item& list) {
            for (const Item& end : reader_.list(list, 2, "two point names [A, B]"))
                c.from.emplace_back(points_.resolve(end), end);
        };
        if (const Item* on = f.get("on")) {
            f.allowOnlyFor(strings({"on", "distance"}), "a point on a line", "on: [A, B] and distance: d from A");
            c.kind = Construction::Kind::line;
            names(*on);
            c.distancesItem = f.require("distance", "from the line's first point, towards its second");
            c.distances[0] = Reader::quantity(*c.distancesItem, Quantity::length);
            return c;
        }
        const Item* from = f.get("from");
        if (from == nullptr)
            throw ModelError(item.where, item.path,
                             fmt::format("expected {}, got a map without 'from' or 'on'", kForms));
        if (from->node.IsSequence()) {
            f.allowOnlyFor(strings({"from", "distances", "side"}), "a point at distances from two points",
                           "from: [A, B], distances: [dA, dB] and side: left or right");
            c.kind = Construction::Kind::circles;
            names(*from);
            c.distancesItem = f.require("distances", "its distances from the two points: [dA, dB]");
            const std::vector<Item> radii = reader_.list(*c.distancesItem, 2, "two lengths [dA, dB]");
            for (int k = 0; k < 2; ++k) {
                c.distances[k] = Reader::quantity(radii[k], Quantity::length);
                if (!(c.distances[k] > 0.0))
                    Reader::fail(radii[k], fmt::format("must be positive, got {}", echoed(radii[k].node.Scalar())));
            }
            const Item& side = f.require("side", "left or right of the line from the first point to the second");
            c.left = Reader::choice(side, "side", strings({"left", "right"})) == 0;
            return c;
        }
        f.allowOnlyFor(strings({"from", "distance", "angle"}), "a point at a distance and angle from a point",
                       "from: A, distance: d and angle: a");
        c.kind = Construction::Kind::polar;
        c.from.emplace_back(points_.resolve(*from), *from);
        c.distancesItem = f.require("distance", "from the point");
        c.distances[0] = Reader::quantity(*c.distancesItem, Quantity::length);
        c.angle = angle(f.require("angle", "the direction from the point, counter-clockwise from the x axis"));
        return c;
    }

    /// The position of a construction whose points are placed.
    Vec2 place(const Construction& c, const Item& item) const
    {
        const auto at = [&](std::size_t k) { return spec_.points[c.from[k].first.index()].position; };
        const auto name = [&](std::size_t k) { return echoed(spec_.points[c.from[k].first.index()].name); };
        switch (c.kind) {
        case Construction::Kind::given: return c.given;
        case Construction::Kind::polar: return at(0) + c.distances[0] * Vec2(std::cos(c.angle), std::sin(c.angle));
        case Construction::Kind::line: {
            const Vec2 along = at(1) - at(0);
            if (c.from[0].first == c.from[1].first)
                Reader::fail(c.from[1].second, fmt::format("names point {} twice: a line needs two points", name(0)));
            if (!(along.norm() > 0.0))
                Reader::fail(c.from[1].second,
                             fmt::format("points {} and {} coincide: they give no line", name(0), name(1)));
            return at(0) + c.distances[0] * along / along.norm();
        }
        case Construction::Kind::circles: {
            // Two circles about A (radius rA) and B (rB), d = |AB|: the foot of the common chord
            // lies a = (rA² − rB² + d²) / 2d from A along AB, the points h = √(rA² − a²) either side.
            const Vec2 ab = at(1) - at(0);
            const double d = ab.norm(), rA = c.distances[0], rB = c.distances[1];
            if (c.from[0].first == c.from[1].first)
                Reader::fail(c.from[1].second,
                             fmt::format("names point {} twice: the construction needs two points", name(0)));
            if (!(d > 0.0))
                Reader::fail(c.from[1].second,
                             fmt::format("points {} and {} coincide: circles about one centre do not meet in a point",
                                         name(0), name(1)));
            const double a = (rA * rA - rB * rB + d * d) / (2.0 * d);
            double h2 = rA * rA - a * a;
            const double tolerance = 1e-12 * (rA + rB + d) * (rA + rB + d);  // tangent circles: one point
            if (h2 < -tolerance) {
                const bool apart = d > rA + rB;
                Reader::fail(*c.distancesItem,
                             fmt::format("the circles of radius {:.6g} m about {} and {:.6g} m about {} do not meet: "
                                         "the points are {:.6g} m apart, {} than {} = {:.6g} m",
                                         rA, name(0), rB, name(1), d, apart ? "more" : "less",
                                         apart ? "dA + dB" : "|dA − dB|", apart ? rA + rB : std::abs(rA - rB)));
            }
            h2 = std::max(h2, 0.0);
            const Vec2 e = ab / d;
            return at(0) + a * e + (c.left ? 1.0 : -1.0) * std::sqrt(h2) * perp(e);
        }
        }
        Reader::fail(item, "unknown construction");
    }

    void readPoints(const Item& section)
    {
        limitEntries(section, "point");
        const Fields fields(reader_, section, "of point names to [x, y]");
        if (fields.entries().empty()) Reader::fail(section, "no points (expected name: [x, y] entries)");
        for (const Entry& entry : fields.entries()) {
            spec_.points.push_back(Point{entry.key, Vec2::Zero(), entry.keyWhere});
            points_.add(entry.key);
        }
        // Constructions may name points given later: placed depth first, with an explicit
        // stack (a chain of 10⁵ constructions must not overflow the call stack).
        enum class State : std::uint8_t { unread, reading, placed };
        const std::size_t n = fields.entries().size();
        std::vector<State> state(n, State::unread);
        std::vector<Construction> constructions(n);
        std::vector<std::uint32_t> stack;
        for (std::uint32_t first = 0; first < n; ++first) {
            if (state[first] != State::unread) continue;
            constructions[first] = readConstruction(fields.entries()[first].value);
            state[first] = State::reading;
            stack.push_back(first);
            while (!stack.empty()) {
                const std::uint32_t top = stack.back();
                const Construction& c = constructions[top];
                bool waiting = false;
                for (const auto& [id, reference] : c.from) {
                    const std::uint32_t next = id.index();
                    if (state[next] == State::placed) continue;
                    if (state[next] == State::reading) {
                        std::string loop;
                        for (auto it = std::find(stack.begin(), stack.end(), next); it != stack.end(); ++it)
                            loop += pathName(spec_.points[*it].name) + " → ";
                        Reader::fail(reference, fmt::format("the constructions go round in a loop: {}{} (a point "
                                                            "cannot be built from itself)",
                                                            loop, pathName(spec_.points[next].name)));
                    }
                    constructions[next] = readConstruction(fields.entries()[next].value);
                    state[next] = State::reading;
                    stack.push_back(next);
                    waiting = true;
                    break;
                }
                if (waiting) continue;
                Point& point = spec_.points[top];
                point.position = place(c, fields.entries()[top].value);
                point.constructed = c.kind != Construction::Kind::given;
                state[top] = State::placed;
                stack.pop_back();
            }
        }
    }

    void readLinks(const Item& section)
    {
        limitEntries(section, "link", section.node.IsMap() && std::as_const(section.node)["ground"] ? 0 : 1);
        const Fields fields(reader_, section, "of link names to {points: [...]}");
        Link ground;
        ground.name = "ground";
        ground.where = section.where;
        spec_.links.push_back(ground);
        links_.add("ground");
        for (const Entry& entry : fields.entries()) {
            if (entry.key == "ground") continue;
            spec_.links.push_back(Link{});
            links_.add(entry.key);
        }
        if (spec_.links.size() == 1) Reader::fail(section, "no moving links (expected name: {points: [...]} entries)");

        std::uint32_t next = 1;
        for (const Entry& entry : fields.entries()) {
            Link& link = entry.key == "ground" ? spec_.links[0] : spec_.links[next++];
            link.name = entry.key;
            link.where = entry.keyWhere;
            readLink(link, entry.value, entry.key == "ground");
        }
    }

    void readLink(Link& link, const Item& item, bool isGround)
    {
        const Fields fields(reader_, item, "{points: [...], mass: ...}");
        fields.allowOnly(kLinkKeys);
        const Item* pointList =
            isGround ? fields.get("points") : &fields.require("points", "the link's points, e.g. points: [O, P]");
        if (pointList)
            for (const Item& p : reader_.list(*pointList, "of point names, e.g. [O, P]"))
                link.points.push_back(points_.resolve(p));
        if (const Item* line = fields.get("line")) {
            if (isGround) Reader::fail(*line, "ground's line is the x axis and cannot be set");
            const std::vector<Item> ends = reader_.list(*line, 2, "two point names [X, Y]");
            link.line = std::array<PointId, 2>{points_.resolve(ends[0]), points_.resolve(ends[1])};
        }

        const Item* mass = fields.get("mass");
        const Item* com = fields.get("com");
        const Item* inertia = fields.get("inertia");
        if (isGround) {
            for (const Item* given : {mass, com, inertia})
                if (given) Reader::fail(*given, "ground cannot have a mass (it does not move)");
            return;
        }
        if (!mass) {
            for (const Item* given : {com, inertia})
                if (given)
                    Reader::fail(*given, fmt::format("'{}' is given without 'mass' (give the mass too, or remove it)",
                                                     given == com ? "com" : "inertia"));
            return;
        }
        const double m = Reader::quantity(*mass, Quantity::mass);
        if (!(m > 0.0)) Reader::fail(*mass, fmt::format("must be positive, got {}", echoed(mass->node.Scalar())));
        if (com) {
            MassProperties properties{m, pairWithUnits(*com, Quantity::length, "[x, y]"), 0.0};
            if (inertia) {
                properties.inertia = Reader::quantity(*inertia, Quantity::inertia);
                if (properties.inertia < 0.0)
                    Reader::fail(*inertia, fmt::format("must be non-negative, got {}", echoed(inertia->node.Scalar())));
            }
            link.mass = properties;
            return;
        }
        if (inertia)
            Reader::fail(*inertia,
                         "an explicit inertia needs an explicit 'com' (give com, or remove inertia to "
                         "get a uniform body)");
        link.mass = uniformBody(m, link, fields);
    }

    /// `mass` alone: a uniform body over the link's points (docs/model-format.md, "Mass").
    MassProperties uniformBody(double mass, const Link& link, const Fields& fields) const
    {
        std::vector<Vec2> corners;
        for (PointId p : link.points) corners.push_back(spec_.points[p.index()].position);
        if (corners.empty()) Reader::fail(*fields.get("mass"), "a link with a mass needs points");
        const UniformBody body = dyad::uniformBody(mass, corners);
        if (body.crossingEdges) {
            const auto [i, j] = *body.crossingEdges;
            const std::size_t n = corners.size();
            const auto nameOf = [&](std::size_t k) { return spec_.points[link.points[k % n].index()].name; };
            Reader::fail(*fields.get("points"),
                         crossingOutlineProblem(nameOf(i), nameOf(i + 1), nameOf(j), nameOf(j + 1)));
        }
        return body.properties;
    }

    void readJoints(const Item& section)
    {
        limitEntries(section, "joint");
        const Fields fields(reader_, section, "of joint names to {type: ..., links: [A, B]}");
        if (fields.entries().empty()) Reader::fail(section, "no joints (expected name: {type: ..., links: [A, B]})");
        for (const Entry& entry : fields.entries()) joints_.add(entry.key);
        for (const Entry& entry : fields.entries()) {
            const Fields joint(reader_, entry.value, "{type: revolute, links: [A, B]}");
            joint.allowOnly(kJointKeys);
            Joint j;
            j.name = entry.key;
            j.where = entry.keyWhere;
            constexpr std::array types{JointType::revolute, JointType::prismatic, JointType::slot};
            j.type = types.at(
                Reader::choice(joint.require("type", "revolute, prismatic or slot"), "joint type", kJointTypes));
            if (j.type == JointType::revolute) joint.allowOnlyFor(strings({"type", "links", "at"}), "a revolute joint");
            const std::vector<Item> pair = reader_.list(joint.require("links", "the two links it joins: links: [A, B]"),
                                                        2, "two link names [A, B]");
            j.links = {links_.resolve(pair[0]), links_.resolve(pair[1])};
            if (const Item* at = joint.get("at")) {
                j.at = points_.resolve(*at);
            }
            else if (const auto p = points_.find(entry.key)) {
                j.at = *p;
            }
            else {
                const Item here{entry.value.node, entry.value.path, entry.keyWhere};
                Reader::fail(here, fmt::format("{}; a joint stands at the point of its name unless 'at:' names one",
                                               points_.unknown(entry.key)));
            }
            if (j.type != JointType::revolute) {
                const Item& axis = joint.require(
                    "axis", fmt::format("a {} joint needs an axis: [dx, dy] or an angle", toString(j.type)));
                j.axis = readDirection(axis, "axis");
            }
            spec_.joints.push_back(j);
        }
    }

    /// A direction: [dx, dy] (plain numbers) or an angle ("30 deg"; bare: radians). Unit length.
    Vec2 readDirection(const Item& item, std::string_view what)
    {
        Vec2 v;
        if (item.node.IsScalar()) {
            const double a = angle(item);
            v = Vec2(std::cos(a), std::sin(a));
        }
        else {
            v = reader_.pair(item, Quantity::number, "[dx, dy] (or an angle)");
        }
        if (!(v.norm() > 0.0)) Reader::fail(item, fmt::format("the {} must be a non-zero vector", what));
        return v.normalized();
    }

    void readActuators(const Item& section)
    {
        limitEntries(section, "actuator");
        const Fields fields(reader_, section, "of actuator names to {type: ..., ...}");
        actuatorsWhere_ = section.where;
        if (fields.entries().empty()) Reader::fail(section, "no actuators (expected name: {type: angle, joint: J})");
        for (const Entry& entry : fields.entries()) actuators_.add(entry.key);
        for (const Entry& entry : fields.entries()) {
            const Fields f(reader_, entry.value, "{type: ..., ...}");
            f.allowOnly(kActuatorKeys);
            Actuator a;
            a.name = entry.key;
            a.where = entry.keyWhere;
            a.type = actuatorTypeAt(
                Reader::choice(f.require("type", alternatives(kActuatorTypes)), "actuator type", kActuatorTypes));
            const bool vowel = a.type == ActuatorType::angle || a.type == ActuatorType::orientation;
            const std::string owner = fmt::format("{} {} actuator", vowel ? "an" : "a", toString(a.type));
            switch (a.type) {
            case ActuatorType::angle:
            case ActuatorType::slide: {
                f.allowOnlyFor(strings({"type", "joint"}), owner);
                const JointType wanted = a.type == ActuatorType::angle ? JointType::revolute : JointType::prismatic;
                const Item& joint = f.require("joint", fmt::format("the {} joint it drives", toString(wanted)));
                a.joint = joints_.resolve(joint);
                const Joint& j = spec_.joints[a.joint.index()];
                if (j.type != wanted)  // the same words as the Mechanism constructor's check
                    Reader::fail(joint, fmt::format("{} is a {} joint; {} {} actuator needs a {} joint", echoed(j.name),
                                                    toString(j.type), a.type == ActuatorType::angle ? "an" : "a",
                                                    toString(a.type), toString(wanted)));
                break;
            }
            case ActuatorType::orientation:
            case ActuatorType::torque:
                f.allowOnlyFor(strings({"type", "link"}), owner);
                a.link = links_.resolve(f.require("link", "the link it acts on"));
                break;
            case ActuatorType::distance: {
                f.allowOnlyFor(strings({"type", "points", "links"}), owner);
                const std::vector<Item> ends = reader_.list(f.require("points", "its two end points: points: [X, Y]"),
                                                            2, "two point names [X, Y]");
                a.points = {points_.resolve(ends[0]), points_.resolve(ends[1])};
                if (const Item* on = f.get("links")) {
                    const std::vector<Item> bodies = reader_.list(*on, 2, "two link names [A, B]");
                    a.links = {links_.resolve(bodies[0]), links_.resolve(bodies[1])};
                }
                else {
                    for (int k = 0; k < 2; ++k) a.links[k] = firstLinkWith(a.points[k], ends[k]);
                }
                break;
            }
            case ActuatorType::force: {
                f.allowOnlyFor(strings({"type", "link", "at", "direction", "along", "normal_to"}), owner);
                a.link = links_.resolve(f.require("link", "the link it pushes"));
                a.at = points_.resolve(f.require("at", "the point where it pushes"));
                std::vector<std::string> given;
                for (const char* key : {"direction", "along", "normal_to"})
                    if (f.get(key)) given.push_back(fmt::format("'{}'", key));
                if (given.empty())
                    throw ModelError(f.item().where, f.item().path,
                                     "a force actuator needs one of 'direction', 'along' or 'normal_to'");
                if (given.size() > 1)
                    throw ModelError(f.item().where, f.item().path,
                                     fmt::format("give only one of 'direction', 'along' and 'normal_to' (found {})",
                                                 alternatives(given, "and")));
                if (const Item* direction = f.get("direction")) {
                    a.directionMode = DirectionMode::fixed;
                    a.direction = readDirection(*direction, "direction");
                }
                else {
                    const Item& points = f.get("along") ? *f.get("along") : *f.get("normal_to");
                    a.directionMode = f.get("along") ? DirectionMode::along : DirectionMode::normalTo;
                    const std::vector<Item> ends = reader_.list(points, 2, "two point names [X, Y]");
                    a.points = {points_.resolve(ends[0]), points_.resolve(ends[1])};
                }
                break;
            }
            }
            spec_.actuators.push_back(a);
        }
    }

    static ActuatorType actuatorTypeAt(std::size_t index)
    {
        constexpr std::array types{ActuatorType::angle, ActuatorType::orientation, ActuatorType::distance,
                                   ActuatorType::slide, ActuatorType::force,       ActuatorType::torque};
        return types.at(index);
    }

    /// The first link in file order (ground first) that lists point p.
    LinkId firstLinkWith(PointId p, const Item& where)
    {
        if (firstLinkOfPoint_.empty()) {  // built once: a scan per actuator would be links × actuators
            firstLinkOfPoint_.assign(spec_.points.size(), std::nullopt);
            for (std::uint32_t l = 0; l < spec_.links.size(); ++l)
                for (const PointId q : spec_.links[l].points)
                    if (!firstLinkOfPoint_[q.index()]) firstLinkOfPoint_[q.index()] = LinkId{l};
        }
        if (const std::optional<LinkId> first = firstLinkOfPoint_.at(p.index())) return *first;
        Reader::fail(where, fmt::format("point {} is on no link (list it in a link's points, or give 'links:')",
                                        echoed(spec_.points[p.index()].name)));
    }

    void readLoads(const Item& section)
    {
        if (section.node.IsNull()) return;
        if (section.node.IsSequence() && section.node.size() > kMaxElements)
            requireWithinElementLimit(section.node.size(), "load",
                                      reader_.locate(std::as_const(section.node)[kMaxElements], section.where),
                                      fmt::format("{}[{}]", section.path, kMaxElements));
        const std::vector<Item> items =
            reader_.list(section, "of loads, e.g. - {type: force, link: L, at: P, value: [0, -10]}");
        for (const Item& item : items) {
            const Fields f(reader_, item, "{type: force | torque | spring, ...}");
            f.allowOnly(kLoadKeys);
            Load load;
            load.where = item.where;
            constexpr std::array types{LoadType::force, LoadType::torque, LoadType::spring};
            load.type = types.at(Reader::choice(f.require("type", "force, torque or spring"), "load type", kLoadTypes));
            switch (load.type) {
            case LoadType::force: {
                f.allowOnlyFor(strings({"type", "link", "at", "value", "frame"}), "a force load");
                load.link = links_.resolve(f.require("link", "the link it acts on"));
                load.at = points_.resolve(f.require("at", "the point where it acts"));
                load.value = pairWithUnits(f.require("value", "[fx, fy]"), Quantity::force, "[fx, fy]");
                if (const Item* frame = f.get("frame"))
                    load.followsLink = Reader::choice(*frame, "frame", strings({"ground", "link"})) == 1;
                break;
            }
            case LoadType::torque:
                f.allowOnlyFor(strings({"type", "link", "value"}), "a torque load");
                load.link = links_.resolve(f.require("link", "the link it acts on"));
                load.torque = Reader::quantity(f.require("value", "the torque, CCW positive"), Quantity::torque);
                break;
            case LoadType::spring: {
                f.allowOnlyFor(strings({"type", "links", "points", "stiffness", "rest_length", "damping"}), "a spring");
                const std::vector<Item> bodies = reader_.list(
                    f.require("links", "the two links it joins: links: [A, B]"), 2, "two link names [A, B]");
                load.links = {links_.resolve(bodies[0]), links_.resolve(bodies[1])};
                const std::vector<Item> ends =
                    reader_.list(f.require("points", "its end points, one on each link: points: [X, Y]"), 2,
                                 "two point names [X, Y]");
                load.points = {points_.resolve(ends[0]), points_.resolve(ends[1])};
                load.stiffness = nonNegative(f.require("stiffness", "in N/m"), Quantity::stiffness);
                load.restLength = nonNegative(f.require("rest_length", "the unstretched length"), Quantity::length);
                if (const Item* damping = f.get("damping")) load.damping = nonNegative(*damping, Quantity::damping);
                break;
            }
            }
            spec_.loads.push_back(load);
        }
    }

    static double nonNegative(const Item& item, Quantity quantity)
    {
        const double value = Reader::quantity(item, quantity);
        if (value < 0.0) Reader::fail(item, fmt::format("must be non-negative, got {}", echoed(item.node.Scalar())));
        return value;
    }

    void readMotion(const Item& section)
    {
        const Fields f(reader_, section, "{by: ..., from: ..., to: ..., steps: ...}");
        spec_.motion.where = section.where;
        std::vector<std::string> keys = kDriverKeys;
        keys.push_back("steps");
        keys.push_back("drivers");
        f.allowOnly(keys);
        stepsWhere_ = section.where;
        if (const Item* steps = f.get("steps")) {
            spec_.motion.steps = readSteps(*steps);
            stepsWhere_ = steps->where;
        }
        if (const Item* drivers = f.get("drivers")) {
            if (f.get("by"))
                throw ModelError(f.find("by")->keyWhere, section.path,
                                 "give either 'by' (one driver) or 'drivers' (a list, one per degree of freedom), not "
                                 "both");
            f.allowOnlyFor(strings({"steps", "drivers"}), "a motion with 'drivers'",
                           "give by, from, to, speed and acceleration in each driver");
            const std::vector<Item> items = reader_.list(*drivers, "of drivers, e.g. - {by: motor, from: 0, to: 1}");
            if (items.empty()) Reader::fail(*drivers, "no drivers (expected at least one {by: ..., from: ...})");
            for (const Item& item : items) {
                const Fields driver(reader_, item, "{by: ..., from: ..., to: ...}");
                driver.allowOnly(kDriverKeys);
                spec_.motion.drivers.push_back(readDriver(driver));
            }
        }
        else {
            spec_.motion.drivers.push_back(readDriver(f));
        }
    }

    static int readSteps(const Item& item)
    {
        const std::string text = item.node.IsScalar() ? item.node.Scalar() : std::string();
        long long value = 0;
        const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
        if (!item.node.IsScalar() || error != std::errc{} || end != text.data() + text.size() || value < 1 ||
            value > kMaxSteps)
            Reader::fail(item, fmt::format("expected a whole number of steps from 1 to {}, got {}", kMaxSteps,
                                           describe(item.node)));
        return static_cast<int>(value);
    }

    Driver readDriver(const Fields& f)
    {
        Driver driver;
        const Item& by = f.require("by", "the actuator whose coordinate prescribes the motion");
        driver.actuator = actuators_.resolve(by);
        driver.where = by.where;
        const Actuator& a = spec_.actuators[driver.actuator.index()];
        if (!a.hasCoordinate())  // the same words as the Mechanism constructor's check
            Reader::fail(by, fmt::format("actuator {} is a {} actuator and has no coordinate to prescribe; "
                                         "prescribe an angle, orientation, distance or slide",
                                         echoed(a.name), toString(a.type)));
        const bool angular = a.type == ActuatorType::angle || a.type == ActuatorType::orientation;
        const auto coordinate = [&](const Item& item, std::string& unit) {
            if (angular) return angle(item, &unit);
            const WrittenQuantity value = Reader::written(item, Quantity::length);
            unit = value.unit;
            return value.value;
        };
        const auto rate = [&](const Item& item, Quantity quantity, std::string& unit) {
            const WrittenQuantity value = Reader::written(item, quantity);
            unit = value.unit;
            return value.value;
        };
        const Item& from = f.require("from", angular ? "the starting angle" : "the starting length");
        driver.from = coordinate(from, driver.fromUnit);
        driver.fromWhere = from.where;
        driver.fromElement = from.path;
        driver.to = driver.from;
        driver.toUnit = driver.fromUnit;
        if (const Item* to = f.get("to")) driver.to = coordinate(*to, driver.toUnit);
        if (const Item* speed = f.get("speed"))
            driver.speed = rate(*speed, angular ? Quantity::angularSpeed : Quantity::linearSpeed, driver.speedUnit);
        if (const Item* acceleration = f.get("acceleration"))
            driver.acceleration =
                rate(*acceleration, angular ? Quantity::angularAcceleration : Quantity::linearAcceleration,
                     driver.accelerationUnit);
        return driver;
    }

    Reader reader_;
    MechanismSpec spec_;
    NameTable<PointId> points_{"point"};
    NameTable<LinkId> links_{"link"};
    NameTable<JointId> joints_{"joint"};
    NameTable<ActuatorId> actuators_{"actuator"};
    std::vector<std::optional<LinkId>> firstLinkOfPoint_;  ///< by PointId, for firstLinkWith

public:
    SourceLocation actuatorsWhere_;  ///< the actuators section, for the analysis budget
    SourceLocation stepsWhere_;      ///< motion.steps (or the motion when it has none)
};

/// Rejects what is not text before yaml-cpp sees it (it would guess UTF-16/32 from NUL
/// bytes and read garbage as a scalar): NUL and control bytes, invalid UTF-8.
void checkText(const std::string& text, const std::string& file)
{
    int line = 1, column = 1;
    for (std::size_t i = 0; i < text.size();) {
        const auto byte = static_cast<unsigned char>(text[i]);
        std::size_t length = 1;
        bool valid = true;
        if (byte < 0x80) {
            valid = byte >= 0x20 || byte == '\t' || byte == '\n' || byte == '\r';
            if (byte == 0x7f) valid = false;
        }
        else {
            length = (byte >> 5) == 0x6 ? 2 : (byte >> 4) == 0xe ? 3 : (byte >> 3) == 0x1e ? 4 : 0;
            valid = length != 0 && i + length <= text.size() && byte != 0xc0 && byte != 0xc1 && byte < 0xf5;
            for (std::size_t k = 1; valid && k < length; ++k)
                valid = (static_cast<unsigned char>(text[i + k]) & 0xc0) == 0x80;
            if (!valid) length = 1;
        }
        if (!valid)
            throw ModelError(SourceLocation{file, line, column}, "",
                             fmt::format("not a text file: byte 0x{:02x} is not {} (a model file is YAML or JSON "
                                         "text in UTF-8)",
                                         byte, byte < 0x80 ? "printable text" : "valid UTF-8"));
        if (byte == '\n') {
            ++line;
            column = 1;
        }
        else {
            column += static_cast<int>(length);  // columns count bytes, as yaml-cpp's marks do
        }
        i += length;
    }
}

/// The memory the analysis would keep (it stores every step) must stay within
/// kAnalysisMemoryBudget: first what does not depend on the steps, then the steps.
void requireWithinAnalysisBudget(const Mechanism& m, const SourceLocation& actuatorsWhere,
                                 const SourceLocation& stepsWhere)
{
    const AnalysisFootprint footprint = analysisFootprint(m);
    const auto steps = static_cast<std::uint64_t>(m.motion().steps);
    const std::string budget =
        fmt::format("the {} memory budget for the stored analysis", bytesText(kAnalysisMemoryBudget));
    if (footprint.total(1) > kAnalysisMemoryBudget)
        throw ModelError(actuatorsWhere, "actuators",
                         fmt::format("{} actuator sets × {} joints: their plans and pairwise comparisons would take "
                                     "≈ {}, over {} (fewer actuators, or a smaller model)",
                                     thousands(footprint.actuatorSets), thousands(m.joints().size()),
                                     bytesText(footprint.total(1)), budget));
    if (footprint.total(steps) > kAnalysisMemoryBudget) {
        const std::uint64_t allowed = (kAnalysisMemoryBudget - footprint.fixed) / footprint.perStep;
        throw ModelError(stepsWhere, "motion.steps",
                         fmt::format("{} steps × {} bytes per step ({} links, {} joints, {} actuator sets) ≈ {}, "
                                     "over {}; this model allows at most {} steps",
                                     thousands(steps), thousands(footprint.perStep), thousands(m.links().size()),
                                     thousands(m.joints().size()), thousands(footprint.actuatorSets),
                                     bytesText(footprint.total(steps)), budget, thousands(allowed)));
    }
}

/// Listens to the parser only to see where each document starts.
class DocumentCounter : public YAML::EventHandler {
public:
    std::vector<YAML::Mark> starts;
    void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
    void OnDocumentEnd() override {}
    void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
    void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
    void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
    void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
    void OnSequenceEnd() override {}
    void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
    void OnMapEnd() override {}
};

SourceLocation at(const std::string& file, const YAML::Mark& mark)
{
    if (mark.is_null()) return SourceLocation{file, 0, 0};
    return SourceLocation{file, mark.line + 1, mark.column + 1};
}

std::optional<SourceLocation> tabIndentation(const std::string& text, int lastLine, const std::string& file);

/// Parses the one YAML document of the text. Documents are first counted with a bounded
/// loop: yaml-cpp 0.7's LoadAll() never returns when a document starts with a stray token
/// such as ',' (its parser returns the same empty document again and again without moving
/// on; jbeder/yaml-cpp#1040), which shows here as a document starting where the previous one did.
Node parseSingleDocument(const std::string& text, const std::string& file)
{
    try {
        std::istringstream stream(text);
        YAML::Parser parser(stream);
        DocumentCounter counter;
        while (counter.starts.size() < 3 && parser.HandleNextDocument(counter)) {
            const std::size_t n = counter.starts.size();
            if (n >= 2 && counter.starts[n - 1].pos == counter.starts[n - 2].pos) {
                const YAML::Mark& stuck = counter.starts[n - 1];
                const std::size_t pos = static_cast<std::size_t>(std::max(stuck.pos, 0));
                throw ModelError(at(file, stuck), "",
                                 pos < text.size() ? fmt::format("YAML syntax error: unexpected '{}'", text[pos])
                                                   : std::string("YAML syntax error"));
            }
        }
        if (counter.starts.size() > 1)
            throw ModelError(at(file, counter.starts[1]), "",
                             "a model file holds one YAML document, this is a second one");
        return YAML::Load(text);
    }
    catch (const YAML::DeepRecursion& e) {
        throw ModelError(at(file, e.mark), "", fmt::format("YAML nested too deeply ({} levels)", e.depth()));
    }
    catch (const YAML::ParserException& e) {
        if (const std::optional<SourceLocation> tab = tabIndentation(text, e.mark.line + 1, file))
            throw ModelError(*tab, "", "tab character in indentation; YAML indents with spaces");
        throw ModelError(at(file, e.mark), "", fmt::format("YAML syntax error: {}", e.msg));
    }
    catch (const YAML::Exception& e) {
        throw ModelError(SourceLocation{file, 0, 0}, "", fmt::format("cannot read the YAML: {}", e.msg));
    }
}

/// The 1-based line and column (in bytes) of a byte offset of the text.
SourceLocation locationOf(const std::string& text, std::size_t offset, const std::string& file)
{
    offset = std::min(offset, text.empty() ? 0 : text.size() - 1);
    int line = 1, column = 1;
    for (std::size_t i = 0; i < offset; ++i) {
        if (text[i] == '\n') {
            ++line;
            column = 1;
        }
        else {
            ++column;
        }
    }
    return SourceLocation{file, line, column};
}

/// Listens to nlohmann's strict JSON parser only for its first error.
class JsonErrorCatcher : public nlohmann::json_sax<nlohmann::json> {
public:
    std::optional<std::pair<std::size_t, std::string>> error;  ///< bytes read, nlohmann's message

    bool null() override { return true; }
    bool boolean(bool) override { return true; }
    bool number_integer(number_integer_t) override { return true; }
    bool number_unsigned(number_unsigned_t) override { return true; }
    bool number_float(number_float_t, const string_t&) override { return true; }
    bool string(string_t&) override { return true; }
    bool binary(binary_t&) override { return true; }
    bool start_object(std::size_t) override { return true; }
    bool key(string_t&) override { return true; }
    bool end_object() override { return true; }
    bool start_array(std::size_t) override { return true; }
    bool end_array() override { return true; }
    bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception& e) override
    {
        error.emplace(position, e.what());
        return false;
    }
};

/// A `.json` file is strict JSON (RFC 8259): nlohmann's parser checks it first, and its
/// first error is reported in JSON terms at the character where it stands; the content is
/// then read like YAML (JSON is YAML), with the same checks and locations.
void requireStrictJson(const std::string& text, const std::string& file)
{
    JsonErrorCatcher catcher;
    nlohmann::json::sax_parse(text, &catcher);
    if (!catcher.error) return;
    const auto [read, what] = *catcher.error;
    const std::size_t offset = read == 0 ? 0 : read - 1;  // the last character read: the offending one
    const auto previous = [&](std::size_t at) -> std::optional<std::size_t> {  // before `at`, past whitespace
        while (at > 0) {
            --at;
            if (text[at] != ' ' && text[at] != '\t' && text[at] != '\n' && text[at] != '\r') return at;
        }
        return std::nullopt;
    };
    const char found = offset < text.size() ? text[offset] : '\0';
    const std::optional<std::size_t> before = previous(offset);
    if ((found == '}' || found == ']') && before && text[*before] == ',')
        throw ModelError(locationOf(text, *before, file), "",
                         fmt::format("JSON syntax error: a comma before '{}' (JSON allows no comma after the last {})",
                                     found, found == '}' ? "member of an object" : "element of an array"));
    if (found == ',' && before && text[*before] == ',')
        throw ModelError(locationOf(text, offset, file), "",
                         "JSON syntax error: two commas in a row (a value is missing between them)");
    if (found == ',' && before && (text[*before] == '[' || text[*before] == '{'))
        throw ModelError(
            locationOf(text, offset, file), "",
            fmt::format("JSON syntax error: a comma right after '{}' (a value is missing before it)", text[*before]));
    // nlohmann's words: "[json.exception.parse_error.101] parse error at line 1, column 9:
    // syntax error while parsing object key - unexpected '}'; expected string literal".
    std::string detail = what;
    if (const std::size_t column = detail.find(", column "); column != std::string::npos)
        detail = detail.substr(detail.find(": ", column) + 2);
    else if (const std::size_t tag = detail.find("] "); tag != std::string::npos)
        detail = detail.substr(tag + 2);
    if (const std::size_t echo = detail.find("; last read: "); echo != std::string::npos) {
        const std::size_t expected = detail.find("; expected ", echo + 1);
        detail.erase(echo, expected == std::string::npos ? std::string::npos : expected - echo);
    }
    if (detail.rfind("syntax error ", 0) == 0) detail = detail.substr(std::string_view("syntax error ").size());
    if (const std::size_t dash = detail.find(" - "); dash != std::string::npos) detail.replace(dash, 3, ": ");
    if (detail.rfind("number overflow parsing ", 0) == 0)
        detail = fmt::format("a number too large for a double: {}", echoed(detail.substr(25, detail.size() - 26)));
    if (found == '#' ||
        (found == '/' && offset + 1 < text.size() && (text[offset + 1] == '/' || text[offset + 1] == '*')))
        detail = "JSON has no comments (a file named .yaml may have '#' comments)";
    throw ModelError(locationOf(text, offset, file), "",
                     fmt::format("JSON syntax error{}{}", detail.rfind("while ", 0) == 0 ? " " : ": ", detail));
}

bool isJsonFile(const std::string& file)
{
    std::string extension = std::filesystem::path(file).extension().string();
    for (char& c : extension) c = lowerAscii(c);
    return extension == ".json";
}

/// yaml-cpp reports a tab in the indentation as whatever it could not parse next ("end of
/// map not found", "illegal map value"): the first line up to the error that is indented
/// with a tab is the likely cause.
std::optional<SourceLocation> tabIndentation(const std::string& text, int lastLine, const std::string& file)
{
    int line = 1;
    for (std::size_t start = 0; start < text.size() && line <= lastLine; ++line) {
        const std::size_t end = std::min(text.find('\n', start), text.size());
        std::size_t i = start;
        std::optional<std::size_t> tab;
        while (i < end && (text[i] == ' ' || text[i] == '\t')) {
            if (text[i] == '\t' && !tab) tab = i;
            ++i;
        }
        const bool content = i < end && text[i] != '#' && text[i] != '\r';
        if (tab && content) return SourceLocation{file, line, static_cast<int>(*tab - start) + 1};
        start = end + 1;
    }
    return std::nullopt;
}

Mechanism loadText(const std::string& text, const std::string& file, std::string defaultName)
{
    checkText(text, file);
    const bool json = isJsonFile(file);
    const bool blank = text.find_first_not_of(" \t\r\n") == std::string::npos;
    if (json && !blank) requireStrictJson(text, file);
    // Valid JSON has tabs only between tokens (a tab in a string is written \t), where they
    // are spaces to JSON; yaml-cpp takes a tab for indentation, so they become spaces, byte
    // for byte (the locations stay the same).
    std::string yamlText;
    if (json) {
        yamlText = text;
        std::replace(yamlText.begin(), yamlText.end(), '\t', ' ');
    }
    const Node document = parseSingleDocument(json ? yamlText : text, file);
    if (!document.IsDefined() || document.IsNull())
        throw ModelError(SourceLocation{file, 1, 1}, "",
                         "the file is empty (expected a map with points, links, joints, actuators and motion)");
    MechanismSpec spec;
    ModelReader reader(file, std::move(defaultName));
    try {
        spec = reader.read(document);
    }
    catch (const YAML::Exception& e) {  // a node access that should not fail: still a clean error
        throw ModelError(at(file, e.mark), "", fmt::format("cannot read the model: {}", e.msg));
    }
    logger()->debug("loaded model '{}' from {}: {} points, {} links, {} joints, {} actuators", spec.name, file,
                    spec.points.size(), spec.links.size(), spec.joints.size(), spec.actuators.size());
    Mechanism mechanism(std::move(spec));
    requireWithinAnalysisBudget(mechanism, reader.actuatorsWhere_, reader.stepsWhere_);
    for (const Warning& warning : mechanism.warnings()) logger()->warn("{}", toString(warning));
    return mechanism;
}

}  // namespace

AnalysisFootprint analysisFootprint(const Mechanism& m)
{
    // Mirrors the record of dynamics/include/dyad/dynamics/analysis.hpp (StepRecord: flat
    // arrays in blocks of steps, reserved once per block) with room to grow (64-bit
    // libstdc++; tests/test_load.cpp asserts the sizes are within these): a BodyState ≤ 128
    // bytes, a JointReaction ≤ 48, an optional<double> ≤ 16, an Outcome ≤ 96 (with ≤ 96 of
    // text where a step failed). In double (exact below 2^53), saturated: with 10^5
    // actuators and drivers the products exceed 64 bits.
    const auto block = [](double bytes) {  // a heap block: its size + 8 rounded up to 16, at least 32
        return bytes <= 0.0 ? 0.0 : std::max(32.0, std::ceil((bytes + 8) / 16) * 16);
    };
    const auto saturated = [](double bytes) {
        return bytes >= 1.8e19 ? std::numeric_limits<std::uint64_t>::max() : static_cast<std::uint64_t>(bytes);
    };
    const auto links = static_cast<double>(m.links().size());
    const auto joints = static_cast<double>(m.joints().size());
    const auto actuators = static_cast<double>(m.actuators().size());
    const double drivers = std::max(1.0, static_cast<double>(m.motion().drivers.size()));
    // Every actuator is a set of its own (1 DOF); n DOF: the motion's set and each other
    // actuator swapped in for each driver (dynamics/src/analysis.cpp, actuatorSets).
    const double sets =
        drivers == 1.0 ? std::max(1.0, actuators) : 1.0 + (actuators > drivers ? (actuators - drivers) * drivers : 0.0);
    const bool forces = m.analysis() != AnalysisMode::kinematic;
    constexpr double kFailedOutcome = 96 + 96;  // a failed step's Outcome and its text
    constexpr double kTrace = 48;               // the dead-point search's record of a set at a step

    // By step: the coordinates, the kinematic outcome's index, the bodies, the kinematics'
    // flag, a failure; by step and set: the outcome's index, the efforts and the converted
    // efforts (≤ drivers each), the rates (≤ drivers² each, twice: the rates solved on the
    // sweep's thread), the rates' flag, the rate conditioning, the residual, the reactions,
    // the dead-point trace, a failure.
    double perStep = 8 * drivers + 4 + 128 * links + 1 + kFailedOutcome;
    if (forces)
        perStep += sets * (4 + 2 * 16 * drivers + 2 * 8 * drivers * drivers + 2 + 8 + 16 + 48 * joints + kTrace +
                           kFailedOutcome);
    // By block of 256 steps: the record's 11 arrays and the block's share of the summaries
    // (per pair its count and differences by joint, per set its counts and extremes).
    const double pairs = sets * (sets - 1) / 2;
    perStep += (11 * 32 + (forces ? 8 * (pairs * (joints + 1) + 2 * sets) + 24 * sets * (drivers + 1) : 0.0)) / 256;
    // Plans (rows, groups, per link), conditioning and the force buffers of every set, the
    // motion plan, the sweep's data; in force modes the pair comparisons (per joint: the
    // measured difference and the predicted class).
    double fixed = (sets + 1) * (4096 + 1024 * links + 256 * joints) + 3 * (4096 + 1024 * (links + joints));
    if (forces) fixed += sets * (sets - 1) / 2 * (128 + block(8 * joints) + block(4 * joints));

    AnalysisFootprint f;
    f.actuatorSets = saturated(sets);
    f.perStep = saturated(perStep);
    f.fixed = saturated(fixed);
    return f;
}

Mechanism loadMechanism(const std::string& path)
{
    const SourceLocation file{path, 0, 0};
    std::error_code error;
    if (!std::filesystem::exists(path, error)) throw ModelError(file, "", "cannot open file (no such file)");
    if (std::filesystem::is_directory(path, error)) throw ModelError(file, "", "cannot open file (it is a directory)");
    const std::uintmax_t bytes = std::filesystem::file_size(path, error);
    if (!error && bytes > kMaxFileBytes)
        throw ModelError(SourceLocation{path, 1, 1}, "",
                         fmt::format("file too large ({} bytes; the limit is 16 MiB: yaml-cpp needs ≈ 100 bytes of "
                                     "memory per byte of text)",
                                     bytes));
    std::ifstream in(path, std::ios::binary);
    if (!in) throw ModelError(file, "", "cannot open file");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw ModelError(file, "", "cannot read file");
    return loadText(text.str(), path, std::filesystem::path(path).stem().string());
}

Mechanism loadMechanismFromString(const std::string& text, const std::string& sourceName)
{
    return loadText(text, sourceName, std::filesystem::path(sourceName).stem().string());
}

}  // namespace dyad
