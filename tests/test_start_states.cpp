// The chains' start states (host/render/start_states.h): the pool's Morton order of tiles and
// systematic resampling along it.
#include "host/render/start_states.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

using namespace mltedit;

TEST_CASE("the pool's tile order is a permutation that keeps Morton blocks contiguous",
          "[start-states]") {
    const uint32_t gw = 16, gh = 8, tiles = gw * gh, copies = 3;
    std::vector<uint32_t> order = pool_tile_order(tiles * copies, gw, gh);
    std::vector<uint32_t> sorted = order;
    std::sort(sorted.begin(), sorted.end());
    for (uint32_t i = 0; i < sorted.size(); ++i)
        REQUIRE(sorted[i] == i);
    // Every aligned 4x4 block of tiles, with all its copies, fills one stretch of 48 positions.
    for (size_t start = 0; start < order.size(); start += 16 * copies) {
        uint32_t bx = (order[start] % tiles) % gw / 4, by = (order[start] % tiles) / gw / 4;
        for (size_t j = start; j < start + 16 * copies; ++j) {
            const uint32_t g = order[j] % tiles;
            CHECK(g % gw / 4 == bx);
            CHECK(g / gw / 4 == by);
        }
    }
    // A tile's copies are neighbours, in index order.
    for (size_t j = 0; j < order.size(); j += copies)
        for (uint32_t c = 1; c < copies; ++c)
            CHECK(order[j + c] == order[j] + c * tiles);
}

TEST_CASE("systematic resampling draws each sample floor or ceil of its share, and its expected "
          "share exactly",
          "[start-states]") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    const uint32_t n = 200, draws = 64;
    std::vector<float> w(n);
    for (uint32_t i = 0; i < n; ++i)
        w[i] = i % 7 == 0 ? 0.0f : std::pow(uni(rng), 4.0f); // zeros and a heavy tail
    w[13] = 3.0f;                                            // one sample worth several draws
    std::vector<uint32_t> order(n);
    for (uint32_t i = 0; i < n; ++i)
        order[i] = (i * 37) % n; // any permutation
    double total = 0;
    for (float v : w)
        total += v;
    const int trials = 20000;
    std::vector<double> mean_count(n, 0.0);
    for (int t = 0; t < trials; ++t) {
        const double u = std::uniform_real_distribution<double>()(rng);
        std::vector<uint32_t> drawn = systematic_resample(w.data(), order, draws, u);
        std::vector<int> count(n, 0);
        for (uint32_t i : drawn)
            ++count[i];
        for (uint32_t i = 0; i < n; ++i) {
            const double share = draws * w[i] / total;
            if (w[i] == 0) REQUIRE(count[i] == 0);
            REQUIRE(count[i] >= std::floor(share) - 1e-9);
            REQUIRE(count[i] <= std::ceil(share) + 1e-9);
            mean_count[i] += (double)count[i] / trials;
        }
    }
    // The count is floor(share) + Bernoulli(frac(share)): a z-test of its mean per sample.
    double worst = 0;
    for (uint32_t i = 0; i < n; ++i) {
        const double share = draws * w[i] / total, f = share - std::floor(share);
        const double sd = std::sqrt(std::max(f * (1 - f), 1e-12) / trials);
        worst = std::max(worst, std::fabs(mean_count[i] - share) / sd);
    }
    INFO("worst |z| over " << n << " samples: " << worst);
    CHECK(worst < 4.5);
}

TEST_CASE("systematic resampling of an all-zero pool spreads the draws evenly", "[start-states]") {
    std::vector<float> w(10, 0.0f);
    std::vector<uint32_t> order = {9, 8, 7, 6, 5, 4, 3, 2, 1, 0};
    std::vector<uint32_t> drawn = systematic_resample(w.data(), order, 5, 0.5);
    CHECK(drawn == std::vector<uint32_t>{8, 6, 4, 2, 0});
}
