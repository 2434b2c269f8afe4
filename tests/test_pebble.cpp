// The (3,3) pebble game on small multigraphs, checked against hand counts of (3,3)-sparsity.
#include <doctest/doctest.h>

#include <random>
#include <stdexcept>
#include <vector>

#include "dyad/assur/graph.hpp"

using namespace dyad;

namespace {

/// pebbles + out-degree = 3 on every vertex, and free pebbles = 3n − accepted edges.
void checkInvariants(const PebbleGame& game)
{
    std::size_t free = 0;
    for (std::uint32_t v = 0; v < game.vertexCount(); ++v) {
        CHECK(game.pebbles(v) + game.outEdges(v).size() == 3);
        for (std::uint32_t e : game.outEdges(v)) CHECK(game.tail(e) == v);
        free += game.pebbles(v);
    }
    CHECK(free == game.freePebbles());
    CHECK(free == 3 * game.vertexCount() - game.edgeCount());
}

/// Brute force: is the edge set (3,3)-sparse (every vertex subset S spans ≤ 3|S| − 3 edges)?
bool sparse(std::size_t n, const std::vector<std::pair<std::uint32_t, std::uint32_t>>& edges)
{
    for (std::uint32_t s = 1; s < (1u << n); ++s) {
        int count = 0, size = 0;
        for (std::uint32_t v = 0; v < n; ++v) size += (s >> v) & 1u;
        if (size < 2) continue;
        for (auto [a, b] : edges)
            if (((s >> a) & 1u) && ((s >> b) & 1u)) ++count;
        if (count > 3 * size - 3) return false;
    }
    return true;
}

}  // namespace

TEST_CASE("two bodies take three edges, the fourth is redundant")
{
    PebbleGame game(2);
    for (int k = 0; k < 3; ++k) CHECK(game.addEdge(0, 1) != PebbleGame::kNone);
    CHECK(game.addEdge(1, 0) == PebbleGame::kNone);
    CHECK(game.freePebbles() == 3);
    checkInvariants(game);
    CHECK(game.gather(0) == 3);
    CHECK(game.outEdges(0).empty());
    CHECK(game.outEdges(1).size() == 3);
    checkInvariants(game);
    const std::array<std::uint32_t, 1> start{1};
    CHECK(game.reach(start) == std::vector<std::uint32_t>{0, 1});
}

TEST_CASE("a four-bar with a crank driver: 9 edges on 4 vertices, rigid")
{
    // ground 0, crank 1, coupler 2, rocker 3; revolutes 2 edges each, driver 1 edge.
    PebbleGame game(4);
    const std::vector<std::pair<std::uint32_t, std::uint32_t>> edges{{0, 1}, {0, 1}, {1, 2}, {1, 2}, {2, 3},
                                                                     {2, 3}, {0, 3}, {0, 3}, {0, 1}};
    for (auto [a, b] : edges) CHECK(game.addEdge(a, b) != PebbleGame::kNone);
    CHECK(game.freePebbles() == 3);
    checkInvariants(game);
    // Any further edge is redundant.
    CHECK(game.addEdge(2, 0) == PebbleGame::kNone);
    CHECK(game.addEdge(3, 1) == PebbleGame::kNone);
    CHECK(game.gather(0) == 3);
    checkInvariants(game);
    CHECK_THROWS_AS(game.addEdge(1, 1), std::invalid_argument);
}

TEST_CASE("the game accepts exactly a maximal (3,3)-sparse subset, matching a brute-force count")
{
    std::mt19937 random(7);
    for (int trial = 0; trial < 200; ++trial) {
        const std::size_t n = 2 + random() % 5;
        std::uniform_int_distribution<std::uint32_t> vertex(0, static_cast<std::uint32_t>(n - 1));
        PebbleGame game(n);
        std::vector<std::pair<std::uint32_t, std::uint32_t>> accepted;
        const int edges = static_cast<int>(random() % (4 * n));
        for (int k = 0; k < edges; ++k) {
            std::uint32_t a = vertex(random), b = vertex(random);
            if (a == b) continue;
            auto with = accepted;
            with.emplace_back(a, b);
            const bool independent = sparse(n, with);
            const bool taken = game.addEdge(a, b) != PebbleGame::kNone;
            CHECK(taken == independent);
            if (taken) accepted.emplace_back(a, b);
        }
        checkInvariants(game);
        CHECK(game.edgeCount() == accepted.size());
    }
}
