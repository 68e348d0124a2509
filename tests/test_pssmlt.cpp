// Single-scene PSSMLT (kernels/pssmlt.cl) converges to the path tracer's image: per 8x8 block and
// for the image mean, with Student-t(K - 1) quantiles over the K batches and a Šidák correction.
#include "tests/support/block_test.h"
#include "host/render/estimators.h"
#include "tests/support/render_harness.h"
#include "tests/support/stats.h"
#include "kernels/shared/integrator/mlt_chain.h"
#include "meshio/edit.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

using namespace mltedit;

namespace {

// The convergence tests' chains: 128 mutations per pixel in 16 batches of 64 chains.
MltOptions converging_options(uint32_t seed) {
    MltOptions o;
    o.spp = 128;
    o.batches = 16;
    o.chains = 1024;
    o.bootstrap = 100000;
    o.seed = seed;
    return o;
}

// The chain's film against the path-traced reference: no non-finite or clamped splat, every 8x8
// block and the image mean (t-tests at alpha 0.01). Returns the block test's result.
test::BlockTestResult check_matches_reference(const MltResult& mlt, const RenderedImage& ref) {
    CHECK(mlt.stats.counts[MLT_STAT_NONFINITE] == 0);
    CHECK(mlt.stats.counts[MLT_STAT_CLAMPED] == 0);
    test::BlockTestResult blocks =
        test::block_t_test(mlt.film_a, ref.mean, ref.variance, 32, 32, 8, 0.01);
    INFO(blocks.first_failure);
    CHECK(blocks.failures == 0);
    test::BlockTestResult mean = test::image_mean_t_test(mlt.film_a, ref.mean, ref.variance, 0.01);
    INFO(mean.first_failure);
    CHECK(mean.failures == 0);
    return blocks;
}

} // namespace

TEST_CASE("the small step: wrapped into [0, 1), log-uniform sizes in [s1, s2], undone by the "
          "other direction bit", "[pssmlt][mutation]") {
    // The kernel's mlt_mutate (kernels/shared/integrator/mlt_chain.h), on the host: the
    // acceptance min(1, I'/I) is right only for a symmetric proposal, which the pairing of
    // `bits` with `bits ^ 1` (equally likely) gives.
    const float s1 = 1.0f / 1024, s2 = 1.0f / 16, L = std::log2(s2 / s1);
    const int n = 200000;
    int below_geometric_mean = 0;
    for (int i = 0; i < n; ++i) {
        const ulong bits = hash_bits(0x5eed, (uint)i);
        const float x = hash_uniform(0xface, (uint)i);
        const float y = mlt_mutate(x, s2, L, bits);
        REQUIRE(y >= 0.0f);
        REQUIRE(y < 1.0f);
        double step = (double)y - x; // the move, unwrapped
        if (step > 0.5) step -= 1.0;
        if (step < -0.5) step += 1.0;
        INFO("x " << x << " y " << y << " bits " << bits);
        REQUIRE((step > 0) == ((bits & 1u) != 0));
        REQUIRE(std::fabs(step) >= s1 * (1 - 1e-3));
        REQUIRE(std::fabs(step) <= s2 * (1 + 1e-3));
        below_geometric_mean += std::fabs(step) < std::sqrt((double)s1 * s2);
        const float back = mlt_mutate(y, s2, L, bits ^ 1u);
        double miss = std::fabs((double)back - x);
        REQUIRE(std::fmin(miss, 1.0 - miss) < 1e-6);
    }
    // Log-uniform: half the steps below sqrt(s1 s2); a binomial z within 4.
    CHECK(std::fabs(below_geometric_mean - 0.5 * n) < 4 * std::sqrt(0.25 * n));
}

