// parseQuantity: every unit of docs/model-format.md ("Units") converts to SI by its
// factor, and every kind of wrong input is rejected with a message that names it.
#include <doctest/doctest.h>

#include <numbers>
#include <stdexcept>

#include "dyad/core/load.hpp"
#include "dyad/core/units.hpp"

using namespace dyad;
using doctest::Approx;

namespace {
constexpr double kPi = std::numbers::pi;
double q(const char* text, Quantity quantity) { return parseQuantity(std::string_view(text), quantity); }
}  // namespace

TEST_CASE("bare numbers are SI")
{
    CHECK(q("0.25", Quantity::length) == 0.25);
    CHECK(q("  -3.5  ", Quantity::length) == -3.5);
    CHECK(q("+2", Quantity::force) == 2.0);
    CHECK(q("1e-3", Quantity::length) == 1e-3);
    CHECK(q(".5", Quantity::angle) == 0.5);
    CHECK(q("7", Quantity::number) == 7.0);
    CHECK(q("0", Quantity::mass) == 0.0);
}

TEST_CASE("lengths and angles")
{
    CHECK(q("250 mm", Quantity::length) == Approx(0.25));
    CHECK(q("250mm", Quantity::length) == Approx(0.25));
    CHECK(q("3 cm", Quantity::length) == Approx(0.03));
    CHECK(q("1.5 km", Quantity::length) == Approx(1500.0));
    CHECK(q("2 m", Quantity::length) == 2.0);
    CHECK(q("-1e2 mm", Quantity::length) == Approx(-0.1));
    CHECK(q("30 deg", Quantity::angle) == Approx(kPi / 6));
    CHECK(q("30deg", Quantity::angle) == Approx(kPi / 6));
    CHECK(q("30°", Quantity::angle) == Approx(kPi / 6));
    CHECK(q("-90 °", Quantity::angle) == Approx(-kPi / 2));
    CHECK(q("1.5 rad", Quantity::angle) == 1.5);
}

TEST_CASE("speeds and accelerations")
{
    CHECK(q("10 rad/s", Quantity::angularSpeed) == 10.0);
    CHECK(q("180 deg/s", Quantity::angularSpeed) == Approx(kPi));
    CHECK(q("60 rpm", Quantity::angularSpeed) == Approx(2 * kPi));
    CHECK(q("3000 rpm", Quantity::angularSpeed) == Approx(100 * kPi));
    CHECK(q("2 rad/s^2", Quantity::angularAcceleration) == 2.0);
    CHECK(q("2 rad/s²", Quantity::angularAcceleration) == 2.0);
    CHECK(q("90 deg/s^2", Quantity::angularAcceleration) == Approx(kPi / 2));
    CHECK(q("90 deg/s²", Quantity::angularAcceleration) == Approx(kPi / 2));
    CHECK(q("0.5 m/s", Quantity::linearSpeed) == 0.5);
    CHECK(q("500 mm/s", Quantity::linearSpeed) == Approx(0.5));
    CHECK(q("9.81 m/s^2", Quantity::linearAcceleration) == Approx(9.81));
    CHECK(q("9.81 m/s²", Quantity::linearAcceleration) == Approx(9.81));
    CHECK(q("-9810 mm/s^2", Quantity::linearAcceleration) == Approx(-9.81));
}

TEST_CASE("forces, torques, masses, inertias, stiffness, damping")
{
    CHECK(q("50 N", Quantity::force) == 50.0);
    CHECK(q("2 kN", Quantity::force) == Approx(2000.0));
    CHECK(q("300 mN", Quantity::force) == Approx(0.3));
    for (const char* text : {"5 N·m", "5 N*m", "5 Nm", "5 N.m", "5 N m", "5 N⋅m"})
        CHECK_MESSAGE(q(text, Quantity::torque) == 5.0, text);
    CHECK(q("1.5 kN·m", Quantity::torque) == Approx(1500.0));
    CHECK(q("1.5 kN*m", Quantity::torque) == Approx(1500.0));
    CHECK(q("250 N·mm", Quantity::torque) == Approx(0.25));
    CHECK(q("2 kg", Quantity::mass) == 2.0);
    CHECK(q("250 g", Quantity::mass) == Approx(0.25));
    for (const char* text : {"0.03 kg·m^2", "0.03 kg*m^2", "0.03 kg m^2", "0.03 kg·m²", "0.03 kg.m^2"})
        CHECK_MESSAGE(q(text, Quantity::inertia) == Approx(0.03), text);
    CHECK(q("300 g·cm^2", Quantity::inertia) == Approx(300e-7));
    CHECK(q("300 g*cm²", Quantity::inertia) == Approx(300e-7));
    CHECK(q("2000 N/m", Quantity::stiffness) == 2000.0);
    CHECK(q("2 N/mm", Quantity::stiffness) == Approx(2000.0));
    CHECK(q("2 kN/m", Quantity::stiffness) == Approx(2000.0));
    CHECK(q("2 N / mm", Quantity::stiffness) == Approx(2000.0));
    for (const char* text : {"5 N·s/m", "5 N*s/m", "5 Ns/m"}) CHECK_MESSAGE(q(text, Quantity::damping) == 5.0, text);
}

