#include "analysis_output.hpp"

#include <fmt/compile.h>
#include <fmt/format.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "format.hpp"

namespace dyad::cli {

namespace {

using nlohmann::ordered_json;
using Buffer = fmt::memory_buffer;

/// The buffer is written out once it holds this much (and at the end).
constexpr std::size_t kBlockSize = std::size_t{1} << 20;

void flushIfFull(std::ostream& out, Buffer& buffer)
{
    if (buffer.size() < kBlockSize) return;
    out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    buffer.clear();
}

void flush(std::ostream& out, Buffer& buffer)
{
    out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    buffer.clear();
}

void append(Buffer& buffer, std::string_view text) { buffer.append(text.data(), text.data() + text.size()); }

/// The moving link a point is reported on: the first moving link listing it.
std::optional<LinkId> carrier(const Mechanism& m, PointId p)
{
    for (std::uint32_t l = 1; l < m.links().size(); ++l)
        if (m.links()[l].hasPoint(p)) return LinkId{l};
    return std::nullopt;
}

/// The dead points of the analysis by set and step: [set][step] → the dead point at that
/// step, and the one between that step and the next (Analysis::deadPoints).
struct DeadPointIndex {
    std::vector<std::vector<const DeadPoint*>> at, afterStep;
    explicit DeadPointIndex(const Analysis& analysis)
        : at(analysis.sets.size(), std::vector<const DeadPoint*>(analysis.steps.size(), nullptr)), afterStep(at)
    {
        for (const DeadPoint& d : analysis.deadPoints) (d.betweenSteps ? afterStep : at)[d.set][d.step] = &d;
    }
};

std::string_view statusOf(const AnalysisStep& step)
{
    if (!step.kinematics.ok()) return toString(step.kinematics.status);
    for (const ForceStep& f : step.forces)
        if (!f.outcome.ok()) return toString(f.outcome.status);
    return "ok";
}

// ---------------------------------------------------------------------------------- CSV

/// The value of an empty cell (a non-finite value is written as an empty cell).
constexpr double kEmpty = std::numeric_limits<double>::quiet_NaN();

struct Column {
    std::string header;
    std::function<double(const AnalysisStep&)> value;  ///< kEmpty where there is none
};

std::vector<Column> columns(const Mechanism& m, const Analysis& analysis, const DeadPointIndex& deadPoints)
{
    std::vector<Column> cols;
    for (std::size_t d = 0; d < m.motion().drivers.size(); ++d) {
        const Actuator& a = m.actuator(m.motion().drivers[d].actuator);
        cols.push_back({fmt::format("{} [{}]", a.name, coordinateUnit(a)),
                        [d](const AnalysisStep& s) -> double { return s.coordinates[d]; }});
    }
    const auto kinematic = [](auto get) {
        return [get](const AnalysisStep& s) -> double {
            if (!s.kinematics.ok()) return kEmpty;
            return get(s);
        };
    };
    for (std::uint32_t l = 1; l < m.links().size(); ++l) {
        const Link& link = m.links()[l];
        const double theta0 = link.theta0;
        const auto body = [l](const AnalysisStep& s) -> const BodyState& { return s.bodies[l]; };
        cols.push_back({link.name + ".x [m]", kinematic([=](const AnalysisStep& s) { return body(s).r.x(); })});
        cols.push_back({link.name + ".y [m]", kinematic([=](const AnalysisStep& s) { return body(s).r.y(); })});
        cols.push_back(
            {link.name + ".theta [rad]", kinematic([=](const AnalysisStep& s) { return theta0 + body(s).phi; })});
        cols.push_back({link.name + ".vx [m/s]", kinematic([=](const AnalysisStep& s) { return body(s).v.x(); })});
        cols.push_back({link.name + ".vy [m/s]", kinematic([=](const AnalysisStep& s) { return body(s).v.y(); })});
        cols.push_back({link.name + ".omega [rad/s]", kinematic([=](const AnalysisStep& s) { return body(s).omega; })});
        cols.push_back({link.name + ".ax [m/s²]", kinematic([=](const AnalysisStep& s) { return body(s).a.x(); })});
        cols.push_back({link.name + ".ay [m/s²]", kinematic([=](const AnalysisStep& s) { return body(s).a.y(); })});
        cols.push_back(
            {link.name + ".alpha [rad/s²]", kinematic([=](const AnalysisStep& s) { return body(s).alpha; })});
    }
    for (std::uint32_t p = 0; p < m.points().size(); ++p) {
        const auto on = carrier(m, PointId{p});
        const std::string& name = m.points()[p].name;
        if (!on) {
            const Vec2 fixed = m.points()[p].position;
            cols.push_back({"p_" + name + ".x [m]", [fixed](const AnalysisStep&) { return fixed.x(); }});
            cols.push_back({"p_" + name + ".y [m]", [fixed](const AnalysisStep&) { return fixed.y(); }});
            continue;
        }
        const Vec2 local = m.local(*on, PointId{p});
        const std::uint32_t l = on->index();
        cols.push_back({"p_" + name + ".x [m]",
                        kinematic([=](const AnalysisStep& s) { return s.bodies[l].position(local).x(); })});
        cols.push_back({"p_" + name + ".y [m]",
                        kinematic([=](const AnalysisStep& s) { return s.bodies[l].position(local).y(); })});
        cols.push_back({"v_" + name + ".x [m/s]",
                        kinematic([=](const AnalysisStep& s) { return s.bodies[l].velocity(local).x(); })});
        cols.push_back({"v_" + name + ".y [m/s]",
                        kinematic([=](const AnalysisStep& s) { return s.bodies[l].velocity(local).y(); })});
        cols.push_back({"a_" + name + ".x [m/s²]",
                        kinematic([=](const AnalysisStep& s) { return s.bodies[l].acceleration(local).x(); })});
        cols.push_back({"a_" + name + ".y [m/s²]",
                        kinematic([=](const AnalysisStep& s) { return s.bodies[l].acceleration(local).y(); })});
    }
    if (m.analysis() == AnalysisMode::kinematic) return cols;
    for (std::size_t set = 0; set < analysis.sets.size(); ++set) {
        const std::string& setName = analysis.sets[set].name;
        for (std::size_t k = 0; k < analysis.sets[set].actuators.size(); ++k) {
            const Actuator& a = m.actuator(analysis.sets[set].actuators[k]);
            const std::string prefix = analysis.sets[set].actuators.size() == 1 ? setName : setName + "." + a.name;
            cols.push_back(
                {fmt::format("{}.effort [{}]", prefix, effortUnit(a)), [set, k](const AnalysisStep& s) -> double {
                     if (s.forces.size() <= set) return kEmpty;
                     return s.forces[set].efforts[k].value_or(kEmpty);
                 }});
            if (analysis.sets[set].actuators.size() == 1) {
                cols.push_back({fmt::format("{}.rate_ratio", prefix), [set, k](const AnalysisStep& s) -> double {
                                    if (s.forces.size() <= set || s.forces[set].rateRatios.size() <= k) return kEmpty;
                                    return s.forces[set].rateRatios[k];
                                }});
                continue;
            }
            // n DOF: row k of ∂x_set/∂x_motion, one column per motion driver.
            const std::size_t dof = m.motion().drivers.size();
            for (std::size_t i = 0; i < dof; ++i) {
                const std::string& driver = m.actuator(analysis.motionPlan.actuators[i]).name;
                cols.push_back(
                    {fmt::format("{}.rate[{}]", prefix, driver), [set, k, i, dof](const AnalysisStep& s) -> double {
                         if (s.forces.size() <= set) return kEmpty;
                         const std::span<const double> rates = s.forces[set].rates;
                         if (rates.size() <= k * dof + i) return kEmpty;
                         return rates[k * dof + i];
                     }});
            }
        }
        if (analysis.sets[set].actuators.size() > 1)
            cols.push_back({setName + ".rate_conditioning", [set](const AnalysisStep& s) -> double {
                                if (s.forces.size() <= set || s.forces[set].rates.empty()) return kEmpty;
                                return s.forces[set].rateConditioning;
                            }});
        // Dead points: 1 at a dead-point step (0 at another step with forces), and where one lies
        // between this step and the next, its motion coordinates (interpolated), else empty.
        const std::vector<const DeadPoint*>& at = deadPoints.at[set];
        const std::vector<const DeadPoint*>& after = deadPoints.afterStep[set];
        cols.push_back({setName + ".dead_point", [set, &at, &analysis](const AnalysisStep& s) -> double {
                            if (s.forces.size() <= set) return kEmpty;
                            const auto k = s.index;
                            return at[k] ? 1.0 : 0.0;
                        }});
        const std::size_t drivers = m.motion().drivers.size();
        for (std::size_t d = 0; d < drivers; ++d) {
            const Actuator& driver = m.actuator(m.motion().drivers[d].actuator);
            const std::string header =
                drivers == 1
                    ? fmt::format("{}.dead_point_before_next [{}]", setName, coordinateUnit(driver))
                    : fmt::format("{}.dead_point_before_next[{}] [{}]", setName, driver.name, coordinateUnit(driver));
            cols.push_back({header, [d, &after, &analysis](const AnalysisStep& s) -> double {
                                const auto k = s.index;
                                if (!after[k] || after[k]->coordinates.size() <= d) return kEmpty;
                                return after[k]->coordinates[d];
                            }});
        }
        if (set > 0)
            cols.push_back({setName + ".virtual_power_residual", [set](const AnalysisStep& s) -> double {
                                if (s.forces.size() <= set) return kEmpty;
                                return s.forces[set].virtualPowerResidual.value_or(kEmpty);
                            }});
        for (std::uint32_t j = 0; j < m.joints().size(); ++j) {
            const Joint& joint = m.joints()[j];
            const auto reaction = [set, j](auto get) {
                return [set, j, get](const AnalysisStep& s) -> double {
                    if (s.forces.size() <= set) return kEmpty;
                    const ForceStep& f = s.forces[set];
                    if (!f.outcome.ok() || f.reactions.size() <= j) return kEmpty;
                    return get(f.reactions[j]);
                };
            };
            const std::string base = setName + "." + joint.name;
            cols.push_back({base + ".fx [N]", reaction([](const JointReaction& r) { return r.force.x(); })});
            cols.push_back({base + ".fy [N]", reaction([](const JointReaction& r) { return r.force.y(); })});
            if (joint.type != JointType::revolute)
                cols.push_back({base + ".fn [N]", reaction([](const JointReaction& r) { return r.normal; })});
            if (joint.type == JointType::prismatic)
                cols.push_back({base + ".m [N·m]", reaction([](const JointReaction& r) { return r.moment; })});
        }
    }
    return cols;
}

/// 10^k for k = 0…19.
constexpr std::array<std::uint64_t, 20> kPowersOfTen = [] {
    std::array<std::uint64_t, 20> powers{};
    std::uint64_t p = 1;
    for (std::uint64_t& power : powers) {
        power = p;
        p *= 10;
    }
    return powers;
}();

/// The number of decimal digits of `value` (1 for 0).
int digitCount(std::uint64_t value)
{
    int count = 1;
    while (count < 20 && value >= kPowersOfTen[static_cast<std::size_t>(count)]) ++count;
    return count;
}

/// "00" "01" … "99": two digits at a time.
constexpr std::array<char, 200> kDigitPairs = [] {
    std::array<char, 200> pairs{};
    for (std::size_t k = 0; k < 100; ++k) {
        pairs[2 * k] = static_cast<char>('0' + k / 10);
        pairs[2 * k + 1] = static_cast<char>('0' + k % 10);
    }
    return pairs;
}();

/// The text of `digits` (exactly `count` digits, leading zeros included) at `out`.
char* writeDigits(char* out, std::uint64_t digits, int count)
{
    int at = count;
    for (; at >= 2; at -= 2) {
        std::memcpy(out + at - 2, kDigitPairs.data() + 2 * (digits % 100), 2);
        digits /= 100;
    }
    if (at == 1) out[0] = static_cast<char>('0' + digits % 10);
    return out + count;
}

void appendCsvField(Buffer& buffer, std::string_view text)
{
    if (text.find_first_of(",\"\n") == std::string_view::npos) {
        append(buffer, text);
        return;
    }
    buffer.push_back('"');
    for (char c : text) {
        if (c == '"') buffer.push_back('"');
        buffer.push_back(c);
    }
    buffer.push_back('"');
}

// --------------------------------------------------------------------------------- JSON

/// A JSON string as nlohmann writes it: printable ASCII as it is, anything else (escapes,
/// UTF-8, which nlohmann checks) by nlohmann itself.
void appendQuoted(Buffer& buffer, std::string_view text)
{
    bool plain = true;
    for (char c : text) {
        const auto u = static_cast<unsigned char>(c);
        if (u < 0x20 || u >= 0x7f || c == '"' || c == '\\') {
            plain = false;
            break;
        }
    }
    if (!plain) {
        append(buffer, ordered_json(std::string(text)).dump());
        return;
    }
    buffer.push_back('"');
    append(buffer, text);
    buffer.push_back('"');
}

std::string jsonString(std::string_view text)
{
    Buffer buffer;
    appendQuoted(buffer, text);
    return fmt::to_string(buffer);
}

/// A number as nlohmann dumps a double (its Grisu2 shortest round trip: `1.0`, `1e-05`),
/// `null` when it is not finite or not there.
void appendNumber(Buffer& buffer, std::optional<double> value)
{
    if (!value || !std::isfinite(*value)) {
        append(buffer, "null");
        return;
    }
    std::array<char, 64> text{};
    const char* end = nlohmann::detail::to_chars(text.data(), text.data() + text.size(), *value);
    buffer.append(text.data(), end);
}

/// Writes JSON as nlohmann's dump(1) does (a newline and one more space of indentation per
/// level, `{}`/`[]` for an empty container), `base` spaces to the left of everything.
class PrettyWriter {
public:
    PrettyWriter(Buffer& buffer, int base) : buffer_(buffer), base_(base) {}

