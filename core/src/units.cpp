// Units of the model files (docs/model-format.md, "Units"). A written value is a number
// followed by an optional unit; the unit is normalised (·, *, '.', spaces → one separator,
// ² → ^2, ° → deg) and looked up in the table of the expected quantity.
#include "dyad/core/units.hpp"

#include <fmt/format.h>

#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "dyad/core/errors.hpp"
#include "dyad/core/load.hpp"
#include "parse_number.hpp"

namespace dyad {

namespace {

struct Unit {
    std::string_view written;  ///< normalised spelling (separator '*', exponent '^2')
    Quantity quantity;
    double toSI;
    bool listed;  ///< shown in the lists of accepted units (the others are alternative spellings)
};

constexpr double kDegree = std::numbers::pi / 180.0;

// clang-format off
constexpr std::array kUnits{
    Unit{"m", Quantity::length, 1.0, true},
    Unit{"mm", Quantity::length, 1e-3, true},
    Unit{"cm", Quantity::length, 1e-2, true},
    Unit{"km", Quantity::length, 1e3, true},
    Unit{"rad", Quantity::angle, 1.0, true},
    Unit{"deg", Quantity::angle, kDegree, true},
    Unit{"rad/s", Quantity::angularSpeed, 1.0, true},
    Unit{"deg/s", Quantity::angularSpeed, kDegree, true},
    Unit{"rpm", Quantity::angularSpeed, 2.0 * std::numbers::pi / 60.0, true},
    Unit{"rad/s^2", Quantity::angularAcceleration, 1.0, true},
    Unit{"deg/s^2", Quantity::angularAcceleration, kDegree, true},
    Unit{"m/s", Quantity::linearSpeed, 1.0, true},
    Unit{"mm/s", Quantity::linearSpeed, 1e-3, true},
    Unit{"m/s^2", Quantity::linearAcceleration, 1.0, true},
    Unit{"mm/s^2", Quantity::linearAcceleration, 1e-3, true},
    Unit{"N", Quantity::force, 1.0, true},
    Unit{"kN", Quantity::force, 1e3, true},
    Unit{"mN", Quantity::force, 1e-3, true},
    Unit{"N*m", Quantity::torque, 1.0, true},
    Unit{"Nm", Quantity::torque, 1.0, false},
    Unit{"kN*m", Quantity::torque, 1e3, true},
    Unit{"N*mm", Quantity::torque, 1e-3, true},
    Unit{"kg", Quantity::mass, 1.0, true},
    Unit{"g", Quantity::mass, 1e-3, true},
    Unit{"kg*m^2", Quantity::inertia, 1.0, true},
    Unit{"g*cm^2", Quantity::inertia, 1e-7, true},
    Unit{"N/m", Quantity::stiffness, 1.0, true},
    Unit{"N/mm", Quantity::stiffness, 1e3, true},
    Unit{"kN/m", Quantity::stiffness, 1e3, true},
    Unit{"N*s/m", Quantity::damping, 1.0, true},
    Unit{"Ns/m", Quantity::damping, 1.0, false},
};
// clang-format on

constexpr std::array kQuantities{
    Quantity::number,
    Quantity::length,
    Quantity::angle,
    Quantity::angularSpeed,
    Quantity::angularAcceleration,
    Quantity::linearSpeed,
    Quantity::linearAcceleration,
    Quantity::force,
    Quantity::torque,
    Quantity::mass,
    Quantity::inertia,
    Quantity::stiffness,
    Quantity::damping,
};

/// "a length", "an angle", ...
std::string withArticle(Quantity quantity)
{
    if (quantity == Quantity::inertia) return "a moment of inertia";
    if (quantity == Quantity::damping) return "a damping coefficient";
    if (quantity == Quantity::number) return "a plain number (no unit)";
    const std::string_view name = toString(quantity);
    const bool vowel = name.front() == 'a' || name.front() == 'e' || name.front() == 'i' || name.front() == 'o';
    return fmt::format("{} {}", vowel ? "an" : "a", name);
}

/// The spelling shown to users: '*' as '·'.
std::string display(std::string_view written)
{
    std::string text;
    for (char c : written) {
        if (c == '*')
            text += "·";
        else
            text += c;
    }
    return text;
}

std::string_view trim(std::string_view text)
{
    const auto isSpace = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
    while (!text.empty() && isSpace(text.front())) text.remove_prefix(1);
    while (!text.empty() && isSpace(text.back())) text.remove_suffix(1);
    return text;
}

/// Normalises a unit's spelling: "kg·m²" → "kg*m^2", "N.m" → "N*m", "N / m" → "N/m", "°" → "deg".
std::string normaliseUnit(std::string_view unit)
{
    std::string out;
    bool pendingSeparator = false;
    const auto emit = [&](std::string_view piece) {
        if (pendingSeparator && !out.empty() && out.back() != '/' && out.back() != '^' && piece != "/" && piece != "^")
            out += '*';
        pendingSeparator = false;
        out += piece;
    };
    for (std::size_t i = 0; i < unit.size();) {
        const std::string_view rest = unit.substr(i);
        if (rest.starts_with("\u00b7") || rest.starts_with("\u22c5")) {  // middle dot, dot operator
            pendingSeparator = true;
            i += rest.starts_with("\u00b7") ? 2 : 3;
        }
        else if (rest.starts_with("\u00b2")) {  // superscript two
            emit("^2");
            i += 2;
        }
        else if (rest.starts_with("\u00b0")) {  // degree sign
            emit("deg");
            i += 2;
        }
        else if (rest.front() == '*' || rest.front() == '.' || rest.front() == ' ' || rest.front() == '\t') {
            pendingSeparator = true;
            ++i;
        }
        else {
            emit(rest.substr(0, 1));
            ++i;
        }
    }
    return out;
}

const Unit* findUnit(std::string_view normalised)
{
    for (const Unit& unit : kUnits)
        if (unit.written == normalised) return &unit;
    return nullptr;
}

bool startsWithNoCase(std::string_view text, std::string_view prefix)
{
    if (text.size() < prefix.size()) return false;
    for (std::size_t i = 0; i < prefix.size(); ++i) {
        const char c = text[i];
        const char lower = (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
        if (lower != prefix[i]) return false;
    }
    return true;
}

}  // namespace

std::string describeExpected(Quantity quantity)
{
    if (quantity == Quantity::number) return withArticle(quantity);
    return fmt::format("{} ({})", withArticle(quantity), acceptedUnits(quantity));
}

std::string_view toString(Quantity quantity)
{
    switch (quantity) {
    case Quantity::number: return "number";
    case Quantity::length: return "length";
    case Quantity::angle: return "angle";
    case Quantity::angularSpeed: return "angular speed";
    case Quantity::angularAcceleration: return "angular acceleration";
    case Quantity::linearSpeed: return "linear speed";
    case Quantity::linearAcceleration: return "linear acceleration";
    case Quantity::force: return "force";
    case Quantity::torque: return "torque";
    case Quantity::mass: return "mass";
    case Quantity::inertia: return "inertia";
    case Quantity::stiffness: return "stiffness";
    case Quantity::damping: return "damping";
    }
    return "unknown";
}

std::optional<Quantity> quantityFromString(std::string_view name)
{
    for (Quantity quantity : kQuantities)
        if (toString(quantity) == name) return quantity;
    return std::nullopt;
}

std::string acceptedUnits(Quantity quantity)
{
    std::vector<std::string> names;
    for (const Unit& unit : kUnits)
        if (unit.quantity == quantity && unit.listed) names.push_back(display(unit.written));
    if (quantity == Quantity::angle) names.push_back("°");
    if (names.empty()) return "no unit";
    std::string text;
    for (std::size_t i = 0; i < names.size(); ++i) {
        if (i > 0) text += i + 1 == names.size() ? " or " : ", ";
        text += names[i];
    }
    return text;
}

double parseQuantity(std::string_view text, Quantity expected) { return parseWrittenQuantity(text, expected).value; }

std::optional<double> unitInSI(std::string_view unit, Quantity quantity)
{
    if (unit.empty()) return 1.0;
    const Unit* found = findUnit(normaliseUnit(unit));
    if (found == nullptr || found->quantity != quantity) return std::nullopt;
    return found->toSI;
}

std::string siUnit(Quantity quantity)
{
    for (const Unit& unit : kUnits)
        if (unit.quantity == quantity) return display(unit.written);
    return "";
}

WrittenQuantity parseWrittenQuantity(std::string_view text, Quantity expected)
{
    const std::string_view written = trim(text);
    if (written.empty())
        throw std::invalid_argument(fmt::format("expected {}, got nothing", describeExpected(expected)));
    const std::string echo = echoed(written);

    std::string_view rest = written;
    bool negative = false;
    if (rest.front() == '+' || rest.front() == '-') {
        negative = rest.front() == '-';
        rest.remove_prefix(1);
    }
    for (std::string_view word : {".nan", ".inf", "nan", "inf"})
        if (startsWithNoCase(rest, word))
            throw std::invalid_argument(fmt::format("expected a finite {}, got {}", toString(expected), echo));

    double magnitude = 0.0;
    const auto [end, error] = detail::parseDouble(rest.data(), rest.data() + rest.size(), magnitude);
    if (error == std::errc::invalid_argument || rest.empty() || rest.front() == '+' || rest.front() == '-')
        throw std::invalid_argument(fmt::format("expected {}, got {}", describeExpected(expected), echo));
    if (error == std::errc::result_out_of_range || !std::isfinite(magnitude))
        throw std::invalid_argument(fmt::format("expected a finite {}, got {}", toString(expected), echo));
    const double number = negative ? -magnitude : magnitude;

    const std::string_view unitText = trim(rest.substr(static_cast<std::size_t>(end - rest.data())));
    WrittenQuantity result{number, {}};
    if (!unitText.empty()) {
        const std::string normalised = normaliseUnit(unitText);
        const Unit* unit = findUnit(normalised);
        if (unit == nullptr) {
            std::vector<std::string> candidates;
            for (const Unit& u : kUnits)
                if (u.quantity == expected && u.listed) candidates.push_back(std::string(u.written));
            std::string hint;
            const std::string suggestion = didYouMean(normalised, candidates);
            if (!suggestion.empty()) hint = fmt::format("; did you mean '{}'?", display(suggestion));
            if (expected == Quantity::number)
                throw std::invalid_argument(fmt::format("expected {}, got {}", withArticle(expected), echo));
            // The whole value is echoed only when it adds the number to a short unit.
            const std::string unitEcho = echoed(unitText);
            const std::string in = unitText.size() == written.size() || unitEcho.size() != unitText.size() + 2
                                       ? std::string()
                                       : fmt::format(" in {}", echo);
            throw std::invalid_argument(fmt::format("unknown unit {}{} (expected {}: {}{})", unitEcho, in,
                                                    withArticle(expected), acceptedUnits(expected), hint));
        }
        if (unit->quantity != expected)
            throw std::invalid_argument(
                fmt::format("expected {}, got {} ({})", describeExpected(expected), echo, withArticle(unit->quantity)));
        result.value = number * unit->toSI;
        result.unit = display(unit->written);
    }
    // Beyond 1e12 in SI units a value is a typo (or an overflow waiting to happen).
    constexpr double kAbsurd = 1e12;
    if (std::abs(result.value) > kAbsurd)
        throw std::invalid_argument(
            fmt::format("{} is out of range for {} (magnitudes above 1e12 in SI units are not accepted)", echo,
                        withArticle(expected)));
    return result;
}

double parseQuantity(const std::string& text, const std::string& quantity)
{
    const std::optional<Quantity> expected = quantityFromString(quantity);
    if (!expected) {
        std::string names;
        for (Quantity q : kQuantities) names += fmt::format("{}{}", names.empty() ? "" : ", ", toString(q));
        throw std::invalid_argument(fmt::format("unknown quantity {} (expected one of: {})", echoed(quantity), names));
    }
    return parseQuantity(std::string_view(text), *expected);
}

}  // namespace dyad