TEST_CASE("importance-drawn large steps: the pixel CDF, its sampler and its density agree",
          "[pssmlt][importance]") {
    // importance_pixel_cdf (host) and the kernels' mlt_sample_pixel / mlt_pixel_density
    // (mlt_chain.h, on the host): pixel j is drawn with probability q_j / pixels, q_j
    // proportional to the importance, and never zero.
    SECTION("no CDF where the large steps must stay uniform") {
        CHECK(importance_pixel_cdf({}).empty());
        CHECK(importance_pixel_cdf(std::vector<float>(64, 1.0f)).empty());
        CHECK(importance_pixel_cdf({1.0f, -1.0f, 2.0f}).empty());
        CHECK(importance_pixel_cdf({1.0f, NAN, 2.0f}).empty());
        CHECK(importance_pixel_cdf({0.0f, 0.0f}).empty());
    }
    SECTION("widths in proportion, none zero, the total below 2^32") {
        std::vector<float> w = {0.0f, 1e-12f, 1.0f, 3.0f, 0.5f};
        std::vector<uint32_t> cdf = importance_pixel_cdf(w);
        REQUIRE(cdf.size() == w.size());
        const double total = cdf.back();
        CHECK(total <= 4294967295.0);
        for (size_t j = 0; j < w.size(); ++j) {
            const double width = (double)cdf[j] - (j ? (double)cdf[j - 1] : 0.0);
            CHECK(width >= 1);
            CHECK(width / total == Approx(w[j] / 4.5).margin(2.0 / total));
            const float q = mlt_pixel_density(cdf.data(), (uint)w.size(), (uint)j);
            CHECK(q == Approx(width * w.size() / total).epsilon(1e-6));
        }
    }
    SECTION("the sampler draws each pixel with its width's probability (chi-square)") {
        const uint pixels = 97;
        std::vector<float> w(pixels);
        for (uint j = 0; j < pixels; ++j)
            w[j] = j % 7 == 0 ? 0.0f : 0.1f + (float)((j * 37) % 11); // zeros, and a 100:1 range
        std::vector<uint32_t> cdf = importance_pixel_cdf(w);
        REQUIRE(cdf.size() == pixels);
        const int n = 2000000;
        std::vector<double> observed(pixels + 1, 0.0), expected(pixels + 1, 0.0);
        for (int i = 0; i < n; ++i) {
            const uint j =
                mlt_sample_pixel(cdf.data(), pixels, (uint)(hash_bits(0x9e37, (uint)i) >> 32));
            observed[std::min(j, pixels)] += 1; // the last cell: out of range, expected never
        }
        CHECK(observed[pixels] == 0);
        for (uint j = 0; j < pixels; ++j)
            expected[j] = n * (double)mlt_pixel_density(cdf.data(), pixels, j) / pixels;
        stats::Chi2Result c = stats::chi2_test(observed, expected);
        INFO("chi2 " << c.statistic << " dof " << c.dof << " p " << c.p_value);
        CHECK(c.p_value > 1e-3);
        // The zero-importance pixels have width 1 in 2^31: with 2 x 10^6 draws, none is drawn.
        for (uint j = 0; j < pixels; j += 7)
            CHECK(observed[j] == 0);
    }
}

TEST_CASE("PSSMLT and path tracing converge to the same image", "[pssmlt]") {
    SceneDesc box = test::cornell_box();
    RenderedImage ref = test::render_desc(box, 1024, 11, test::small_box());
    MltResult mlt = test::mlt_desc(box, nullptr, converging_options(5), test::small_box());
    REQUIRE(mlt.batches == 16);
    for (double b : mlt.b)
        CHECK(b > 0);
    test::BlockTestResult blocks = check_matches_reference(mlt, ref);
    CHECK(blocks.tested >= 40); // nearly all of the 16 blocks x 3 channels are lit in every batch

    // The acceptance rates are plausible: large steps are accepted less often than small ones.
    double large = mlt.stats.acceptance(MLT_STAT_LARGE_PROPOSED);
    double small = mlt.stats.acceptance(MLT_STAT_SMALL_PROPOSED);
    CHECK(large > 0.01);
    CHECK(small > large);
}