TEST_CASE("the string-named API of load.hpp")
{
    CHECK(parseQuantity(std::string("30 deg"), std::string("angle")) == Approx(kPi / 6));
    CHECK(parseQuantity(std::string("250 mm"), std::string("length")) == Approx(0.25));
    CHECK(parseQuantity(std::string("60 rpm"), std::string("angular speed")) == Approx(2 * kPi));
    CHECK(parseQuantity(std::string("2 kN"), std::string("force")) == Approx(2000.0));
    CHECK(parseQuantity(std::string("1 mm/s^2"), std::string("linear acceleration")) == Approx(1e-3));
    CHECK_THROWS_WITH_AS((void)parseQuantity(std::string("1"), std::string("speed")),
                         "unknown quantity 'speed' (expected one of: number, length, angle, angular speed, angular "
                         "acceleration, linear speed, linear acceleration, force, torque, mass, inertia, stiffness, "
                         "damping)",
                         std::invalid_argument);
    for (Quantity quantity :
         {Quantity::number, Quantity::length, Quantity::angle, Quantity::angularSpeed, Quantity::angularAcceleration,
          Quantity::linearSpeed, Quantity::linearAcceleration, Quantity::force, Quantity::torque, Quantity::mass,
          Quantity::inertia, Quantity::stiffness, Quantity::damping})
        CHECK((quantityFromString(toString(quantity)) == quantity));
    CHECK_FALSE(quantityFromString("speed").has_value());
}

TEST_CASE("accepted units are listed for messages")
{
    CHECK(acceptedUnits(Quantity::length) == "m, mm, cm or km");
    CHECK(acceptedUnits(Quantity::angle) == "rad, deg or °");
    CHECK(acceptedUnits(Quantity::torque) == "N·m, kN·m or N·mm");
    CHECK(acceptedUnits(Quantity::number) == "no unit");
    CHECK(describeExpected(Quantity::angularSpeed) == "an angular speed (rad/s, deg/s or rpm)");
    CHECK(describeExpected(Quantity::inertia) == "a moment of inertia (kg·m^2 or g·cm^2)");
}

