// The two-scene chain (ALGORITHM.md §2-§3): state (u, r), paths traced with scene r's sampling and
// evaluated in both scenes, balance heuristic over {S, T} x {bsdf, nee}. Its difference image must
// equal PT(T) - PT(S) for edits of every kind, its h- and f-shares must reproduce PT(S) and PT(T)
// (which checks the four-technique weights and the |R| = 2 factor of b), and an edit that changes
// nothing must give exactly zero.
#include "tests/support/block_test.h"
#include "tests/support/bsdf_cases.h"
#include "meshio/edit.h"
#include "tests/support/render_harness.h"
#include "tests/support/scene_text.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>

using namespace mltedit;

namespace {

SceneOverrides small() {
    SceneOverrides ov;
    ov.width = 32;
    ov.height = 32;
    ov.max_depth = 3;
    return ov;
}

Material diffuse(float r, float g, float b) {
    Material m{};
    m.type = MLT_MAT_DIFFUSE;
    m.reflectance[0] = r, m.reflectance[1] = g, m.reflectance[2] = b;
    return m;
}

Material conductor(float alpha) {
    Material m{}; // gold, RGB fit of pbrt's metal-Au spectra
    m.type = MLT_MAT_CONDUCTOR;
    m.alpha_x = m.alpha_y = alpha;
    const float eta[3] = {0.143119f, 0.374957f, 1.44248f}, k[3] = {3.98316f, 2.38572f, 1.60322f};
    for (int c = 0; c < 3; ++c)
        m.cond_eta[c] = eta[c], m.cond_k[c] = k[c];
    return m;
}

Material glass(float eta) {
    Material m{};
    m.type = MLT_MAT_DIELECTRIC;
    m.eta = eta;
    return m;
}

SceneDesc with_material(SceneDesc s, const std::string& name, const Material& m) {
    s.materials.at(s.named_materials.at(name)) = m;
    return s;
}

MltOptions chain_options(uint32_t target, uint32_t seed) {
    MltOptions o;
    o.target = target;
    o.spp = 64;
    o.batches = 16;
    o.chains = 1024;
    o.seed = seed;
    return o;
}

// D_ref = PT(T) - PT(S) with the variance of the difference of independent renders.
void reference_difference(const SceneDesc& s, const SceneDesc& t, std::vector<float>& mean,
                          std::vector<float>& var) {
    RenderedImage hs = test::render_desc(s, 512, 101, small());
    RenderedImage ft = test::render_desc(t, 512, 102, small());
    mean.resize(hs.mean.size());
    var.resize(hs.mean.size());
    for (size_t i = 0; i < mean.size(); ++i) {
        mean[i] = ft.mean[i] - hs.mean[i];
        var[i] = ft.variance[i] + hs.variance[i];
    }
}

// The difference tests' options: 64 mutations per pixel in 1024 chains, large steps by the pool's
// map of I (--large-step-pixels pool): the difference tests check that option for every kind of
// edit; uniform large steps are the pair tests' and the pipeline's default.
MltOptions difference_options(uint32_t seed, bool russian_roulette = false) {
    MltOptions o = chain_options(MLT_TARGET_DIFFERENCE, seed);
    o.russian_roulette = russian_roulette;
    o.large_step_pixels = LargeStepPixels::Pool;
    return o;
}

// The difference chain's film against independent PT(T) - PT(S): every block and the image mean
// (t-tests at alpha 0.01), no non-finite or clamped splat. Returns the reference mean, and the run
// through `run` when it is given.
std::vector<float> check_difference_matches_pt(const SceneDesc& source, const SceneDesc& target,
                                               const MltOptions& o, MltResult* run = nullptr) {
    std::vector<float> ref_mean, ref_var;
    reference_difference(source, target, ref_mean, ref_var);
    MltResult d = test::mlt_desc(source, &target, o, small());
    // Every edit here changes the image, so the large steps are drawn by the pool's map of I.
    CHECK(d.large_by_importance);
    CHECK(d.stats.counts[MLT_STAT_NONFINITE] == 0);
    CHECK(d.stats.counts[MLT_STAT_CLAMPED] == 0);
    test::BlockTestResult blocks = test::block_t_test(d.film_a, ref_mean, ref_var, 32, 32, 8, 0.01);
    INFO(blocks.first_failure);
    CHECK(blocks.tested > 0);
    CHECK(blocks.failures == 0);
    test::BlockTestResult mean = test::image_mean_t_test(d.film_a, ref_mean, ref_var, 0.01);
    INFO(mean.first_failure);
    CHECK(mean.failures == 0);
    if (run) *run = std::move(d);
    return ref_mean;
}

} // namespace