TEST_CASE("PSSMLT's chains eight per work-item (float8 lanes) and one per work-item both "
          "converge to path tracing",
          "[pssmlt][lanes]") {
    // mlt_step_lanes* run the same chains as mlt_step with their proposals' paths traced in
    // lanes (kernels/pssmlt.cl): diffuse only, a rough conductor, and a dielectric shaded by
    // the scalar fallback lane by lane. 1020 chains in 12 batches of 85: the last work-item is
    // masked, and work-items hold chains of two batches.
    const std::string edits = MLTEDIT_SOURCE_DIR "/scenes/cornell-box/edits/";
    struct Case {
        const char* edit;
        const char* kernel;
    };
    for (const Case& c :
         {Case{"", "mlt_step_lanes"}, Case{"tallbox-gold.pbrt", "mlt_step_lanes_conductor"},
          Case{"shortbox-glass.pbrt", "mlt_step_lanes_mixed"}}) {
        INFO(c.edit);
        const SceneDesc box =
            *c.edit ? apply_edit(test::cornell_box(), edits + c.edit) : test::cornell_box();
        RenderedImage ref = test::render_desc(box, 1024, 31, test::small_box());
        for (LaneMode lanes : {LaneMode::On, LaneMode::Off}) {
            INFO((lanes == LaneMode::On ? "lanes on" : "lanes off"));
            MltOptions o = converging_options(8);
            o.chains = 1020;
            o.batches = 12;
            o.lanes = lanes;
            MltResult mlt = test::mlt_desc(box, nullptr, o, test::small_box());
            CHECK(mlt.kernel == (lanes == LaneMode::On ? c.kernel : "mlt_step"));
            check_matches_reference(mlt, ref);
            // Every chain stepped: its counters hold all of its proposals.
            const uint64_t proposed = mlt.stats.counts[MLT_STAT_LARGE_PROPOSED] +
                                      mlt.stats.counts[MLT_STAT_SMALL_PROPOSED];
            CHECK(proposed == mlt.mutations);
        }
    }
}

TEST_CASE("PSSMLT with Russian roulette converges to path tracing without", "[pssmlt][rr]") {
    // Roulette in the chains reads its own block of dimensions (path_sampler.h); the chain must
    // still converge to the same image as path tracing (here without roulette: independent).
    SceneDesc box = test::cornell_box();
    SceneOverrides ov = test::small_box();
    ov.max_depth = 6; // deep enough for roulette to end paths
    RenderedImage ref = test::render_desc(box, 1024, 12, ov, false);
    MltOptions o = converging_options(6);
    o.russian_roulette = true;
    MltResult mlt = test::mlt_desc(box, nullptr, o, ov);
    check_matches_reference(mlt, ref);
    // Roulette did end paths: fewer rays per mutation than path tracing without it.
    const double rays_chain = (double)mlt.stats.counts[MLT_STAT_RAYS] / (o.spp * 32 * 32);
    const double rays_pt = (double)ref.rays / ref.paths;
    INFO("rays per path: chain " << rays_chain << ", PT without roulette " << rays_pt);
    CHECK(rays_chain < rays_pt);
}

TEST_CASE("the bootstrap pool's splats: unbiased where they outweigh the chains, off on request, "
          "and they lower the batch variance",
          "[pssmlt]") {
    // 16 mutations per pixel beside a pool of 200 000 (lambda_B = 12 against the large steps'
    // 0.3): the pool's uniform samples carry most of the dim parts of the image, and the balance
    // heuristic (kernels/pssmlt.cl, mlt_splat_state) must still sum to the integral.
    SceneDesc box = test::cornell_box();
    RenderedImage ref = test::render_desc(box, 1024, 13, test::small_box());
    MltOptions o = converging_options(7);
    o.spp = 16;
    o.bootstrap = 200000;
    MltResult with = test::mlt_desc(box, nullptr, o, test::small_box());
    CHECK(with.pool_splatted);
    check_matches_reference(with, ref);
    o.pool_splats = false;
    MltResult without = test::mlt_desc(box, nullptr, o, test::small_box());
    CHECK_FALSE(without.pool_splatted);
    check_matches_reference(without, ref);
    // The same chains and pool, so the same b-hat_k; the pool's 195 samples per pixel must show.
    std::vector<float> mean, var_with, var_without;
    batch_mean_and_variance(with.film_a, mean, var_with);
    batch_mean_and_variance(without.film_a, mean, var_without);
    double sum_with = 0, sum_without = 0;
    for (size_t i = 0; i < var_with.size(); ++i) {
        sum_with += var_with[i];
        sum_without += var_without[i];
    }
    INFO("summed batch-means variance: pool splatted " << sum_with << ", not " << sum_without);
    CHECK(sum_with < 0.8 * sum_without);
}

