// All assemblies of a triad (docs/numerics.md).
//
// Ternary T with points t1, t2, t3 (local), binaries b_k of length L_k from the known
// points A_k to the ternary's B_k. With θ1 the direction of B1 − A1:
//   B1 = A1 + L1 e(θ1); B2 = circles(B1, |t2 − t1|; A2, L2; σ);
//   ψ rotates t2 − t1 onto B2 − B1; B3 = B1 + R(ψ)(t3 − t1); f(θ1, σ) = |B3 − A3|² − L3².
// B2 exists where the circle discriminant h² ≥ 0. On a θ1 interval [a, b] with
// h²(a) = h²(b) = 0 the two branches meet at the edges, so σ = + from a to b followed by
// σ = − from b back to a is one closed loop on which f is continuous; where h² > 0 over
// the whole turn each σ is a loop of its own. Every loop is scanned, sign changes are
// bracketed and refined with Brent, local minima of |f| between samples are minimised
// (golden section): a minimum that changes sign gives two roots, one at |f| ≤ 1e-10·L²
// is a double root (a lock-up / singular assembly). Each root is polished by Newton on
// the group's twelve pin rows and duplicates are merged.
#include "dyad/assur/assembly.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "dyad/assur/sweep.hpp"
#include "dyad/core/log.hpp"

