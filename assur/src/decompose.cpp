// Structural analysis: the body–bar graph of the constraint rows, the (3,3) pebble game,
// strongly connected components as Assur groups, their solve order, classification and
// the numeric rank check at the drawn configuration (docs/theory.md).
#include <fmt/format.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseQR>
#include <algorithm>
#include <array>
#include <functional>
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/strong_components.hpp>
#include <numeric>
#include <queue>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "dyad/assur/closed_form.hpp"
#include "dyad/assur/data.hpp"
#include "dyad/assur/equations.hpp"
#include "dyad/assur/graph.hpp"
#include "dyad/assur/plan.hpp"

namespace dyad {
namespace {

constexpr double kRankTolerance = 1e-9;      // smallest / largest singular value of a group's Jacobian
constexpr std::size_t kListedElements = 12;  // names listed in a message before "and N more"

std::string ownerElement(const Mechanism& m, const Row& row)
{
    if (row.joint) return "joints." + m.joint(*row.joint).name;
    return "actuators." + m.actuator(*row.actuator).name;
}

SourceLocation ownerWhere(const Mechanism& m, const Row& row)
{
    if (row.joint) return m.joint(*row.joint).where;
    return m.actuator(*row.actuator).where;
}

std::string ownerName(const Mechanism& m, const Row& row)
{
    if (row.joint) return fmt::format("joint '{}'", m.joint(*row.joint).name);
    return fmt::format("actuator '{}'", m.actuator(*row.actuator).name);
}

/// "joint 'O', joint 'P', actuator 'motor'" for the rows' owners, each once, in row order.
std::string ownerList(const Mechanism& m, const std::vector<Row>& rows, const std::vector<std::uint32_t>& which)
{
    std::vector<std::string> names;
    for (std::uint32_t r : which) {
        std::string name = ownerName(m, rows[r]);
        if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(std::move(name));
    }
    std::string text;
    for (std::size_t k = 0; k < names.size() && k < kListedElements; ++k) {
        if (k > 0) text += ", ";
        text += names[k];
    }
    if (names.size() > kListedElements) text += fmt::format(" and {} more", names.size() - kListedElements);
    return text;
}

std::string linkList(const Mechanism& m, const std::vector<std::uint32_t>& links)
{
    std::string text;
    for (std::size_t k = 0; k < links.size() && k < kListedElements; ++k) {
        if (k > 0) text += ", ";
        text += m.link(LinkId{links[k]}).name;
    }
    if (links.size() > kListedElements) text += fmt::format(" and {} more", links.size() - kListedElements);
    return text;
}

SourceLocation fileOnly(const Mechanism& m) { return SourceLocation{m.sourceFile(), 0, 0}; }

/// The smallest rigid block holding u and v (tight sets holding both are closed under
/// intersection, so it is unique): drop each vertex in turn while u, v stay rigid in the
/// rows accepted so far. Only for blocks of moderate size (error path).
std::vector<std::uint32_t> minimalBlock(const std::vector<Row>& rows, const std::vector<std::uint32_t>& edgeOfRow,
                                        std::uint32_t before, std::uint32_t u, std::uint32_t v,
                                        std::vector<std::uint32_t> block, std::size_t vertexCount)
{
    constexpr std::size_t kLargestMinimized = 200;
    if (block.size() > kLargestMinimized) return block;
    std::vector<std::uint32_t> local(vertexCount, PebbleGame::kNone);
    const std::vector<std::uint32_t> candidates = block;
    for (std::uint32_t w : candidates) {
        if (w == u || w == v) continue;
        std::vector<std::uint32_t> smaller;
        for (std::uint32_t x : block)
            if (x != w) smaller.push_back(x);
        for (std::uint32_t k = 0; k < smaller.size(); ++k) local[smaller[k]] = k;
        PebbleGame game(smaller.size());
        for (std::uint32_t r = 0; r < before; ++r) {
            if (edgeOfRow[r] == PebbleGame::kNone) continue;
            const std::uint32_t a = local[rows[r].links[0].index()];
            const std::uint32_t b = local[rows[r].links[1].index()];
            if (a != PebbleGame::kNone && b != PebbleGame::kNone) game.addEdge(a, b);
        }
        const bool rigid = game.addEdge(local[u], local[v]) == PebbleGame::kNone;
        for (std::uint32_t x : smaller) local[x] = PebbleGame::kNone;
        if (rigid) block = std::move(smaller);
    }
    return block;
}

/// The pebble game (docs/theory.md): plays every row, filling the edge id of each row;
/// returns the error naming the first redundant row, if any.
std::optional<ModelError> playRows(const Mechanism& m, const std::vector<Row>& rows, PebbleGame& game,
                                   std::vector<std::uint32_t>& edgeOfRow)
{
    edgeOfRow.assign(rows.size(), PebbleGame::kNone);
    std::vector<std::uint32_t> rejected;
    std::vector<std::uint32_t> block;  // rigid block holding the ends of the first rejected row
    for (std::uint32_t r = 0; r < rows.size(); ++r) {
        const std::uint32_t u = rows[r].links[0].index();
        const std::uint32_t v = rows[r].links[1].index();
        edgeOfRow[r] = game.addEdge(u, v);
        if (edgeOfRow[r] != PebbleGame::kNone) continue;
        if (rejected.empty()) {
            const std::array<std::uint32_t, 2> ends{u, v};
            block = game.reach(ends);
        }
        rejected.push_back(r);
    }
    if (rejected.empty()) return std::nullopt;

    const std::uint32_t first = rejected.front();
    const Row& row = rows[first];
    block = minimalBlock(rows, edgeOfRow, first, row.links[0].index(), row.links[1].index(), std::move(block),
                         game.vertexCount());
    const auto inBlock = [&](LinkId l) { return std::binary_search(block.begin(), block.end(), l.index()); };
    std::vector<std::uint32_t> through;
    for (std::uint32_t r = 0; r < first; ++r)
        if (edgeOfRow[r] != PebbleGame::kNone && inBlock(rows[r].links[0]) && inBlock(rows[r].links[1]))
            through.push_back(r);
    std::vector<std::uint32_t> blockLinks;
    for (std::uint32_t l : block)
        if (l != kGround.index()) blockLinks.push_back(l);
    const std::string excess = fmt::format("the mechanism is over-constrained by {}", rejected.size());
    const bool jointsOnly = std::all_of(through.begin(), through.end(), [&](std::uint32_t r) { return rows[r].joint; });
    if (row.actuator && jointsOnly && !through.empty()) {
        // The joints alone close a loop that is rigid by the count: the redundancy is in the
        // loop, whose last joint in file order is the one that closed it; the actuator
        // (played after every joint) only finds it.
        const Row& closing = rows[through.back()];
        return ModelError(ownerWhere(m, closing), ownerElement(m, closing),
                          fmt::format("redundant constraint: {} closes a loop of {} that holds links {} rigid by the "
                                      "constraint count, so actuator '{}' has nothing to drive there ({}; if the "
                                      "loop moves, its geometry is special, e.g. parallel bars: remove a joint of "
                                      "the loop or make one a slot)",
                                      ownerName(m, closing), ownerList(m, rows, through), linkList(m, blockLinks),
                                      m.actuator(*row.actuator).name, excess));
    }
    if (row.joint) {
        std::vector<std::uint32_t> others;  // the loop without the closing joint's own rows
        for (std::uint32_t r : through)
            if (rows[r].joint != row.joint) others.push_back(r);
        return ModelError(ownerWhere(m, row), ownerElement(m, row),
                          fmt::format("redundant constraint: {} closes a loop through {}, which already holds links "
                                      "'{}' and '{}' rigid relative to each other by the constraint count ({})",
                                      ownerName(m, row), ownerList(m, rows, others), m.link(row.links[0]).name,
                                      m.link(row.links[1]).name, excess));
    }
    return ModelError(
        ownerWhere(m, row), ownerElement(m, row),
        fmt::format("redundant constraint: by the constraint count, links '{}' and '{}' are already "
                    "rigid relative to each other through {} ({})",
                    m.link(row.links[0]).name, m.link(row.links[1]).name, ownerList(m, rows, through), excess));
}

/// The angle-type rows must form a forest, else a rotation is fixed twice (PPP): the error
/// naming the loop, if any.
std::optional<ModelError> checkAngleForest(const Mechanism& m, const std::vector<Row>& rows)
{
    const std::size_t n = m.links().size();
    std::vector<std::uint32_t> parent(n);
    std::iota(parent.begin(), parent.end(), 0u);
    const auto find = [&](std::uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    std::vector<std::uint32_t> angleRows;
    for (std::uint32_t r = 0; r < rows.size(); ++r) {
        if (!rows[r].angleType()) continue;
        const std::uint32_t a = find(rows[r].links[0].index());
        const std::uint32_t b = find(rows[r].links[1].index());
        if (a != b) {
            parent[a] = b;
            angleRows.push_back(r);
            continue;
        }
        // The loop: the forest path between the two ends, found by BFS over earlier angle rows.
        const std::uint32_t from = rows[r].links[0].index();
        const std::uint32_t to = rows[r].links[1].index();
        std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> adjacency(n);  // (neighbour, row)
        for (std::uint32_t k : angleRows) {
            adjacency[rows[k].links[0].index()].emplace_back(rows[k].links[1].index(), k);
            adjacency[rows[k].links[1].index()].emplace_back(rows[k].links[0].index(), k);
        }
        std::vector<std::uint32_t> cameBy(n, PebbleGame::kNone), previous(n, PebbleGame::kNone);
        std::vector<bool> seen(n, false);
        std::queue<std::uint32_t> queue;
        queue.push(from);
        seen[from] = true;
        while (!queue.empty()) {
            const std::uint32_t w = queue.front();
            queue.pop();
            for (auto [next, k] : adjacency[w]) {
                if (seen[next]) continue;
                seen[next] = true;
                cameBy[next] = k;
                previous[next] = w;
                queue.push(next);
            }
        }
        std::vector<std::uint32_t> loopRows, loopLinks{to};
        for (std::uint32_t w = to; w != from; w = previous[w]) {
            loopRows.push_back(cameBy[w]);
            loopLinks.push_back(previous[w]);
        }
        std::sort(loopRows.begin(), loopRows.end());
        std::sort(loopLinks.begin(), loopLinks.end());
        return ModelError(ownerWhere(m, rows[r]), ownerElement(m, rows[r]),
                          fmt::format("redundant rotation constraint: with {} it closes a loop of angle constraints "
                                      "through links {}, which fixes a relative rotation twice and leaves a motion "
                                      "free (e.g. three prismatic joints in a loop, PPP)",
                                      ownerList(m, rows, loopRows), linkList(m, loopLinks)));
    }
    return std::nullopt;
}

/// After the game: every body pinned, else the error naming the missing drivers and the
/// loose links.
std::optional<ModelError> checkDeterminate(const Mechanism& m, PebbleGame& game, std::span<const ActuatorId> actuators)
{
    const std::size_t freePebbles = game.freePebbles();
    if (freePebbles <= PebbleGame::kTrivial) return std::nullopt;
    const std::size_t missing = freePebbles - PebbleGame::kTrivial;
    const std::size_t locked = actuators.size();

    // With 3 pebbles held on ground, a body is loose iff it can reach a free pebble.
    game.gather(0);
    const std::size_t n = game.vertexCount();
    std::vector<std::vector<std::uint32_t>> into(n);
    for (std::uint32_t e = 0; e < game.edgeCount(); ++e) into[game.head(e)].push_back(game.tail(e));
    std::vector<bool> loose(n, false);
    std::vector<std::uint32_t> stack;
    for (std::uint32_t v = 1; v < n; ++v)
        if (game.pebbles(v) > 0) {
            loose[v] = true;
            stack.push_back(v);
        }
    while (!stack.empty()) {
        const std::uint32_t w = stack.back();
        stack.pop_back();
        for (std::uint32_t t : into[w])
            if (t != 0 && !loose[t]) {
                loose[t] = true;
                stack.push_back(t);
            }
    }
    std::vector<std::uint32_t> looseLinks;
    for (std::uint32_t v = 1; v < n; ++v)
        if (loose[v]) looseLinks.push_back(v);

    // Point at the first link left loose: that is where a joint or an actuator is missing.
    const SourceLocation where = looseLinks.empty() ? fileOnly(m) : m.link(LinkId{looseLinks.front()}).where;
    const std::string element =
        looseLinks.empty() ? std::string("actuators") : "links." + m.link(LinkId{looseLinks.front()}).name;
    return ModelError(where.line > 0 ? where : fileOnly(m), where.line > 0 ? element : std::string("actuators"),
                      fmt::format("{} driver{} missing: the mechanism has {} DOF but {} (links not positioned: {})",
                                  missing, missing == 1 ? "" : "s", missing + locked,
                                  locked == 1 ? std::string("1 actuator locks a coordinate")
                                              : fmt::format("{} actuators lock coordinates", locked),
                                  linkList(m, looseLinks)));
}

/// Rank of the group's square Jacobian at the drawn configuration, angle columns scaled by
/// the length scale and angle rows multiplied by it (docs/numerics.md): an SVD
/// for small groups, a sparse rank-revealing QR for large ones (rows have ≤ 6 entries).
int groupRank(const Mechanism& m, const std::vector<Row>& rows, const Group& g, std::span<const BodyState> bodies,
              const std::vector<double>& rowCoordinate, std::vector<int>& column)
{
    constexpr std::size_t kLargestDense = 40;  // bodies
    const auto size = static_cast<Eigen::Index>(3 * g.links.size());
    if (size == 0) return 0;
    for (std::size_t k = 0; k < g.links.size(); ++k) column[g.links[k].index()] = static_cast<int>(3 * k);
    const double scale = m.lengthScale();
    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(6 * g.rows.size());
    for (std::size_t i = 0; i < g.rows.size(); ++i) {
        const Row& row = rows[g.rows[i]];
        const RowTerms terms = evaluateRow(m, row, bodies, rowCoordinate[g.rows[i]]);
        const double rowScale = row.angleType() ? scale : 1.0;
        const auto r = static_cast<int>(i);
        for (int end = 0; end < 2; ++end) {
            const int c = column[row.links[end].index()];
            if (c < 0) continue;
            const auto& d = end == 0 ? terms.d0 : terms.d1;
            entries.emplace_back(r, c, rowScale * d[0]);
            entries.emplace_back(r, c + 1, rowScale * d[1]);
            entries.emplace_back(r, c + 2, rowScale * d[2] / scale);
        }
    }
    for (LinkId l : g.links) column[l.index()] = -1;
    Eigen::SparseMatrix<double> jacobian(static_cast<Eigen::Index>(g.rows.size()), size);
    jacobian.setFromTriplets(entries.begin(), entries.end());  // sums duplicates
    if (g.links.size() <= kLargestDense) {
        const Eigen::MatrixXd dense(jacobian);
        const Eigen::JacobiSVD<Eigen::MatrixXd> svd(dense);
        const auto& sigma = svd.singularValues();
        const double largest = sigma(0);
        if (!(largest > 0.0)) return 0;
        int rank = 0;
        for (Eigen::Index k = 0; k < sigma.size(); ++k)
            if (sigma(k) > kRankTolerance * largest) ++rank;
        return rank;
    }
    jacobian.makeCompressed();
    double largestColumn = 0.0;
    for (Eigen::Index c = 0; c < size; ++c) largestColumn = std::max(largestColumn, jacobian.col(c).norm());
    if (!(largestColumn > 0.0)) return 0;
    Eigen::SparseQR<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> qr;
    qr.setPivotThreshold(kRankTolerance * largestColumn);
    qr.compute(jacobian);
    if (qr.info() != Eigen::Success) return 0;
    return static_cast<int>(qr.rank());
}

/// The Assur (Artobolevsky) class of a group of links and joints only: the number of pairs
/// of its most complex closed contour of internal joints, or, without such a contour, the
/// number of pairs on its most connected link (a dyad's link has 2: class II; a triad's
/// ternary link 3: class III; a four-link contour: class IV). A pin in a slot (a higher pair)
/// counts as the binary link with two lower pairs that replaces it. The contour search is a
/// depth-first enumeration of simple cycles, bounded to kContourSearchSteps visits (groups of
/// a dozen links finish well within it; beyond, the longest contour found so far counts).
int artobolevskyClass(const Mechanism& m, const Group& g)
{
    constexpr long kContourSearchSteps = 200'000;
    const auto node = [&](LinkId l) -> int {
        const auto at = std::find(g.links.begin(), g.links.end(), l);
        return at == g.links.end() ? -1 : static_cast<int>(at - g.links.begin());
    };
    std::vector<std::vector<int>> adjacent(g.links.size());
    std::vector<int> pairs(g.links.size(), 0);
    for (JointId j : g.internalJoints) {
        const Joint& joint = m.joint(j);
        const int a = node(joint.links[0]), b = node(joint.links[1]);
        ++pairs[static_cast<std::size_t>(a)];
        ++pairs[static_cast<std::size_t>(b)];
        if (joint.type == JointType::slot) {  // the replacing binary link: a node of its own
            const int v = static_cast<int>(adjacent.size());
            adjacent.push_back({a, b});
            pairs.push_back(2);
            adjacent[static_cast<std::size_t>(a)].push_back(v);
            adjacent[static_cast<std::size_t>(b)].push_back(v);
            continue;
        }
        adjacent[static_cast<std::size_t>(a)].push_back(b);
        adjacent[static_cast<std::size_t>(b)].push_back(a);
    }
    for (JointId j : g.externalJoints) {
        const Joint& joint = m.joint(j);
        const int a = node(joint.links[0]) >= 0 ? node(joint.links[0]) : node(joint.links[1]);
        if (a >= 0) ++pairs[static_cast<std::size_t>(a)];
    }
    int best = std::max(2, *std::max_element(pairs.begin(), pairs.end()));
    // Longest simple cycle: paths from each start through higher-numbered nodes only.
    long visits = 0;
    std::vector<bool> onPath(adjacent.size(), false);
    std::function<void(int, int, int)> extend = [&](int start, int at, int length) {
        if (++visits > kContourSearchSteps) return;
        for (int next : adjacent[static_cast<std::size_t>(at)]) {
            if (next == start && length >= 3) best = std::max(best, length);
            if (next <= start || onPath[static_cast<std::size_t>(next)]) continue;
            onPath[static_cast<std::size_t>(next)] = true;
            extend(start, next, length + 1);
            onPath[static_cast<std::size_t>(next)] = false;
        }
    };
    for (int start = 0; start < static_cast<int>(adjacent.size()) && visits <= kContourSearchSteps; ++start) {
        onPath[static_cast<std::size_t>(start)] = true;
        extend(start, start, 1);
        onPath[static_cast<std::size_t>(start)] = false;
    }
    return best;
}

/// Classification of the groups and the closed-form contract of closed_form.hpp.
void classifyKind(const Mechanism& m, const Plan& plan, Group& g)
{
    const std::vector<Row>& rows = plan.rows;
    g.kind = GroupKind::generic;
    g.assurClass = 0;
    const auto inGroup = [&](LinkId l) { return std::find(g.links.begin(), g.links.end(), l) != g.links.end(); };

    if (g.links.size() == 1) {
        g.assurClass = 1;
        g.kind = closedFormUnitKind(m, plan, g).value_or(GroupKind::unit);
        return;
    }

    for (std::uint32_t r : g.rows)
        if (!rows[r].joint) return;  // actuator rows: generic
    const auto allPairs = [&](auto accept) {
        for (JointId j : g.internalJoints)
            if (!accept(m.joint(j).type)) return false;
        for (JointId j : g.externalJoints)
            if (!accept(m.joint(j).type)) return false;
        return true;
    };
    // The group link of an external joint.
    const auto innerEnd = [&](JointId j) {
        const Joint& joint = m.joint(j);
        return inGroup(joint.links[0]) ? joint.links[0] : joint.links[1];
    };

    if (g.links.size() == 2) {
        if (!allPairs([](JointType t) { return t != JointType::slot; })) return;
        if (g.internalJoints.size() != 1 || g.externalJoints.size() != 2) return;
        JointId onFirst = g.externalJoints[0], onSecond = g.externalJoints[1];
        if (innerEnd(onFirst) == innerEnd(onSecond)) return;
        if (innerEnd(onFirst) != g.links[0]) std::swap(onFirst, onSecond);
        LinkId i = g.links[0], j = g.links[1];
        const bool firstRevolute = m.joint(onFirst).type == JointType::revolute;
        const bool secondRevolute = m.joint(onSecond).type == JointType::revolute;
        if (!firstRevolute && secondRevolute) {  // i carries the revolute external joint when possible
            std::swap(i, j);
            std::swap(onFirst, onSecond);
        }
        const auto letter = [&](JointId joint) { return m.joint(joint).type == JointType::revolute ? 'R' : 'P'; };
        const std::string name{letter(onFirst), letter(g.internalJoints[0]), letter(onSecond)};
        // (i carries the revolute external joint when one is: never PRR or PPR)
        struct Word {
            std::string_view letters;
            GroupKind kind;
        };
        static constexpr std::array<Word, 5> kDyads{{{"RRR", GroupKind::RRR},
                                                     {"RRP", GroupKind::RRP},
                                                     {"RPR", GroupKind::RPR},
                                                     {"PRP", GroupKind::PRP},
                                                     {"RPP", GroupKind::RPP}}};
        const auto found = std::find_if(kDyads.begin(), kDyads.end(), [&](const Word& w) { return w.letters == name; });
        if (found == kDyads.end()) return;
        g.kind = found->kind;
        g.assurClass = 2;
        g.links = {i, j};
        g.externalJoints = {onFirst, onSecond};
        return;
    }

    if (g.links.size() == 4) {
        if (!allPairs([](JointType t) { return t == JointType::revolute; })) return;
        if (g.internalJoints.size() != 3 || g.externalJoints.size() != 3) return;
        // The ternary link: an end of every internal joint.
        for (LinkId ternary : g.links) {
            std::vector<std::pair<LinkId, JointId>> binaries;  // (binary link, internal joint)
            for (JointId j : g.internalJoints) {
                const Joint& joint = m.joint(j);
                if (joint.links[0] == ternary)
                    binaries.emplace_back(joint.links[1], j);
                else if (joint.links[1] == ternary)
                    binaries.emplace_back(joint.links[0], j);
            }
            if (binaries.size() != 3) continue;
            std::sort(binaries.begin(), binaries.end());
            if (binaries[0].first == binaries[1].first || binaries[1].first == binaries[2].first) return;
            std::vector<JointId> externals;
            for (const auto& [binary, internal] : binaries) {
                (void)internal;
                JointId external{};
                int count = 0;
                for (JointId j : g.externalJoints)
                    if (innerEnd(j) == binary) {
                        external = j;
                        ++count;
                    }
                if (count != 1) return;
                externals.push_back(external);
            }
            g.kind = GroupKind::triad;
            g.assurClass = 3;
            g.links = {ternary, binaries[0].first, binaries[1].first, binaries[2].first};
            g.internalJoints = {binaries[0].second, binaries[1].second, binaries[2].second};
            g.externalJoints = externals;
            return;
        }
    }
}

/// Kind and class: a generic group of links and joints only (no driver's row) gets its
/// Assur class; one holding a driver's locked coordinate keeps class 0 (not an Assur group).
void classify(const Mechanism& m, const Plan& plan, Group& g)
{
    const std::vector<Row>& rows = plan.rows;
    classifyKind(m, plan, g);
    if (g.kind != GroupKind::generic || g.links.size() < 2) return;
    for (std::uint32_t r : g.rows)
        if (!rows[r].joint) return;
    g.assurClass = artobolevskyClass(m, g);
}

/// Fills rows' joints and drivers of a group whose links and rows are set.
void fillJoints(const Mechanism& m, const std::vector<Row>& rows, Group& g)
{
    const auto inGroup = [&](LinkId l) { return std::find(g.links.begin(), g.links.end(), l) != g.links.end(); };
    std::set<JointId> internal, external;
    std::vector<ActuatorId> drivers;
    for (std::uint32_t r : g.rows) {
        const Row& row = rows[r];
        if (row.joint) {
            const Joint& joint = m.joint(*row.joint);
            (inGroup(joint.links[0]) && inGroup(joint.links[1]) ? internal : external).insert(*row.joint);
        }
        else if (std::find(drivers.begin(), drivers.end(), *row.actuator) == drivers.end()) {
            drivers.push_back(*row.actuator);
        }
    }
    g.internalJoints.assign(internal.begin(), internal.end());
    g.externalJoints.assign(external.begin(), external.end());
    g.drivers = std::move(drivers);
}

}  // namespace

Decomposition tryDecompose(const Mechanism& mechanism, std::span<const ActuatorId> actuators, Method method)
{
    Plan plan;
    plan.method = method;
    plan.actuators.assign(actuators.begin(), actuators.end());
    plan.rows = constraintRows(mechanism, actuators);
    const std::vector<Row>& rows = plan.rows;
    const std::size_t n = mechanism.links().size();
    plan.groupOfLink.assign(n, -1);

    // The game, its checks, then drain the 3 free pebbles onto ground.
    PebbleGame game(n);
    std::vector<std::uint32_t> edgeOfRow;
    if (auto error = playRows(mechanism, rows, game, edgeOfRow)) return {std::nullopt, std::move(error)};
    if (auto error = checkAngleForest(mechanism, rows)) return {std::nullopt, std::move(error)};
    if (auto error = checkDeterminate(mechanism, game, actuators)) return {std::nullopt, std::move(error)};
    game.gather(0);

    // Step 4: strongly connected components of the orientation (ground alone: no out-arcs).
    using Digraph = boost::adjacency_list<boost::vecS, boost::vecS, boost::directedS>;
    Digraph digraph(n);
    for (std::uint32_t e = 0; e < game.edgeCount(); ++e) boost::add_edge(game.tail(e), game.head(e), digraph);
    std::vector<int> component(n, 0);
    const int componentCount = boost::strong_components(
        digraph, boost::make_iterator_property_map(component.begin(), boost::get(boost::vertex_index, digraph)));

    // Unordered groups: one per component other than ground's; links ascending.
    std::vector<int> unorderedOfComponent(static_cast<std::size_t>(componentCount), -1);
    std::vector<std::vector<LinkId>> unorderedLinks;
    for (std::uint32_t v = 1; v < n; ++v) {
        int& u = unorderedOfComponent[static_cast<std::size_t>(component[v])];
        if (u < 0) {
            u = static_cast<int>(unorderedLinks.size());
            unorderedLinks.emplace_back();
        }
        unorderedLinks[static_cast<std::size_t>(u)].push_back(LinkId{v});
    }
    const std::size_t groupCount = unorderedLinks.size();
    const auto unorderedOf = [&](std::uint32_t v) {
        return v == 0 ? -1 : unorderedOfComponent[static_cast<std::size_t>(component[v])];
    };
    std::vector<std::vector<std::uint32_t>> unorderedRows(groupCount);
    std::vector<std::set<int>> uses(groupCount);
    for (std::uint32_t r = 0; r < rows.size(); ++r) {
        const std::uint32_t e = edgeOfRow[r];
        const int owner = unorderedOf(game.tail(e));  // a row belongs to the group of its tail
        const int used = unorderedOf(game.head(e));
        unorderedRows[static_cast<std::size_t>(owner)].push_back(r);
        if (used >= 0 && used != owner) uses[static_cast<std::size_t>(owner)].insert(used);
    }

    // Solve order: reverse topological order of the condensation (Kahn), the ready group with
    // the smallest link index first, so the order depends on the links only, not on joint order.
    std::vector<std::size_t> waiting(groupCount);
    std::vector<std::vector<int>> usedBy(groupCount);
    for (std::size_t g = 0; g < groupCount; ++g) {
        waiting[g] = uses[g].size();
        for (int used : uses[g]) usedBy[static_cast<std::size_t>(used)].push_back(static_cast<int>(g));
    }
    using Ready = std::pair<std::uint32_t, int>;  // (smallest link index, unordered group)
    std::priority_queue<Ready, std::vector<Ready>, std::greater<>> ready;
    for (std::size_t g = 0; g < groupCount; ++g)
        if (waiting[g] == 0) ready.emplace(unorderedLinks[g].front().index(), static_cast<int>(g));
    std::vector<int> orderOf(groupCount, -1);
    std::vector<int> order;
    while (!ready.empty()) {
        const int g = ready.top().second;
        ready.pop();
        orderOf[static_cast<std::size_t>(g)] = static_cast<int>(order.size());
        order.push_back(g);
        for (int next : usedBy[static_cast<std::size_t>(g)])
            if (--waiting[static_cast<std::size_t>(next)] == 0)
                ready.emplace(unorderedLinks[static_cast<std::size_t>(next)].front().index(), next);
    }

    plan.groups.resize(groupCount);
    for (std::size_t k = 0; k < groupCount; ++k) {
        const auto u = static_cast<std::size_t>(order[k]);
        Group& g = plan.groups[k];
        g.links = unorderedLinks[u];
        g.rows = unorderedRows[u];
        for (int used : uses[u])
            g.dependsOn.push_back(static_cast<std::uint32_t>(orderOf[static_cast<std::size_t>(used)]));
        std::sort(g.dependsOn.begin(), g.dependsOn.end());
        for (LinkId l : g.links) plan.groupOfLink[l.index()] = static_cast<int>(k);
        fillJoints(mechanism, rows, g);
    }

    // Numeric rank of every group at the drawn configuration (phi = 0, frames at link origins).
    std::vector<BodyState> drawn(n);
    for (std::uint32_t v = 0; v < n; ++v) drawn[v].r = mechanism.link(LinkId{v}).origin;
    std::vector<double> rowCoordinate(rows.size(), 0.0);
    for (std::uint32_t r = 0; r < rows.size(); ++r)
        if (rows[r].actuator && mechanism.actuator(*rows[r].actuator).hasCoordinate())
            rowCoordinate[r] = drawnCoordinate(mechanism, *rows[r].actuator);
    std::vector<int> column(n, -1);
    for (const Group& g : plan.groups) {
        const int rank = groupRank(mechanism, rows, g, drawn, rowCoordinate, column);
        const auto size = static_cast<int>(3 * g.links.size());
        if (rank == size) continue;
        std::vector<std::uint32_t> linkIndices;
        for (LinkId l : g.links) linkIndices.push_back(l.index());
        const Link& first = mechanism.link(g.links.front());
        return {
            std::nullopt,
            ModelError(first.where, "links." + first.name,
                       fmt::format("the group of links {} (with {}) is singular at the drawn configuration: its "
                                   "{} constraint rows have rank {} (special geometry: a redundant constraint, "
                                   "e.g. a parallelogram with an extra bar, or a toggle position)",
                                   linkList(mechanism, linkIndices), ownerList(mechanism, rows, g.rows), size, rank))};
    }

    if (method == Method::global) {
        Group all;
        for (std::uint32_t v = 1; v < n; ++v) all.links.push_back(LinkId{v});
        all.rows.resize(rows.size());
        std::iota(all.rows.begin(), all.rows.end(), 0u);
        fillJoints(mechanism, rows, all);
        all.kind = GroupKind::generic;
        all.assurClass = 0;
        all.solver = SolverKind::numeric;
        plan.groups.clear();
        if (!all.links.empty()) plan.groups.push_back(std::move(all));
        for (std::uint32_t v = 1; v < n; ++v) plan.groupOfLink[v] = 0;
        return {std::move(plan), std::nullopt};
    }

    for (Group& g : plan.groups) {
        classify(mechanism, plan, g);
        if (method == Method::plan && hasClosedForm(mechanism, plan, g)) {
            g.solver = SolverKind::closedForm;
            g.branch = closedFormBranch(mechanism, plan, g);
        }
        else {
            g.solver = SolverKind::numeric;
        }
    }
    cacheClosedFormLayouts(mechanism, plan);  // each closed-form group's layout, derived once
    return {std::move(plan), std::nullopt};
}

Plan decompose(const Mechanism& mechanism, std::span<const ActuatorId> actuators, Method method)
{
    Decomposition result = tryDecompose(mechanism, actuators, method);
    if (!result.plan) throw std::move(*result.failure);
    return std::move(*result.plan);
}

}  // namespace dyad
