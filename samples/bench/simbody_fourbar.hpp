// The benchmarks' four-bar as a Simbody 3.7 system (bench_simbody). Simbody's headers do
// not compile as C++20 (ambiguous reversed operator== of its index types), so the model
// lives in its own C++17 unit behind this plain interface.
#pragma once

#include <array>
#include <memory>

namespace dyad::bench {

/// The four-bar's data: pins O, P, Q, R as drawn; per link (crank, coupler, rocker) its
/// mass, centre of mass (global, as drawn) and inertia about the centre of mass.
struct FourBarModel {
    using Point = std::array<double, 2>;
    Point O{}, P{}, Q{}, R{};
    std::array<double, 3> mass{}, inertia{};
    std::array<Point, 3> com{};
    Point gravity{};
    double crankAngle = 0.0;  ///< the crank's drawn angle (its coordinate at rest)
};

/// The lean hand form's outputs: the crank torque, the four pin forces (exerted by the
/// joint's first link on its second: ground on crank at O, crank on coupler at P, coupler
/// on rocker at Q, ground on rocker at R), ω and α of coupler and rocker.
struct FourBarResult {
    double torque = 0.0;
    std::array<double, 2> FO{}, FP{}, FQ{}, FR{};
    double omega2 = 0.0, omega3 = 0.0, alpha2 = 0.0, alpha3 = 0.0;
};

class SimbodyFourBar {
public:
    explicit SimbodyFourBar(const FourBarModel& model);
    ~SimbodyFourBar();
    SimbodyFourBar(const SimbodyFourBar&) = delete;
    SimbodyFourBar& operator=(const SimbodyFourBar&) = delete;
    /// One configuration: the crank's coordinate, rate and acceleration. Positions by
    /// Simbody's projection from the previous configuration (accuracy 1e-14).
    void solve(double x, double xd, double xdd, FourBarResult& out);

private:
    struct Model;
    std::unique_ptr<Model> model_;
};

}  // namespace dyad::bench