namespace dyad {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

double wrapAngle(double angle) { return angle - kTwoPi * std::round(angle / kTwoPi); }

/// The triad's geometry for the current inputs.
struct TriadGeometry {
    Vec2 anchor[3];       ///< A_k, global (on the known bodies)
    double length[3];     ///< L_k = |B_k − A_k| on binary k
    Vec2 tern[3];         ///< t_k: local B_k on the ternary
    Vec2 binA[3];         ///< local A_k on binary k
    Vec2 binB[3];         ///< local B_k on binary k
    double side12 = 0.0;  ///< |t2 − t1|
};

/// The scan's configuration at θ1 on branch σ (B2 clamped to the circle edge where h² < 0
/// only by round-off: `clamp`).
struct ScanPoint {
    double discriminant = -1.0;  ///< h² of the B2 circle intersection
    Vec2 b1, b2, b3;
    double f = 0.0;
};

ScanPoint evaluateScan(const TriadGeometry& t, double theta, int sigma, bool clamp)
{
    ScanPoint p;
    p.b1 = t.anchor[0] + t.length[0] * Vec2(std::cos(theta), std::sin(theta));
    const Vec2 d = t.anchor[1] - p.b1;
    const double dist = d.norm();
    if (!(dist > 0.0)) return p;
    const double along = (t.side12 * t.side12 - t.length[1] * t.length[1] + dist * dist) / (2.0 * dist);
    p.discriminant = t.side12 * t.side12 - along * along;
    if (p.discriminant < 0.0 && !clamp) return p;
    const double h = std::sqrt(std::max(0.0, p.discriminant));
    p.b2 = p.b1 + (along / dist) * d + sigma * (h / dist) * perp(d);
    const Vec2 local = t.tern[1] - t.tern[0];
    const Vec2 global = p.b2 - p.b1;
    const double norms = local.norm() * global.norm();
    const double c = local.dot(global) / norms, s = cross(local, global) / norms;
    p.b3 = p.b1 + rotate(t.tern[2] - t.tern[0], c, s);
    p.f = (p.b3 - t.anchor[2]).squaredNorm() - t.length[2] * t.length[2];
    return p;
}

/// A closed loop of the scan: θ1(u) and σ(u) for u in [0, period).
struct Loop {
    double a = 0.0, b = 0.0;  ///< edge interval (edged) or unused
    bool edged = false;  ///< σ=+ over [a, b] then σ=− back (period 2), else a full turn of `sigma` (period 2π)
    int sigma = 1;
    [[nodiscard]] double period() const { return edged ? 2.0 : kTwoPi; }
    void at(double u, double& theta, int& s) const
    {
        u -= period() * std::floor(u / period());
        if (!edged) {
            theta = u;
            s = sigma;
        }
        else if (u <= 1.0) {
            theta = a + u * (b - a);
            s = 1;
        }
        else {
            theta = b - (u - 1.0) * (b - a);
            s = -1;
        }
    }
};

/// Brent's root finder on [lo, hi] with f(lo)·f(hi) < 0 (Brent 1973, zero()).
template <class F>
double brentRoot(F&& f, double lo, double hi, double flo, double fhi)
{
    double a = lo, b = hi, fa = flo, fb = fhi;
    double c = a, fc = fa, d = b - a, e = d;
    for (int iteration = 0; iteration < 200; ++iteration) {
        if ((fb > 0.0) == (fc > 0.0)) {
            c = a;
            fc = fa;
            d = e = b - a;
        }
        if (std::abs(fc) < std::abs(fb)) {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        const double tol = 2.0 * std::numeric_limits<double>::epsilon() * std::abs(b) + 1e-300;
        const double m = 0.5 * (c - b);
        if (std::abs(m) <= tol || fb == 0.0) return b;
        if (std::abs(e) < tol || std::abs(fa) <= std::abs(fb)) {
            d = e = m;
        }
        else {
            double p, q, r;
            const double s = fb / fa;
            if (a == c) {
                p = 2.0 * m * s;
                q = 1.0 - s;
            }
            else {
                q = fa / fc;
                r = fb / fc;
                p = s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0));
                q = (q - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if (p > 0.0)
                q = -q;
            else
                p = -p;
            if (2.0 * p < std::min(3.0 * m * q - std::abs(tol * q), std::abs(e * q))) {
                e = d;
                d = p / q;
            }
            else {
                d = e = m;
            }
        }
        a = b;
        fa = fb;
        b += std::abs(d) > tol ? d : (m > 0.0 ? tol : -tol);
        fb = f(b);
    }
    return b;
}

/// Golden-section minimum of g on [lo, hi].
template <class G>
double goldenMinimum(G&& g, double lo, double hi)
{
    const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = hi - ratio * (hi - lo), x2 = lo + ratio * (hi - lo);
    double g1 = g(x1), g2 = g(x2);
    for (int iteration = 0; iteration < 100 && hi - lo > 1e-15 * (1.0 + std::abs(lo)); ++iteration) {
        if (g1 < g2) {
            hi = x2;
            x2 = x1;
            g2 = g1;
            x1 = hi - ratio * (hi - lo);
            g1 = g(x1);
        }
        else {
            lo = x1;
            x1 = x2;
            g1 = g2;
            x2 = lo + ratio * (hi - lo);
            g2 = g(x2);
        }
    }
    return g1 < g2 ? x1 : x2;
}

struct Root {
    double theta = 0.0;
    int sigma = 1;
    bool doubleRoot = false;
};

/// Roots of f on one loop.
void scanLoop(const TriadGeometry& t, const Loop& loop, int samples, double doubleTolerance, std::vector<Root>& roots,
              double& minAbs)
{
    const auto f = [&](double u) {
        double theta;
        int s;
        loop.at(u, theta, s);
        return evaluateScan(t, theta, s, true).f;
    };
    const auto add = [&](double u, bool doubleRoot) {
        Root r;
        loop.at(u, r.theta, r.sigma);
        r.doubleRoot = doubleRoot;
        roots.push_back(r);
    };
    const int n = std::max(16, samples);
    const double h = loop.period() / n;
    std::vector<double> values(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) values[static_cast<std::size_t>(i)] = f(i * h);
    const auto value = [&](int i) { return values[static_cast<std::size_t>(((i % n) + n) % n)]; };
    for (int i = 0; i < n; ++i) {
        const double fi = value(i), fn = value(i + 1), fp = value(i - 1);
        minAbs = std::min(minAbs, std::abs(fi));
        if (fi == 0.0) {
            add(i * h, false);
            continue;
        }
        if (fn != 0.0 && (fi > 0.0) != (fn > 0.0)) {
            add(brentRoot(f, i * h, (i + 1) * h, fi, fn), false);
            continue;
        }
        // A local minimum of |f| without a sign change around it: two close roots or a double root.
        if ((fp > 0.0) == (fi > 0.0) && (fn > 0.0) == (fi > 0.0) && std::abs(fi) <= std::abs(fp) &&
            std::abs(fi) < std::abs(fn)) {
            const double side = fi > 0.0 ? 1.0 : -1.0;
            const double lo = (i - 1) * h, hi = (i + 1) * h;
            const double u = goldenMinimum([&](double v) { return side * f(v); }, lo, hi);
            const double fu = f(u);
            minAbs = std::min(minAbs, std::abs(fu));
            if (side * fu < 0.0) {
                add(brentRoot(f, lo, u, fp, fu), false);
                add(brentRoot(f, u, hi, fu, fn), false);
            }
            else if (std::abs(fu) <= doubleTolerance) {
                add(u, true);
            }
        }
    }
}

/// Poses of the group's links for a root of the scan, angles nearest `reference`.
std::vector<BodyState> posesFor(const TriadGeometry& t, const Group& group, const ScanPoint& p,
                                std::span<const BodyState> reference)
{
    std::vector<BodyState> poses(4);
    const auto place = [&](std::size_t k, const Vec2& localFrom, const Vec2& localTo, const Vec2& globalFrom,
                           const Vec2& globalTo) {
        const Vec2 l = localTo - localFrom, g = globalTo - globalFrom;
        const double angle = std::atan2(cross(l, g), l.dot(g));
        const double near = reference[group.links[k].index()].phi;
        poses[k].setAngle(near + wrapAngle(angle - near));
        poses[k].r = globalFrom - poses[k].turn(localFrom);
    };
    place(0, t.tern[0], t.tern[1], p.b1, p.b2);
    const Vec2 b[3] = {p.b1, p.b2, p.b3};
    for (std::size_t k = 0; k < 3; ++k) place(k + 1, t.binA[k], t.binB[k], t.anchor[k], b[k]);
    return poses;
}

}  // namespace

double groupDistance(const Mechanism& mechanism, const Group& group, std::span<const BodyState> a,
                     std::span<const BodyState> b)
{
    const double length = mechanism.lengthScale();
    double sum = 0.0;
    for (LinkId link : group.links) {
        const BodyState& p = a[link.index()];
        const BodyState& q = b[link.index()];
        sum += (p.r - q.r).squaredNorm();
        const double dphi = length * wrapAngle(p.phi - q.phi);
        sum += dphi * dphi;
    }
    return std::sqrt(sum);
}

int nearestAssembly(const Mechanism& mechanism, const Group& group, const Assemblies& assemblies,
                    std::span<const BodyState> state)
{
    int best = -1;
    double bestDistance = std::numeric_limits<double>::infinity();
    std::vector<BodyState> trial(state.begin(), state.end());
    for (std::size_t s = 0; s < assemblies.solutions.size(); ++s) {
        applyAssembly(group, assemblies.solutions[s], trial);
        const double d = groupDistance(mechanism, group, trial, state);
        if (d < bestDistance) {
            bestDistance = d;
            best = static_cast<int>(s);
        }
    }
    return best;
}

void applyAssembly(const Group& group, const Assembly& assembly, std::span<BodyState> bodies)
{
    for (std::size_t k = 0; k < group.links.size() && k < assembly.poses.size(); ++k) {
        BodyState& b = bodies[group.links[k].index()];
        b.r = assembly.poses[k].r;
        b.setAngle(assembly.poses[k].phi);
    }
}

Assemblies triadAssemblies(const Mechanism& mechanism, const Plan& plan, const Group& group,
                           std::span<const BodyState> bodies, const AssemblyOptions& options)
{
    if (group.kind != GroupKind::triad || group.links.size() != 4 || group.internalJoints.size() != 3 ||
        group.externalJoints.size() != 3)
        throw std::invalid_argument(fmt::format("triadAssemblies: group {} is not a triad", group.label(mechanism)));
    if (bodies.size() != mechanism.links().size())
        throw std::invalid_argument("triadAssemblies: the state must hold one BodyState per link");

    const double length = mechanism.lengthScale();
    TriadGeometry t;
    const LinkId ternary = group.links[0];
    for (std::size_t k = 0; k < 3; ++k) {
        const LinkId binary = group.links[k + 1];
        const Joint& internal = mechanism.joint(group.internalJoints[k]);
        const Joint& external = mechanism.joint(group.externalJoints[k]);
        const LinkId known = external.links[0] == binary ? external.links[1] : external.links[0];
        t.anchor[k] = bodies[known.index()].position(mechanism.local(known, external.at));
        t.tern[k] = mechanism.local(ternary, internal.at);
        t.binA[k] = mechanism.local(binary, external.at);
        t.binB[k] = mechanism.local(binary, internal.at);
        t.length[k] = (t.binB[k] - t.binA[k]).norm();
    }
    t.side12 = (t.tern[1] - t.tern[0]).norm();

    Assemblies result;
    const double degenerate = 1e-9 * length;
    if (t.length[0] <= degenerate || t.length[1] <= degenerate || t.side12 <= degenerate) {
        result.outcome = Outcome{StepStatus::cannotAssemble, group.label(mechanism), "position",
                                 "degenerate link length / L", std::min({t.length[0], t.length[1], t.side12}) / length};
        return result;
    }

    // The loops of the scan: intervals of θ1 where B2 exists.
    const int n = std::clamp(options.samples, 360, 100000);
    std::vector<double> discriminant(static_cast<std::size_t>(n));
    int feasible = 0;
    double largestDiscriminant = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
        discriminant[static_cast<std::size_t>(i)] = evaluateScan(t, kTwoPi * i / n, 1, false).discriminant;
        largestDiscriminant = std::max(largestDiscriminant, discriminant[static_cast<std::size_t>(i)]);
        if (discriminant[static_cast<std::size_t>(i)] >= 0.0) ++feasible;
    }
    const auto ok = [&](int i) { return discriminant[static_cast<std::size_t>(((i % n) + n) % n)] >= 0.0; };
    std::vector<Loop> loops;
    if (feasible == n) {
        loops.push_back(Loop{0.0, 0.0, false, 1});
        loops.push_back(Loop{0.0, 0.0, false, -1});
    }
    else if (feasible > 0) {
        // The edge between a feasible and an infeasible sample, by bisection on h².
        const auto edge = [&](double feasibleTheta, double infeasibleTheta) {
            for (int b = 0; b < 80; ++b) {
                const double mid = 0.5 * (feasibleTheta + infeasibleTheta);
                (evaluateScan(t, mid, 1, false).discriminant >= 0.0 ? feasibleTheta : infeasibleTheta) = mid;
            }
            return feasibleTheta;
        };
        for (int i = 0; i < n; ++i) {
            if (!ok(i) || ok(i - 1)) continue;  // i starts a feasible run
            int j = i;
            while (ok(j + 1)) ++j;
            const double h = kTwoPi / n;
            const double a = edge(i * h, (i - 1) * h);
            const double b = edge(j * h, (j + 1) * h);
            loops.push_back(Loop{a, b, true, 1});
        }
    }
    if (loops.empty()) {
        result.outcome = Outcome{StepStatus::cannotAssemble, group.label(mechanism), "position",
                                 "circle discriminant / L^2", largestDiscriminant / (length * length)};
        return result;
    }