    void beginObject() { open('{'); }
    void endObject() { close('}'); }
    void beginArray() { open('['); }
    void endArray() { close(']'); }
    /// A member's key, written quoted (`"\"x\""`): its value follows.
    void key(std::string_view quotedKey)
    {
        item();
        append(buffer_, quotedKey);
        append(buffer_, ": ");
    }
    /// An array element: its value follows.
    void element() { item(); }
    void number(std::optional<double> value) { appendNumber(buffer_, value); }
    void null() { append(buffer_, "null"); }
    void boolean(bool value) { append(buffer_, value ? "true" : "false"); }
    void whole(std::size_t value) { fmt::format_to(std::back_inserter(buffer_), FMT_COMPILE("{}"), value); }
    void string(std::string_view text) { appendQuoted(buffer_, text); }
    void raw(std::string_view json) { append(buffer_, json); }

private:
    void open(char bracket)
    {
        buffer_.push_back(bracket);
        filled_.push_back(false);
    }
    void close(char bracket)
    {
        const bool filled = filled_.back();
        filled_.pop_back();
        if (filled) newline();
        buffer_.push_back(bracket);
    }
    void item()
    {
        if (filled_.back()) buffer_.push_back(',');
        filled_.back() = true;
        newline();
    }
    void newline()
    {
        buffer_.push_back('\n');
        for (std::size_t k = 0; k < static_cast<std::size_t>(base_) + filled_.size(); ++k) buffer_.push_back(' ');
    }

