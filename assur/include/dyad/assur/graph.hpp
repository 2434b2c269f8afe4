// The (3,3) pebble game on the body–bar multigraph (docs/theory.md): vertices are
// the links (ground is vertex 0 and an ordinary vertex), every scalar constraint row is
// one edge. Generic planar body–bar rigidity is (3,3)-sparsity, so an edge the game
// rejects is a redundant constraint, and the free pebbles left over count the degrees
// of freedom (plus the 3 of the whole mechanism moving rigidly).
//
// Implementation notes: every vertex has at most 3 out-edges (pebbles + out-degree = 3),
// so out-edges live in a fixed array of 3 per vertex; searches are iterative DFS with an
// epoch-stamped visited array and no per-edge allocation. Cost O(n·m) worst case.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace dyad {

class PebbleGame {
public:
    static constexpr std::uint32_t kPebbles = 3;  ///< k of the (k, l) game
    static constexpr std::uint32_t kTrivial = 3;  ///< l: the 3 DOF of a rigid body in the plane
    static constexpr std::uint32_t kNone = 0xffffffffu;

    explicit PebbleGame(std::size_t vertexCount);

    /// Plays edge (u, v), u != v. Returns the new edge's id (0, 1, ... in acceptance
    /// order) if it is independent, kNone if it is redundant (u and v already rigid
    /// relative to each other); a rejected edge leaves the orientation valid.
    std::uint32_t addEdge(std::uint32_t u, std::uint32_t v);

    /// Moves free pebbles onto v until it holds 3 or no more can reach it. Returns the
    /// pebbles on v afterwards.
    std::uint32_t gather(std::uint32_t v);

    [[nodiscard]] std::size_t vertexCount() const { return pebbles_.size(); }
    [[nodiscard]] std::size_t edgeCount() const { return tail_.size(); }
    [[nodiscard]] std::uint32_t pebbles(std::uint32_t v) const { return pebbles_[v]; }
    [[nodiscard]] std::size_t freePebbles() const { return free_; }
    /// Orientation of accepted edge e: tail → head reads "tail is positioned from head".
    [[nodiscard]] std::uint32_t tail(std::uint32_t e) const { return tail_[e]; }
    [[nodiscard]] std::uint32_t head(std::uint32_t e) const { return head_[e]; }
    [[nodiscard]] std::span<const std::uint32_t> outEdges(std::uint32_t v) const
    {
        return {out_[v].data(), outCount_[v]};
    }

    /// The vertices reachable along out-edges from any of `starts` (starts included),
    /// sorted. For the two ends of a rejected edge this is a rigid block holding both.
    [[nodiscard]] std::vector<std::uint32_t> reach(std::span<const std::uint32_t> starts);

private:
    /// DFS from `start` (with `blocked` treated as visited) for a vertex holding a free
    /// pebble; if found, the path is reversed and the pebble moves onto `start`.
    bool fetchPebble(std::uint32_t start, std::uint32_t blocked);
    void reverse(std::uint32_t e);
    std::uint32_t nextEpoch();

    std::vector<std::uint32_t> pebbles_;
    std::vector<std::array<std::uint32_t, kPebbles>> out_;
    std::vector<std::uint8_t> outCount_;
    std::vector<std::uint32_t> tail_, head_;
    std::size_t free_ = 0;

    // search workspace, reused by every search
    std::vector<std::uint32_t> visited_;     // epoch stamps
    std::vector<std::uint32_t> parentEdge_;  // edge by which a vertex was reached
    std::vector<std::uint32_t> stack_;
    std::uint32_t epoch_ = 0;
};

}  // namespace dyad