TEST_CASE("a unit of the wrong kind names both kinds")
{
    CHECK_THROWS_WITH_AS((void)q("30 deg", Quantity::length),
                         "expected a length (m, mm, cm or km), got '30 deg' (an angle)", std::invalid_argument);
    CHECK_THROWS_WITH_AS((void)q("5 m/s", Quantity::angularSpeed),
                         "expected an angular speed (rad/s, deg/s or rpm), got '5 m/s' (a linear speed)",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS((void)q("5 N", Quantity::torque), "expected a torque (N·m, kN·m or N·mm), got '5 N' (a force)",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS((void)q("1 mm", Quantity::number), "expected a plain number (no unit), got '1 mm' (a length)",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS((void)q("2 kg", Quantity::inertia),
                         "expected a moment of inertia (kg·m^2 or g·cm^2), got '2 kg' (a mass)", std::invalid_argument);
}

TEST_CASE("unknown units, non-numbers, non-finite and absurd values")
{
    CHECK_THROWS_WITH_AS((void)q("3 furlong", Quantity::length),
                         "unknown unit 'furlong' in '3 furlong' (expected a length: m, mm, cm or km)",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS((void)q("30 dg", Quantity::angle),
                         "unknown unit 'dg' in '30 dg' (expected an angle: rad, deg or °; did you mean 'deg'?)",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS((void)q("2 kgm", Quantity::mass),
                         "unknown unit 'kgm' in '2 kgm' (expected a mass: kg or g; did you mean 'kg'?)",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS((void)q("3 xyz", Quantity::number), "expected a plain number (no unit), got '3 xyz'",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS((void)q("abc", Quantity::length), "expected a length (m, mm, cm or km), got 'abc'",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS((void)q("mm", Quantity::length), "expected a length (m, mm, cm or km), got 'mm'",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS((void)q("--1", Quantity::length), "expected a length (m, mm, cm or km), got '--1'",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS((void)q("   ", Quantity::force), "expected a force (N, kN or mN), got nothing",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS((void)q(".nan", Quantity::length), "expected a finite length, got '.nan'",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS((void)q(".NaN", Quantity::length), "expected a finite length, got '.NaN'",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS((void)q("-.inf", Quantity::angle), "expected a finite angle, got '-.inf'",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS((void)q(".Inf mm", Quantity::length), "expected a finite length, got '.Inf mm'",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS((void)q("inf", Quantity::mass), "expected a finite mass, got 'inf'", std::invalid_argument);
    CHECK_THROWS_WITH_AS((void)q("1e400", Quantity::length), "expected a finite length, got '1e400'",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS((void)q("2e12", Quantity::length),
                         "'2e12' is out of range for a length (magnitudes above 1e12 in SI units are not accepted)",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS((void)q("-2e9 kN", Quantity::force),
                         "'-2e9 kN' is out of range for a force (magnitudes above 1e12 in SI units are not accepted)",
                         std::invalid_argument);
    // The limit applies to the SI value: 1e12 mm is only 1e9 m.
    CHECK(q("1e12 mm", Quantity::length) == Approx(1e9));
    CHECK(q("1e12", Quantity::length) == 1e12);
}

TEST_CASE("did-you-mean suggestions")
{
    const std::vector<std::string> keys{"points", "mass", "com", "inertia", "line"};
    CHECK(didYouMean("mas", keys) == "mass");
    CHECK(didYouMean("MASS", keys) == "mass");
    CHECK(didYouMean("intertia", keys) == "inertia");
    CHECK(didYouMean("colour", keys).empty());
    CHECK(didYouMean("mass", keys).empty());  // an exact match is no typo
    const std::vector<std::string> points{"O", "P", "Q"};
    CHECK(didYouMean("X", points).empty());  // one-letter names are never "corrected"
    CHECK(didYouMean("P2", points) == "P");
    CHECK(editDistance("kitten", "sitting") == 3);
    CHECK(editDistance("", "abc") == 3);
    CHECK(editDistance("Rocker", "rocker") == 0);
}

TEST_CASE("the unit a value was written with, and back to it")
{
    const WrittenQuantity degrees = parseWrittenQuantity("30°", Quantity::angle);
    CHECK(degrees.value == Approx(kPi / 6));
    CHECK(degrees.unit == "deg");
    CHECK(parseWrittenQuantity("5 N*m", Quantity::torque).unit == "N·m");
    CHECK(parseWrittenQuantity("5 Nm", Quantity::torque).unit == "Nm");
    CHECK(parseWrittenQuantity("60 rpm", Quantity::angularSpeed).unit == "rpm");
    const WrittenQuantity bare = parseWrittenQuantity("0.5", Quantity::angle);
    CHECK(bare.value == 0.5);
    CHECK(bare.unit.empty());
    CHECK(unitInSI("deg", Quantity::angle) == Approx(kPi / 180));
    CHECK(unitInSI("mm", Quantity::length) == Approx(1e-3));
    CHECK(unitInSI("", Quantity::force) == 1.0);
    CHECK_FALSE(unitInSI("mm", Quantity::angle).has_value());
    CHECK_FALSE(unitInSI("furlong", Quantity::length).has_value());
    CHECK(siUnit(Quantity::angle) == "rad");
    CHECK(siUnit(Quantity::torque) == "N·m");
    CHECK(siUnit(Quantity::angularAcceleration) == "rad/s^2");
    CHECK(siUnit(Quantity::number).empty());
}

TEST_CASE("a long value or unit is echoed cut to 80 characters, with its length")
{
    const std::string unit(100'000, 'x');
    const std::string cut = "'" + std::string(77, 'x') + "…' (100 000 characters)";
    const std::string unknownUnit = "unknown unit " + cut + " (expected a length: m, mm, cm or km)";
    CHECK_THROWS_WITH_AS((void)parseQuantity("3 " + unit, Quantity::length), unknownUnit.c_str(),
                         std::invalid_argument);
    const std::string word = std::string(100'000, 'y');
    const std::string notNumber =
        "expected a length (m, mm, cm or km), got '" + std::string(77, 'y') + "…' (100 000 characters)";
    CHECK_THROWS_WITH_AS((void)parseQuantity(word, Quantity::length), notNumber.c_str(), std::invalid_argument);
    // A short unit keeps the whole value for context.
    CHECK_THROWS_WITH_AS((void)parseQuantity("3 " + std::string(70, 'z'), Quantity::length),
                         ("unknown unit '" + std::string(70, 'z') + "' in '3 " + std::string(70, 'z') +
                          "' (expected a length: m, mm, cm or km)")
                             .c_str(),
                         std::invalid_argument);
}