TEST_CASE("the image-mean test rejects a PSSMLT image that is off by 25 percent", "[pssmlt]") {
    // The same comparison must be able to fail: scale the estimate and expect a rejection. Its
    // power is limited by the batches' normalisations b_k; their spread (from 6 250 stratified
    // bootstrap samples and the large steps per batch, tests/test_normalisation.cpp) is in the
    // batch-means variance, as it must be.
    SceneDesc box = test::cornell_box();
    RenderedImage ref = test::render_desc(box, 1024, 12, test::small_box());
    MltResult mlt = test::mlt_desc(box, nullptr, converging_options(6), test::small_box());
    for (auto& batch : mlt.film_a)
        for (float& v : batch)
            v *= 1.25f;
    test::BlockTestResult mean = test::image_mean_t_test(mlt.film_a, ref.mean, ref.variance, 0.01);
    CHECK(mean.failures > 0);
}

TEST_CASE("PSSMLT is bit-identical for the same seed and differs for another", "[pssmlt]") {
    SceneDesc box = test::cornell_box();
    MltOptions o;
    o.spp = 8;
    o.batches = 4;
    o.chains = 256;
    o.bootstrap = 4000;
    o.seed = 9;
    MltResult a = test::mlt_desc(box, nullptr, o, test::small_box());
    MltResult b = test::mlt_desc(box, nullptr, o, test::small_box());
    o.seed = 10;
    MltResult c = test::mlt_desc(box, nullptr, o, test::small_box());
    CHECK(a.film_a == b.film_a);
    CHECK(a.b == b.b);
    CHECK(a.film_a != c.film_a);
}

TEST_CASE("per-sample variance: the formula, and its place beside the batch variance",
          "[pssmlt][variance]") {
    SECTION("the formula on hand-made moments") {
        // One pixel, two batches. Batch k: splats x with weights w; c_k = 1 so X_k = sum w x.
        // Batch 0: x = 1, 3 with w = 1, 1: n = 2, X = 4, c^2 sum w x^2 = 10, Var = 10 - 16/2 = 2.
        // Batch 1: x = 2 (w = 0.5) twice: n = 1, X = 2, sum w x^2 = 4, Var = 4 - 4/1 = 0.
        // Mean of the two: Var = (2 + 0) / 2^2 = 0.5.
        MltResult r;
        r.width = r.height = 1;
        r.film_a = {{4, 4, 4}, {2, 2, 2}};
        r.moments.assign(2, std::vector<double>(MLT_MOMENTS_PER_PIXEL, 0.0));
        r.moments[0][0] = 2;
        r.moments[1][0] = 1;
        for (int c = 0; c < 3; ++c)
            r.moments[0][1 + c] = 10, r.moments[1][1 + c] = 4;
        std::vector<float> v = per_sample_variance(r);
        for (float x : v)
            CHECK(x == Approx(0.5));
        // A per-pixel scale s divides x: Var scales by 1 / s^2.
        std::vector<float> v2 = per_sample_variance(r, {2.0f});
        for (float x : v2)
            CHECK(x == Approx(0.125));
    }
    SECTION("on a PSSMLT render it is finite, non-negative, and below the batch variance") {
        SceneDesc box = test::cornell_box();
        MltOptions o;
        o.spp = 64;
        o.batches = 8;
        o.chains = 512;
        o.seed = 3;
        o.per_sample = true;
        MltResult r = test::mlt_desc(box, nullptr, o, test::small_box());
        std::vector<float> mean, batch_var;
        batch_mean_and_variance(r.film_a, mean, batch_var);
        std::vector<float> ps = per_sample_variance(r);
        double sum_ps = 0, sum_batch = 0;
        for (size_t i = 0; i < ps.size(); ++i) {
            // (A pixel can be exactly 0: where every splat has the same value, e.g. the light
            // itself, whose c / Y(c) is one constant colour.)
            REQUIRE(std::isfinite(ps[i]));
            REQUIRE(ps[i] >= 0);
            sum_ps += ps[i];
            sum_batch += batch_var[i];
        }
        // The per-sample formula ignores the correlation of successive chain states (small steps
        // are accepted ~86% of the time) and the error of the batch's normalisation b_k, which
        // the batch means include; on this box it comes out about 80 times smaller. That gap is
        // why batch means are the default.
        CHECK(sum_ps > 0);
        CHECK(sum_ps < sum_batch);
    }
}
