// Physical quantities written in model files: a number with an optional unit
// ("250 mm", "30 deg", "10 rad/s", "2 kN"). A bare number is SI. The accepted units
// are listed in docs/model-format.md ("Units").
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace dyad {

/// What a written value measures; decides which units are accepted.
enum class Quantity {
    number,               ///< dimensionless (no unit allowed)
    length,               ///< m, mm, cm, km
    angle,                ///< rad, deg, °
    angularSpeed,         ///< rad/s, deg/s, rpm
    angularAcceleration,  ///< rad/s^2, deg/s^2
    linearSpeed,          ///< m/s, mm/s
    linearAcceleration,   ///< m/s^2, mm/s^2 (also gravity)
    force,                ///< N, kN, mN
    torque,               ///< N·m, kN·m, N·mm
    mass,                 ///< kg, g
    inertia,              ///< kg·m^2, g·cm^2
    stiffness,            ///< N/m, N/mm, kN/m
    damping,              ///< N·s/m
};

/// "length", "angle", "angular speed", "angular acceleration", "linear speed",
/// "linear acceleration", "force", "torque", "mass", "inertia", "stiffness", "damping", "number".
std::string_view toString(Quantity quantity);

/// The inverse of toString(Quantity); nullopt for an unknown name.
std::optional<Quantity> quantityFromString(std::string_view name);

/// The units accepted for a quantity, for messages: "m, mm, cm or km".
std::string acceptedUnits(Quantity quantity);

/// What is expected, for messages: "a length (m, mm, cm or km)", "a plain number (no unit)".
std::string describeExpected(Quantity quantity);

/// Parses a number with an optional unit of the expected quantity and returns it in SI
/// units. Throws std::invalid_argument with a message naming what was found and what is
/// expected when the text is not a number, the unit is unknown or of another quantity,
/// the value is not finite (.nan, .inf) or its magnitude exceeds 1e12 (SI).
double parseQuantity(std::string_view text, Quantity expected);

/// A value as written: in SI units, and the unit it was written with (as the table of units
/// spells it: "deg" for "30°" and "30 deg", "N·m" for "5 N*m"; empty for a bare number, which is SI).
struct WrittenQuantity {
    double value = 0.0;
    std::string unit;
};
/// parseQuantity that also tells the unit written (same checks, same messages).
WrittenQuantity parseWrittenQuantity(std::string_view text, Quantity expected);

/// What one `unit` of `quantity` is in SI units ("deg" → π/180); nullopt for a unit that is
/// not one of the quantity's. The empty unit (a bare number) is 1.
std::optional<double> unitInSI(std::string_view unit, Quantity quantity);

/// The SI unit of a quantity as written in outputs: "m", "rad", "rad/s", "N·m", ...
std::string siUnit(Quantity quantity);

}  // namespace dyad