TEST_CASE("an edit that changes nothing gives a difference of exactly zero", "[two-scene]") {
    SceneDesc s = test::cornell_box();
    MltOptions o = chain_options(MLT_TARGET_DIFFERENCE, 1);
    o.spp = 8;
    SECTION("materials detected as unedited") {
        MltResult r = test::mlt_desc(s, &s, o, small());
        for (const auto& batch : r.film_a)
            for (float v : batch)
                REQUIRE(v == 0.0f);
    }
    SECTION("identical materials evaluated twice (every material flagged as edited)") {
        HostScene host = prepare_scene(s, &s, small());
        for (uint32_t& e : host.edited)
            e = 1;
        MltResult r = test::mlt_host(host, o);
        for (const auto& batch : r.film_a)
            for (float v : batch)
                REQUIRE(v == 0.0f);
        for (double b : r.b)
            CHECK(b == 0.0);
    }
}

TEST_CASE("the two-scene difference equals PT(T) - PT(S)", "[two-scene]") {
    SceneDesc s = test::cornell_box();
    struct Case {
        const char* name;
        SceneDesc source, target;
    };
    SceneDesc gold_box = with_material(s, "TallBox", conductor(0.2f));
    std::vector<Case> cases = {
        {"diffuse -> diffuse (colour)", s, with_material(s, "LeftWall", diffuse(0.1f, 0.2f, 0.7f))},
        {"diffuse -> rough conductor", s, gold_box},
        {"diffuse -> smooth dielectric (delta)", s, with_material(s, "ShortBox", glass(1.5f))},
        {"conductor -> black diffuse (a throughput becomes zero)", gold_box,
         with_material(gold_box, "TallBox", diffuse(0, 0, 0))},
    };
    uint32_t seed = 20;
    for (const Case& c : cases) {
        INFO(c.name);
        check_difference_matches_pt(c.source, c.target, difference_options(seed++));
    }
}

TEST_CASE("the difference chain's default count is capped by its pool's effective sample size",
          "[two-scene]") {
    SECTION("the rule") {
        CHECK(chains_per_batch_by_pool_ess(2048, 189.3) == 190);
        CHECK(chains_per_batch_by_pool_ess(2048, 5000) == 2048); // ESS above the plan
        CHECK(chains_per_batch_by_pool_ess(2048, 3) == kMinChainsPerBatch);
        CHECK(chains_per_batch_by_pool_ess(16, 3) == 16);     // never above the plan
        CHECK(chains_per_batch_by_pool_ess(2048, 0) == 2048); // an all-zero pool
        CHECK(chains_per_batch_by_pool_ess(2048, std::nan("")) == 2048);
    }
    SECTION("the glass box: fewer, longer chains, and D still equals PT(T) - PT(S)") {
        // 256 mutations per pixel at 32x32 plan 16384 chains (1024 a batch); the glass box's
        // caustics make the pool's I heavy-tailed, so its ESS (about 300) sets the count.
        SceneDesc s = test::cornell_box();
        MltOptions o = difference_options(50);
        o.spp = 256;
        o.chains = 0;
        MltResult r;
        check_difference_matches_pt(s, with_material(s, "ShortBox", glass(1.5f)), o, &r);
        INFO("pool ESS per batch " << r.pool_ess);
        const uint32_t per_batch = chains_per_batch_by_pool_ess(1024, r.pool_ess);
        CHECK(per_batch < 1024);
        CHECK(r.chains == (int)per_batch * r.batches);
        // The mutations are those planned, spread over fewer chains.
        CHECK(r.mutations >= 256u * 32 * 32);
        CHECK(r.mutations < 256u * 32 * 32 + (uint64_t)r.chains);
    }
}

TEST_CASE("with Russian roulette, the two-scene difference still equals PT(T) - PT(S)",
          "[two-scene][rr]") {
    // One roulette decision from the larger of the two throughputs keeps S and T on one path,
    // so D stays unbiased even where the edit changes the throughput (here: a gold box).
    SceneDesc s = test::cornell_box();
    check_difference_matches_pt(s, with_material(s, "TallBox", conductor(0.2f)),
                                difference_options(40, true));
}

