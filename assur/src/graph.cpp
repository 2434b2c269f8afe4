// The (3,3) pebble game (Jacobs–Hendrickson; Lee–Streinu (k,l) games), docs/theory.md.
#include "dyad/assur/graph.hpp"

#include <algorithm>
#include <stdexcept>

namespace dyad {

PebbleGame::PebbleGame(std::size_t vertexCount)
    : pebbles_(vertexCount, kPebbles),
      out_(vertexCount),
      outCount_(vertexCount, 0),
      free_(kPebbles * vertexCount),
      visited_(vertexCount, 0),
      parentEdge_(vertexCount, kNone)
{
    stack_.reserve(vertexCount);
}

std::uint32_t PebbleGame::nextEpoch()
{
    if (++epoch_ == 0) {  // wrapped: clear the stamps once
        std::fill(visited_.begin(), visited_.end(), 0);
        epoch_ = 1;
    }
    return epoch_;
}

void PebbleGame::reverse(std::uint32_t e)
{
    const std::uint32_t from = tail_[e];
    const std::uint32_t to = head_[e];
    auto& list = out_[from];
    std::uint8_t& count = outCount_[from];
    for (std::uint8_t k = 0; k < count; ++k) {
        if (list[k] == e) {
            list[k] = list[count - 1];
            --count;
            break;
        }
    }
    out_[to][outCount_[to]++] = e;
    tail_[e] = to;
    head_[e] = from;
}

bool PebbleGame::fetchPebble(std::uint32_t start, std::uint32_t blocked)
{
    const std::uint32_t epoch = nextEpoch();
    visited_[start] = epoch;
    visited_[blocked] = epoch;
    stack_.clear();
    stack_.push_back(start);
    while (!stack_.empty()) {
        const std::uint32_t w = stack_.back();
        stack_.pop_back();
        for (std::uint8_t k = 0; k < outCount_[w]; ++k) {
            const std::uint32_t e = out_[w][k];
            const std::uint32_t h = head_[e];
            if (visited_[h] == epoch) continue;
            visited_[h] = epoch;
            parentEdge_[h] = e;
            if (pebbles_[h] > 0) {
                // Reverse the path start → … → h: h's pebble covers the last edge, each
                // vertex on the way gets back the pebble of its old out-edge.
                --pebbles_[h];
                std::uint32_t at = h;
                while (at != start) {
                    const std::uint32_t pe = parentEdge_[at];
                    const std::uint32_t previous = tail_[pe];
                    reverse(pe);
                    at = previous;
                }
                ++pebbles_[start];
                return true;
            }
            stack_.push_back(h);
        }
    }
    return false;
}

std::uint32_t PebbleGame::gather(std::uint32_t v)
{
    while (pebbles_[v] < kPebbles && fetchPebble(v, v)) {
    }
    return pebbles_[v];
}

std::uint32_t PebbleGame::addEdge(std::uint32_t u, std::uint32_t v)
{
    if (u >= pebbles_.size() || v >= pebbles_.size() || u == v)
        throw std::invalid_argument("PebbleGame::addEdge: needs two different existing vertices");
    // Gather l + 1 = 4 pebbles on {u, v}: fill u first (never taking v's), then v.
    while (pebbles_[u] < kPebbles && fetchPebble(u, v)) {
    }
    while (pebbles_[u] + pebbles_[v] < kTrivial + 1 && fetchPebble(v, u)) {
    }
    if (pebbles_[u] + pebbles_[v] < kTrivial + 1) return kNone;

    const std::uint32_t from = pebbles_[u] > 0 ? u : v;
    const std::uint32_t to = from == u ? v : u;
    const auto e = static_cast<std::uint32_t>(tail_.size());
    tail_.push_back(from);
    head_.push_back(to);
    --pebbles_[from];
    --free_;
    out_[from][outCount_[from]++] = e;
    return e;
}

std::vector<std::uint32_t> PebbleGame::reach(std::span<const std::uint32_t> starts)
{
    const std::uint32_t epoch = nextEpoch();
    std::vector<std::uint32_t> found;
    stack_.clear();
    for (std::uint32_t s : starts) {
        if (visited_[s] == epoch) continue;
        visited_[s] = epoch;
        found.push_back(s);
        stack_.push_back(s);
    }
    while (!stack_.empty()) {
        const std::uint32_t w = stack_.back();
        stack_.pop_back();
        for (std::uint8_t k = 0; k < outCount_[w]; ++k) {
            const std::uint32_t h = head_[out_[w][k]];
            if (visited_[h] == epoch) continue;
            visited_[h] = epoch;
            found.push_back(h);
            stack_.push_back(h);
        }
    }
    std::sort(found.begin(), found.end());
    return found;
}

}  // namespace dyad
