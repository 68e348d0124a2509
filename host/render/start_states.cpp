#include "host/render/start_states.h"

#include <algorithm>
#include <numeric>

namespace mltedit {
namespace {

// x's and y's bits interleaved, x in the even bits.
uint64_t morton_code(uint32_t x, uint32_t y) {
    auto spread = [](uint64_t v) {
        v &= 0xffffffffull;
        v = (v | (v << 16)) & 0x0000ffff0000ffffull;
        v = (v | (v << 8)) & 0x00ff00ff00ff00ffull;
        v = (v | (v << 4)) & 0x0f0f0f0f0f0f0f0full;
        v = (v | (v << 2)) & 0x3333333333333333ull;
        v = (v | (v << 1)) & 0x5555555555555555ull;
        return v;
    };
    return spread(x) | (spread(y) << 1);
}

} // namespace

std::vector<uint32_t> pool_tile_order(uint32_t n, uint32_t gw, uint32_t gh) {
    const uint32_t tiles = std::max(1u, gw * gh);
    std::vector<uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    // A stable sort by tile keeps a tile's copies in index order, so the order is deterministic.
    auto code = [&](uint32_t i) {
        const uint32_t g = i % tiles;
        return morton_code(g % gw, g / gw);
    };
    std::stable_sort(order.begin(), order.end(),
                     [&](uint32_t a, uint32_t b) { return code(a) < code(b); });
    return order;
}

std::vector<uint32_t> systematic_resample(const float* w, const std::vector<uint32_t>& order,
                                          uint32_t draws, double u) {
    std::vector<uint32_t> out(draws);
    if (order.empty()) return out;
    double total = 0;
    for (uint32_t i : order)
        total += w[i];
    const size_t n = order.size();
    if (!(total > 0)) {
        for (uint32_t j = 0; j < draws; ++j)
            out[j] = order[std::min(n - 1, (size_t)((j + u) / draws * n))];
        return out;
    }
    // One pass: the draw points rise with j, so the cumulative sum only moves forward.
    size_t at = 0;
    double cum = w[order[0]];
    for (uint32_t j = 0; j < draws; ++j) {
        const double point = (j + u) / draws * total;
        while (cum <= point && at + 1 < n)
            cum += w[order[++at]];
        // Rounding can carry the last point to the total: never land on a sample of weight 0.
        size_t pick = at;
        while (w[order[pick]] <= 0 && pick > 0)
            --pick;
        out[j] = order[pick];
    }
    return out;
}

} // namespace mltedit