TEST_CASE("the two-scene chain's h and f shares reproduce PT(S) and PT(T)", "[two-scene]") {
    // With the pair target and importance 1, film B estimates sum_r int C^h_r = H and film A
    // estimates F: both need every technique of both scenes weighted correctly, and b = 2 mean(I).
    SceneDesc s = test::cornell_box();
    SceneDesc t = with_material(s, "TallBox", conductor(0.2f));
    RenderedImage hs = test::render_desc(s, 512, 201, small());
    RenderedImage ft = test::render_desc(t, 512, 202, small());
    MltResult pair = test::mlt_desc(s, &t, chain_options(MLT_TARGET_PAIR, 30), small());
    CHECK(pair.stats.acceptance(MLT_STAT_FLIP_PROPOSED) > 0);
    for (auto [batches, ref, name] : {std::tuple{&pair.film_b, &hs, "H (film B) vs PT(S)"},
                                      std::tuple{&pair.film_a, &ft, "F (film A) vs PT(T)"}}) {
        INFO(name);
        test::BlockTestResult blocks =
            test::block_t_test(*batches, ref->mean, ref->variance, 32, 32, 8, 0.01);
        INFO(blocks.first_failure);
        CHECK(blocks.tested >= 40);
        CHECK(blocks.failures == 0);
        test::BlockTestResult mean =
            test::image_mean_t_test(*batches, ref->mean, ref->variance, 0.01);
        INFO(mean.first_failure);
        CHECK(mean.failures == 0);
    }
}

TEST_CASE("with large steps drawn by a strongly uneven importance, the pair chain still "
          "reproduces PT(S) and PT(T)",
          "[two-scene][importance]") {
    // Step 2's target Q0 w_j with w a 40:1 step between the image's left quarter and the rest
    // (bright where the importance is high, as step 2's is), large steps drawn in proportion to
    // w (MltParams.large_by_importance): an independence proposal, accepted with
    // min(1, I' q(x) / (I q(y))), whose splats weigh the chain against density lambda q (§3.1).
    // Dividing film j by w_j (step 2's resolve) must give PT(T) and PT(S) everywhere: a wrong
    // acceptance, weight or b-hat_k from the large steps' I / q would bias one side of the step.
    SceneDesc s = test::cornell_box();
    SceneDesc t = with_material(s, "TallBox", conductor(0.2f));
    RenderedImage hs = test::render_desc(s, 512, 211, small());
    RenderedImage ft = test::render_desc(t, 512, 212, small());
    MltOptions o = chain_options(MLT_TARGET_PAIR, 31);
    o.large_step_pixels = LargeStepPixels::Importance;
    // A small pool (128 samples a batch), so that b-hat_k leans on the large steps' I / q.
    o.bootstrap = 2048;
    o.importance.assign(32 * 32, 0.025f);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 8; ++x)
            o.importance[y * 32 + x] = 1.0f;
    MltResult pair = test::mlt_desc(s, &t, o, small());
    REQUIRE(pair.large_by_importance);
    CHECK(pair.stats.counts[MLT_STAT_CLAMPED] == 0);
    auto per_w = [&](std::vector<std::vector<float>> films) {
        for (auto& f : films)
            for (size_t i = 0; i < f.size(); ++i)
                f[i] /= o.importance[i / 3];
        return films;
    };
    for (auto [batches, ref, name] :
         {std::tuple{per_w(pair.film_b), &hs, "H (film B / w) vs PT(S)"},
          std::tuple{per_w(pair.film_a), &ft, "F (film A / w) vs PT(T)"}}) {
        INFO(name);
        test::BlockTestResult blocks =
            test::block_t_test(batches, ref->mean, ref->variance, 32, 32, 8, 0.01);
        INFO(blocks.first_failure);
        CHECK(blocks.tested >= 40);
        CHECK(blocks.failures == 0);
        test::BlockTestResult mean =
            test::image_mean_t_test(batches, ref->mean, ref->variance, 0.01);
        INFO(mean.first_failure);
        CHECK(mean.failures == 0);
    }
}