    Buffer& buffer_;
    int base_;
    std::vector<bool> filled_;  ///< per open container: whether it has an item yet
};

/// `values` as one number when there is one, else as an array (`[]` when empty).
template <class Value>
void oneOrArray(PrettyWriter& json, std::span<const Value> values)
{
    if (values.size() == 1) {
        json.number(values[0]);
        return;
    }
    json.beginArray();
    for (const auto& v : values) {
        json.element();
        json.number(v);
    }
    json.endArray();
}

void deadPoint(PrettyWriter& json, const std::string& quotedSet, const DeadPoint& d)
{
    json.beginObject();
    json.key("\"actuator\"");
    json.raw(quotedSet);
    json.key("\"kind\"");
    json.raw(d.betweenSteps ? "\"between steps\"" : "\"at step\"");
    if (d.betweenSteps) {
        json.key("\"steps\"");
        json.beginArray();
        json.element();
        json.whole(d.step);
        json.element();
        json.whole(d.step + 1);
        json.endArray();
        json.key("\"fraction\"");
        json.number(d.fraction);
    }
    else {
        json.key("\"step\"");
        json.whole(d.step);
    }
    json.key("\"coordinates\"");
    json.beginArray();
    for (double v : d.coordinates) {
        json.element();
        json.number(v);
    }
    json.endArray();
    json.endObject();
}

/// A dead point in the compact list at the end of the document.
ordered_json deadPointJson(const Analysis& analysis, const DeadPoint& d)
{
    const auto number = [](double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); };
    ordered_json entry;
    entry["actuator"] = analysis.sets[d.set].name;
    entry["kind"] = d.betweenSteps ? "between steps" : "at step";
    if (d.betweenSteps) {
        entry["steps"] = {d.step, d.step + 1};
        entry["fraction"] = number(d.fraction);
    }
    else
        entry["step"] = d.step;
    ordered_json coordinates = ordered_json::array();
    for (double v : d.coordinates) coordinates.push_back(number(v));
    entry["coordinates"] = coordinates;
    return entry;
}

/// The names as JSON strings, computed once for the whole sweep.
struct QuotedNames {
    std::vector<std::string> links, points, joints, sets;
    explicit QuotedNames(const Mechanism& m, const Analysis& analysis)
    {
        for (const Link& l : m.links()) links.push_back(jsonString(l.name));
        for (const Point& p : m.points()) points.push_back(jsonString(p.name));
        for (const Joint& j : m.joints()) joints.push_back(jsonString(j.name));
        for (const ActuatorSet& s : analysis.sets) sets.push_back(jsonString(s.name));
    }
};

void writeStep(PrettyWriter& json, const Mechanism& m, const Analysis& analysis, const DeadPointIndex& deadPoints,
               const QuotedNames& names, const std::vector<std::optional<LinkId>>& carriers, std::size_t k)
{
    const AnalysisStep& step = analysis.steps[k];
    const bool ok = step.kinematics.ok();
    const auto kinematic = [&](double v) { ok ? json.number(v) : json.null(); };
    json.beginObject();
    json.key("\"step\"");
    json.whole(k);
    json.key("\"status\"");
    json.string(statusOf(step));
    if (!ok) {
        json.key("\"problem\"");
        json.string(describe(step.kinematics));
    }
    json.key("\"coordinates\"");
    json.beginArray();
    for (double c : step.coordinates) {
        json.element();
        json.number(c);
    }
    json.endArray();

    json.key("\"links\"");
    json.beginObject();
    for (std::uint32_t l = 1; l < m.links().size(); ++l) {
        const BodyState& b = step.bodies[l];
        json.key(names.links[l]);
        json.beginObject();
        json.key("\"x\"");
        kinematic(b.r.x());
        json.key("\"y\"");
        kinematic(b.r.y());
        json.key("\"theta\"");
        kinematic(m.links()[l].theta0 + b.phi);
        json.key("\"vx\"");
        kinematic(b.v.x());
        json.key("\"vy\"");
        kinematic(b.v.y());
        json.key("\"omega\"");
        kinematic(b.omega);
        json.key("\"ax\"");
        kinematic(b.a.x());
        json.key("\"ay\"");
        kinematic(b.a.y());
        json.key("\"alpha\"");
        kinematic(b.alpha);
        json.endObject();
    }
    json.endObject();

    json.key("\"points\"");
    json.beginObject();
    const auto vector = [&](const Vec2& v) {
        if (!ok) {
            json.null();
            return;
        }
        json.beginArray();
        json.element();
        json.number(v.x());
        json.element();
        json.number(v.y());
        json.endArray();
    };
    for (std::uint32_t p = 0; p < m.points().size(); ++p) {
        const std::optional<LinkId> on = carriers[p];
        json.key(names.points[p]);
        json.beginObject();
        if (!on) {
            json.key("\"p\"");
            vector(m.points()[p].position);
            json.key("\"v\"");
            vector(Vec2::Zero());
            json.key("\"a\"");
            vector(Vec2::Zero());
        }
        else {
            const BodyState& b = step.bodies[on->index()];
            const Vec2 local = m.local(*on, PointId{p});
            json.key("\"p\"");
            vector(b.position(local));
            json.key("\"v\"");
            vector(b.velocity(local));
            json.key("\"a\"");
            vector(b.acceleration(local));
        }
        json.endObject();
    }
    json.endObject();

    if (!step.forces.empty()) {
        json.key("\"actuators\"");
        json.beginObject();
        for (std::size_t set = 0; set < analysis.sets.size(); ++set) {
            const ForceStep& f = step.forces[set];
            json.key(names.sets[set]);
            json.beginObject();
            json.key("\"status\"");
            json.string(toString(f.outcome.status));
            if (!f.outcome.ok()) {
                json.key("\"problem\"");
                json.string(describe(f.outcome));
            }
            json.key("\"effort\"");
            oneOrArray(json, f.efforts);
            const std::size_t n = analysis.sets[set].actuators.size();
            if (n == 1) {
                json.key("\"rate_ratio\"");
                oneOrArray(json, f.rateRatios);
            }
            else {
                // ∂x_set/∂x_motion by rows (set actuators) and columns (motion drivers).
                json.key("\"rates\"");
                const std::size_t dof = n == 0 ? 0 : f.rates.size() / n;
                if (f.rates.empty())
                    json.null();
                else {
                    json.beginArray();
                    for (std::size_t r = 0; r < n && dof > 0; ++r) {
                        json.element();
                        json.beginArray();
                        for (std::size_t i = 0; i < dof; ++i) {
                            json.element();
                            json.number(f.rates[r * dof + i]);
                        }
                        json.endArray();
                    }
                    json.endArray();
                }
                json.key("\"rate_conditioning\"");
                if (f.rates.empty())
                    json.null();
                else
                    json.number(f.rateConditioning);
            }
            json.key("\"dead_point\"");
            json.boolean(deadPoints.at[set][k] != nullptr);
            json.key("\"dead_point_before_next\"");
            if (const DeadPoint* next = deadPoints.afterStep[set][k])
                deadPoint(json, names.sets[next->set], *next);
            else
                json.null();
            if (set > 0) {
                json.key("\"converted_effort\"");
                oneOrArray(json, f.convertedEfforts);
                json.key("\"virtual_power_residual\"");
                json.number(f.virtualPowerResidual);
            }
            const bool solved = f.outcome.ok();
            const auto reaction = [&](double v) { solved ? json.number(v) : json.null(); };
            json.key("\"reactions\"");
            json.beginObject();
            for (std::uint32_t j = 0; j < m.joints().size(); ++j) {
                const Joint& joint = m.joints()[j];
                const JointReaction& r = f.reactions[j];
                json.key(names.joints[j]);
                json.beginObject();
                json.key("\"fx\"");
                reaction(r.force.x());
                json.key("\"fy\"");
                reaction(r.force.y());
                if (joint.type != JointType::revolute) {
                    json.key("\"fn\"");
                    reaction(r.normal);
                }
                if (joint.type == JointType::prismatic) {
                    json.key("\"m\"");
                    reaction(r.moment);
                }
                json.endObject();
            }
            json.endObject();
            json.endObject();
        }
        json.endObject();
    }
    json.endObject();
}

/// 10^k for k = 0…15, exact in a double.
constexpr std::array<double, 16> kExactPowersOfTen = {1e0, 1e1, 1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                                      1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15};

/// The `significant` digits of `text` in fixed notation with the leading digit's decimal
/// `exponent` in −4…11, as {:.12g} lays them out: 0.000ddd, ddd.ddd or dddd (the digits
/// beyond `significant` up to the decimal point are `text`'s zeros).
char* writeFixed(char* out, const std::array<char, 12>& text, int significant, int exponent)
{
    if (exponent < 0) {
        std::memcpy(out, "0.0000", static_cast<std::size_t>(1 - exponent));
        out += 1 - exponent;
        std::memcpy(out, text.data(), static_cast<std::size_t>(significant));
        return out + significant;
    }
    const int integer = exponent + 1;
    std::memcpy(out, text.data(), static_cast<std::size_t>(integer));
    out += integer;
    if (significant > integer) {
        *out++ = '.';
        std::memcpy(out, text.data() + integer, static_cast<std::size_t>(significant - integer));
        out += significant - integer;
    }
    return out;
}

/// The text of a value rounded to `count` ≤ 12 significant `digits` with the leading
/// digit's decimal `exponent`, as {:.12g} lays it out (sign already written).
char* writeDigitsOf12(char* out, std::uint64_t digits, int count, int exponent)
{
    constexpr int kPrecision = 12;
    while (digits % 10 == 0 && count > 1) {  // the trailing zeros a rounding up leaves
        digits /= 10;
        --count;
    }
    std::array<char, kPrecision> text{};
    text.fill('0');  // the zeros up to the decimal point of a whole number (1200)
    writeDigits(text.data(), digits, count);
    const int significant = count;
    if (exponent >= -4 && exponent < kPrecision) return writeFixed(out, text, significant, exponent);
    // Exponential: d.ddde±XX (at least two exponent digits).
    *out++ = text[0];
    if (significant > 1) {
        *out++ = '.';
        std::memcpy(out, text.data() + 1, static_cast<std::size_t>(significant - 1));
        out += significant - 1;
    }
    *out++ = 'e';
    *out++ = exponent < 0 ? '-' : '+';
    const int e = std::abs(exponent);
    return writeDigits(out, static_cast<std::uint64_t>(e), e >= 100 ? 3 : 2);
}

/// writeDigitsOf12 for exactly 12 digits in fixed notation (exponent −4…11), the
/// trailing zeros found in the text.
char* writeRounded12(char* out, std::uint64_t digits, int exponent)
{
    std::array<char, 12> text{};
    writeDigits(text.data(), digits, 12);
    int significant = 12;
    while (significant > 1 && text[static_cast<std::size_t>(significant - 1)] == '0') --significant;
    return writeFixed(out, text, significant, exponent);
}

}  // namespace

