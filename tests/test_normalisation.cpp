// The chains' normalisation b (ALGORITHM.md §3.1): b-hat_k from a raster-stratified bootstrap pool
// and every large step, combined by inverse variance. For single-scene PSSMLT b = mean(I) over
// uniform u is the image mean of Y(c), so a path-traced image gives its true value; over seeds the
// estimates must centre on it, spread as the reported relative error says, and the large steps
// must make the reported error smaller.
#include "tests/support/render_harness.h"
#include "host/util/image.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <numeric>

using namespace mltedit;

namespace {

double mean_b(const MltResult& r) {
    return std::accumulate(r.b.begin(), r.b.end(), 0.0) / r.b.size();
}

MltOptions small_run(uint32_t seed) {
    MltOptions o;
    o.spp = 16;
    o.batches = 8;
    o.chains = 256;
    o.bootstrap = 8192; // 1024 per batch: one stratum per pixel
    o.seed = seed;
    return o;
}

} // namespace

TEST_CASE("b-hat centres on the image mean and spreads as its reported error says", "[pssmlt]") {
    SceneDesc box = test::cornell_box();
    RenderedImage ref = test::render_desc(box, 1024, 21, test::small_box());
    double truth = 0;
    for (size_t p = 0; p < ref.mean.size() / 3; ++p)
        truth += luminance<double>(ref.mean[3 * p], ref.mean[3 * p + 1], ref.mean[3 * p + 2]);
    truth /= ref.mean.size() / 3;

    const int seeds = 16;
    std::vector<double> b(seeds);
    double reported2 = 0;
    for (int s = 0; s < seeds; ++s) {
        MltResult r = test::mlt_desc(box, nullptr, small_run(100 + s), test::small_box());
        b[s] = mean_b(r);
        reported2 += std::pow(r.b_relative_error() * b[s], 2) / seeds;
    }
    double mean = std::accumulate(b.begin(), b.end(), 0.0) / seeds, spread2 = 0;
    for (double v : b)
        spread2 += (v - mean) * (v - mean) / (seeds - 1);
    INFO("truth " << truth << ", mean of b-hat " << mean << ", spread " << std::sqrt(spread2)
                  << ", reported " << std::sqrt(reported2));
    // Unbiased: |mean - truth| within 4 standard errors of the mean over seeds (the path-traced
    // truth has 1024 spp per pixel, its error is negligible beside these).
    CHECK(std::abs(mean - truth) < 4 * std::sqrt(reported2 / seeds));
    // The reported error is the spread's: the collapsed-strata variance is conservative, so it
    // may overstate, never by much. Over 16 seeds the sample spread itself varies by about 18 %,
    // so the ratio spread / reported is checked within [0.4, 1.6].
    double ratio = std::sqrt(spread2 / reported2);
    CHECK(ratio > 0.4);
    CHECK(ratio < 1.6);
}

TEST_CASE("the large steps shrink b's reported error", "[pssmlt]") {
    SceneDesc box = test::cornell_box();
    MltOptions o = small_run(7);
    MltResult all = test::mlt_desc(box, nullptr, o, test::small_box());
    o.b_from_large_steps = false;
    MltResult pool = test::mlt_desc(box, nullptr, o, test::small_box());
    INFO("reported relative error: all " << all.b_relative_error() << ", pool only "
                                         << pool.b_relative_error());
    CHECK(all.b_relative_error() < pool.b_relative_error());
    CHECK(all.b_relative_error() > 0);
    // The same chains splat the same paths: only the scale differs between the two.
    CHECK(all.film_a != pool.film_a);
}

TEST_CASE("the bootstrap pool holds at least --bootstrap samples and fewer than twice as many",
          "[pssmlt]") {
    // Each batch's share is rounded up to whole strata grids (ChainRun::plan); the EXR's
    // mltedit:bootstrap reports the pool used.
    SceneDesc box = test::cornell_box();
    for (int requested : {8192, 1000, 3001}) {
        MltOptions o = small_run(3);
        o.spp = 2;
        o.bootstrap = requested;
        MltResult r = test::mlt_desc(box, nullptr, o, test::small_box());
        INFO("requested " << requested << ", pool " << r.bootstrap);
        CHECK(r.bootstrap >= (uint64_t)requested / o.batches * o.batches);
        CHECK(r.bootstrap < 2 * (uint64_t)requested);
        CHECK(r.bootstrap % o.batches == 0);
        // A share of at most one sample per pixel fits one grid, rounded up by less than a row
        // of tiles (32 at most here): not to two grids, which would double the pool's cost.
        const uint64_t share = (uint64_t)requested / o.batches;
        if (share <= 32 * 32) CHECK(r.bootstrap < (share + 32) * o.batches);
    }
}