namespace {

// Appends `m` to the material table (no shape uses it yet) and returns its index.
uint append_material(SceneDesc& s, const Material& m) {
    s.materials.push_back(m);
    s.material_names.push_back("");
    s.material_locs.push_back(SourceLoc{});
    return uint(s.materials.size() - 1);
}

Material mix_of(uint a, uint b, float amount) {
    Material m{};
    m.type = MLT_MAT_MIX;
    m.mix_a = a;
    m.mix_b = b;
    m.mix_amount = amount;
    return m;
}

} // namespace

TEST_CASE("the two-scene difference equals PT(T) - PT(S) for the layered, thin, translucent and "
          "mix materials",
          "[two-scene]") {
    using namespace mltedit::test;
    SceneDesc s = cornell_box();
    struct Case {
        std::string name;
        SceneDesc source, target;
    };
    std::vector<Case> cases;
    // An edit file, parsed as a user writes it: the tall box becomes coffee's smooth-coated floor.
    mltedit_test::TempDir dir;
    std::string edit = dir.write("coated.pbrt", "MakeNamedMaterial \"TallBox\"\n"
                                                "  \"string type\" [ \"coateddiffuse\" ]\n"
                                                "  \"rgb reflectance\" [ 0.7 0.3 0.1 ]\n"
                                                "  \"float roughness\" [ 0.001 ]\n"
                                                "  \"bool remaproughness\" [ false ]\n");
    SceneDesc coated = apply_edit(s, edit);
    REQUIRE(edited_material_names(s, coated) == std::vector<std::string>{"TallBox"});
    REQUIRE(coated.materials[coated.named_materials.at("TallBox")].type == MLT_MAT_COATED_DIFFUSE);
    cases.push_back(
        {"diffuse -> smooth coateddiffuse (edit file; delta + diffuse lobes)", s, coated});
    cases.push_back(
        {"diffuse -> rough plastic (tinted coat)", s,
         with_material(s, "ShortBox",
                       coated_diffuse_material(make_float3(0.2f, 0.6f, 0.3f), 1.5f, 0.3f, 0.3f,
                                               make_float3(0.5f, 0.5f, 0.5f)))});
    cases.push_back({"diffuse -> coated conductor (rough coat, rough base)", s,
                     with_material(s, "TallBox", coated_copper_material(0.1f, 0.3f))});
    cases.push_back({"diffuse -> coated conductor (smooth coat, smooth base: pure delta)", s,
                     with_material(s, "TallBox", coated_copper_material(0.0f, 0.0f))});
    cases.push_back({"diffuse -> thin dielectric (reflect and pass)", s,
                     with_material(s, "ShortBox", thin_dielectric_material(1.5f))});
    cases.push_back({"diffuse -> diffuse transmission", s,
                     with_material(s, "ShortBox",
                                   diffuse_transmission_material(make_float3(0.3f, 0.5f, 0.3f),
                                                                 make_float3(0.4f, 0.2f, 0.2f)))});
    {
        // The tall box becomes a mix of gold and a coated diffuse (both appended to both tables).
        SceneDesc src = s;
        uint gold = append_material(src, conductor(0.2f));
        uint plastic = append_material(
            src, coated_diffuse_material(make_float3(0.1f, 0.2f, 0.8f), 1.5f, 0.0f, 0.0f));
        cases.push_back({"diffuse -> mix(gold, smooth coateddiffuse, 0.3)", src,
                         with_material(src, "TallBox", mix_of(gold, plastic, 0.3f))});
        // A mix whose material is edited (the mix itself is not): S and T resolve their own
        // tables at every hit, and the edited child is evaluated in both.
        SceneDesc mixed = with_material(src, "TallBox", mix_of(gold, plastic, 0.5f));
        SceneDesc child = mixed;
        child.materials[plastic] = diffuse(0.9f, 0.9f, 0.1f);
        cases.push_back(
            {"mix(gold, coated) -> mix(gold, yellow diffuse): only a child edited", mixed, child});
    }
    uint32_t seed = 60;
    for (const Case& c : cases) {
        INFO(c.name);
        std::vector<float> ref_mean =
            check_difference_matches_pt(c.source, c.target, difference_options(seed++));
        // The edit changes the image (a test that the edit reaches the kernels at all).
        double sum = 0.0;
        for (float v : ref_mean)
            sum += std::fabs(v);
        CHECK(sum > 0.0);
    }
}