char* formatGeneral12(char* out, double value)
{
    constexpr int kPrecision = 12;
    if (!std::isfinite(value)) return fmt::format_to(out, FMT_COMPILE("{:.12g}"), value);
    if (std::signbit(value)) *out++ = '-';
    if (value == 0.0) {
        *out++ = '0';
        return out;
    }
    if (std::fabs(value) < std::numeric_limits<double>::min()) {  // subnormal: see below
        if (std::signbit(value)) --out;
        return fmt::format_to(out, FMT_COMPILE("{:.12g}"), value);
    }
    // Fixed notation (a leading digit of exponent e in −4…11), the common case: with k = 11 − e ≤ 15, 10^k is exact and
    // p = fl(|v|·10^k) < 2^40 is within 2^-14 of the exact product, so when p's fraction is farther than 2^-13 from
    // one half, nearbyint(p) is the exact value rounded to 12 digits; it is taken when it has 12 digits (else the
    // estimate of e was one off: the other e is tried once).
    {
        const double magnitude = std::fabs(value);
        // 2^b ≤ |v| < 2^(b+1) for a normal double: b from the exponent bits.
        const int binaryExponent = static_cast<int>((std::bit_cast<std::uint64_t>(magnitude) >> 52) & 0x7ff) - 1023;
        int decimalExponent = (binaryExponent * 1233) >> 12;  // ⌊b·log10 2⌋: the leading digit's, or one below it
        for (int attempt = 0; attempt < 2; ++attempt) {
            if (decimalExponent < -4 || decimalExponent > 11) break;
            const double scaled = magnitude * kExactPowersOfTen[static_cast<std::size_t>(11 - decimalExponent)];
            if (!(scaled < 0x1p52)) break;
            const auto whole = static_cast<std::uint64_t>(scaled);  // ⌊p⌋
            const double fraction = scaled - static_cast<double>(whole);
            if (std::fabs(fraction - 0.5) <= 0x1p-13) break;  // near a tie
            const std::uint64_t rounded = whole + (fraction > 0.5 ? 1 : 0);
            if (rounded >= 1'000'000'000'000ULL) {
                ++decimalExponent;
                continue;
            }
            if (rounded < 100'000'000'000ULL) break;
            return writeRounded12(out, rounded, decimalExponent);
        }
    }
    // A normal double (a binary ulp below 10^-15 of it, far below the 12-digit grid): the shortest decimal that reads
    // back as `value` (Dragonbox: digits·10^e, no trailing zeros), rounded to 12 digits. That is the exact value
    // rounded to 12 digits: with 12 digits or fewer it is on the 12-digit grid, less than half a binary ulp from the
    // value; with 14 or more, no 13-digit tie lies between it and the value (that tie would
    // be a shorter decimal reading back as the value); with 13 it is the nearest 13-digit
    // decimal, so only a 13-digit tie itself (…5) leaves the side open: fmt decides.
    const auto decimal = fmt::detail::dragonbox::to_decimal(std::fabs(value));
    std::uint64_t digits = decimal.significand;
    int count = digitCount(digits);
    int exponent = decimal.exponent + count - 1;  // of the leading digit
    if (count > kPrecision) {
        // Shortest digits have at most 17: a constant divisor per case (a multiplication).
        std::uint64_t kept = 0, rest = 0, half = 0;
        const auto split = [&](auto dropped) {
            kept = digits / dropped;
            rest = digits - kept * dropped;
            half = dropped / 2;
        };
        switch (count - kPrecision) {
        case 1: split(std::integral_constant<std::uint64_t, 10>{}); break;
        case 2: split(std::integral_constant<std::uint64_t, 100>{}); break;
        case 3: split(std::integral_constant<std::uint64_t, 1000>{}); break;
        case 4: split(std::integral_constant<std::uint64_t, 10000>{}); break;
        case 5: split(std::integral_constant<std::uint64_t, 100000>{}); break;
        default: split(kPowersOfTen[static_cast<std::size_t>(count - kPrecision)]); break;
        }
        if (rest == half) {
            if (std::signbit(value)) --out;
            return fmt::format_to(out, FMT_COMPILE("{:.12g}"), value);
        }
        digits = kept + (rest > half ? 1 : 0);
        count = kPrecision;
        if (digits == 1'000'000'000'000ULL) {
            digits = 100'000'000'000ULL;
            ++exponent;
        }
    }
    return writeDigitsOf12(out, digits, count, exponent);
}

void writeCsv(std::ostream& out, const Mechanism& m, const Analysis& analysis, const WriteProgress& progress)
{
    const DeadPointIndex deadPoints(analysis);
    const std::vector<Column> cols = columns(m, analysis, deadPoints);
    Buffer buffer;
    buffer.reserve(kBlockSize + 64 * 1024);
    append(buffer, "step,status");
    for (const Column& c : cols) {
        buffer.push_back(',');
        appendCsvField(buffer, c.header);
    }
    buffer.push_back('\n');
    const std::size_t total = analysis.steps.size();
    const std::size_t rowRoom = 33 * cols.size() + 1;
    for (std::size_t k = 0; k < total; ++k) {
        const AnalysisStep& step = analysis.steps[k];
        fmt::format_to(std::back_inserter(buffer), FMT_COMPILE("{},{}"), k, statusOf(step));
        // The cells formatted in place: room for a comma and 32 characters each, then the length.
        const std::size_t at = buffer.size();
        buffer.resize(at + rowRoom);
        char* const begin = buffer.data() + at;
        char* end = begin;
        for (const Column& c : cols) {
            *end++ = ',';
            const double v = c.value(step);
            if (std::isfinite(v)) end = formatGeneral12(end, v);
        }
        *end++ = '\n';
        buffer.resize(at + static_cast<std::size_t>(end - begin));
        flushIfFull(out, buffer);
        if (progress) progress(k + 1, total);
    }
    flush(out, buffer);
}

void writeJson(std::ostream& out, const Mechanism& m, const Analysis& analysis, const WriteProgress& progress)
{
    const DeadPointIndex deadPoints(analysis);
    const QuotedNames names(m, analysis);
    std::vector<std::optional<LinkId>> carriers;
    for (std::uint32_t p = 0; p < m.points().size(); ++p) carriers.push_back(carrier(m, PointId{p}));

    ordered_json sets = ordered_json::array();
    for (const ActuatorSet& s : analysis.sets) sets.push_back(s.name);
    Buffer buffer;
    fmt::format_to(std::back_inserter(buffer),
                   "{{\n \"model\": {},\n \"file\": {},\n \"analysis\": {},\n \"warnings\": {},\n \"actuators\": {},\n "
                   "\"steps\": [",
                   ordered_json(m.name()).dump(), ordered_json(m.sourceFile()).dump(),
                   ordered_json(std::string(toString(m.analysis()))).dump(), warningsJson(m).dump(), sets.dump());
    const std::size_t total = analysis.steps.size();
    PrettyWriter json(buffer, 2);
    for (std::size_t k = 0; k < total; ++k) {
        append(buffer, k == 0 ? "\n  " : ",\n  ");
        writeStep(json, m, analysis, deadPoints, names, carriers, k);
        flushIfFull(out, buffer);
        if (progress) progress(k + 1, total);
    }
    ordered_json list = ordered_json::array();
    for (const DeadPoint& d : analysis.deadPoints) list.push_back(deadPointJson(analysis, d));
    append(buffer, analysis.steps.empty() ? "]" : "\n ]");
    append(buffer, ",\n \"dead_points\": ");
    append(buffer, list.dump());
    append(buffer, "\n}\n");
    flush(out, buffer);
}

}  // namespace dyad::cli