    std::vector<Root> roots;
    double minAbs = std::numeric_limits<double>::infinity();
    const double doubleTolerance = 1e-10 * length * length;  // docs/numerics.md: ε ≈ 1e-10·L²
    for (const Loop& loop : loops) {
        const int samples = loop.edged ? std::max(16, static_cast<int>(std::ceil(n * (loop.b - loop.a) / kTwoPi))) : n;
        scanLoop(t, loop, loop.edged ? 2 * samples : samples, doubleTolerance, roots, minAbs);
    }

    // Polish each root with Newton on the group's rows, merge duplicates.
    const double scale = std::max(length, 1.0);
    std::vector<BodyState> work(bodies.begin(), bodies.end());
    GroupWorkspace w;
    const auto rows = static_cast<Eigen::Index>(group.rows.size());
    w.jacobian.resize(rows, 3 * static_cast<Eigen::Index>(group.links.size()));
    w.residual.resize(rows);
    w.step.resize(rows);
    w.rhs.resize(rows);
    for (const Root& root : roots) {
        const ScanPoint p = evaluateScan(t, root.theta, root.sigma, true);
        Assembly candidate;
        candidate.poses = posesFor(t, group, p, bodies);
        candidate.theta1 = root.theta - kTwoPi * std::floor(root.theta / kTwoPi);
        candidate.sigma = root.sigma;
        applyAssembly(group, candidate, work);
        double best = std::numeric_limits<double>::infinity();
        std::vector<BodyState> bestState = work;
        for (int iteration = 0; iteration < 30; ++iteration) {
            assembleGroup(mechanism, plan, group, work, std::span<const double>(), w, true);
            const double norm = w.residual.lpNorm<Eigen::Infinity>();
            if (norm < best) {
                best = norm;
                bestState = work;
            }
            else if (iteration > 3) {
                break;
            }
            if (norm <= 1e-15 * scale) break;
            w.lu.compute(w.jacobian);
            w.step = w.lu.solve(-w.residual);
            if (!w.step.allFinite()) break;
            unscaleColumns(w.step, length);
            for (std::size_t k = 0; k < group.links.size(); ++k) {
                BodyState& b = work[group.links[k].index()];
                const auto i = static_cast<Eigen::Index>(3 * k);
                b.r += Vec2(w.step[i], w.step[i + 1]);
                b.setAngle(b.phi + w.step[i + 2]);
            }
        }
        work = bestState;
        assembleGroup(mechanism, plan, group, work, std::span<const double>(), w, true);
        w.lu.compute(w.jacobian);
        candidate.residual = w.residual.lpNorm<Eigen::Infinity>();
        candidate.rcond = w.lu.rcond();
        const double determinant = w.lu.determinant();
        candidate.determinantSign = determinant > 0.0 ? 1 : (determinant < 0.0 ? -1 : 0);
        candidate.singular = root.doubleRoot || !(candidate.rcond >= kSingularRcond);
        for (std::size_t k = 0; k < group.links.size(); ++k) {
            const BodyState& b = work[group.links[k].index()];
            candidate.poses[k].r = b.r;
            candidate.poses[k].setAngle(b.phi);
        }
        if (!(candidate.residual <= 1e-9 * scale)) {
            logger()->debug("triadAssemblies: a root of the scan at theta1 = {} did not polish (residual {:.3g})",
                            root.theta, candidate.residual);
            continue;
        }
        bool duplicate = false;
        std::vector<BodyState> other(work);
        for (Assembly& known : result.solutions) {
            applyAssembly(group, known, other);
            if (groupDistance(mechanism, group, other, work) <= 1e-7 * length) {
                duplicate = true;
                known.singular = known.singular || candidate.singular;
                break;
            }
        }
        if (!duplicate) result.solutions.push_back(std::move(candidate));
    }
    std::sort(result.solutions.begin(), result.solutions.end(), [](const Assembly& a, const Assembly& b) {
        return a.theta1 != b.theta1 ? a.theta1 < b.theta1 : a.sigma > b.sigma;
    });
    if (result.solutions.empty())
        result.outcome = Outcome{StepStatus::cannotAssemble, group.label(mechanism), "position", "min |f| / L^2",
                                 (std::isfinite(minAbs) ? minAbs : 0.0) / (length * length)};
    return result;
}

}  // namespace dyad
