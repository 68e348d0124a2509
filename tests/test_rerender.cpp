// The re-rendering pipeline (ALGORITHM.md §4-§5): each of its estimates converges to PT(T), an
// edit that changes nothing gives exactly zero differences, and bad input is refused clearly.
#include "tests/support/block_test.h"
#include "host/rerender/rerender.h"
#include "host/rerender/rjn16.h"
#include "meshio/edit.h"
#include "meshio/image_io.h"
#include "tests/support/render_harness.h"
#include "tests/support/run_cli.h"

#include <catch2/catch.hpp>

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <tuple>
#include <filesystem>
#include <fstream>

using namespace mltedit;

namespace {

SceneOverrides small() {
    SceneOverrides ov;
    ov.width = 32;
    ov.height = 32;
    ov.max_depth = 3;
    return ov;
}

const std::string kEdits = MLTEDIT_SOURCE_DIR "/scenes/cornell-box/edits/";
const std::string kBox = MLTEDIT_SOURCE_DIR "/scenes/cornell-box/scene.pbrt";

SourceImage source_of(const SceneDesc& s, int spp, uint32_t seed) {
    RenderedImage h = test::render_desc(s, spp, seed, small());
    return SourceImage{h.width, h.height, h.mean, h.variance};
}

RerenderOutput run(const SceneDesc& s, const SceneDesc& t, const SourceImage& src,
                   RerenderMethod method, uint32_t seed,
                   LargeStepPixels large_steps = MltOptions{}.large_step_pixels, int n = 64) {
    HostScene host = prepare_scene(s, &t, small());
    DeviceScene dscene = upload_scene(test::test_device(), host);
    RerenderOptions o;
    o.method = method;
    o.n1 = o.n2 = n; // mutations per pixel of each step
    o.seed = seed;
    o.quiet = true;
    o.mlt.batches = 16;
    o.mlt.chains = 1024;
    o.mlt.large_step_pixels = large_steps;
    return rerender(test::test_device(), test::test_program(), dscene, src, o);
}

} // namespace

TEST_CASE("an edit that changes nothing: the difference and reuse - H are exactly zero",
          "[rerender]") {
    SceneDesc s = test::cornell_box();
    SceneDesc t = apply_edit(s, kEdits + "no-change.pbrt");
    SourceImage src = source_of(s, 16, 1);
    RerenderOutput r = run(s, t, src, RerenderMethod::Ours, 2);
    for (size_t i = 0; i < r.difference.size(); ++i) {
        REQUIRE(r.difference[i] == 0.0f);
        REQUIRE(r.reuse[i] == src.rgb[i]);
        REQUIRE(r.cv[i] == src.rgb[i]);
    }
}

TEST_CASE("CV, reuse and re-render each converge to PT(T)", "[rerender]") {
    SceneDesc s = test::cornell_box();
    SourceImage src = source_of(s, 1024, 3);
    uint32_t seed = 10;
    for (const char* edit : {"leftwall-blue.pbrt", "tallbox-gold.pbrt", "shortbox-glass.pbrt"}) {
        INFO(edit);
        SceneDesc t = apply_edit(s, kEdits + edit);
        RenderedImage ref = test::render_desc(t, 1024, seed++, small());
        RerenderOutput r = run(s, t, src, RerenderMethod::Ours, seed++);
        // CV and reuse share H_M across batches: its variance joins the reference's.
        std::vector<float> var_with_h(ref.variance.size());
        for (size_t i = 0; i < var_with_h.size(); ++i)
            var_with_h[i] = ref.variance[i] + src.variance[i];
        struct {
            const char* name;
            const std::vector<std::vector<float>>* batches;
            const std::vector<float>* var;
        } estimates[] = {{"cv", &r.cv_batches, &var_with_h},
                         {"reuse", &r.reuse_batches, &var_with_h},
                         {"rerender", &r.rerender_batches, &ref.variance}};
        for (const auto& e : estimates) {
            INFO(e.name);
            test::BlockTestResult b =
                test::block_t_test(*e.batches, ref.mean, *e.var, 32, 32, 8, 0.01);
            INFO(b.first_failure);
            CHECK(b.tested >= 40);
            CHECK(b.failures == 0);
        }
        // The blend is consistent, not unbiased (its weights depend on the data): its image mean
        // must agree with PT(T) to 2% (a stated tolerance, far above the references' noise).
        double sum_blend = 0, sum_ref = 0;
        for (size_t i = 0; i < ref.mean.size(); ++i)
            sum_blend += r.final_rgb[i], sum_ref += ref.mean[i];
        CHECK(std::fabs(sum_blend / sum_ref - 1) < 0.02);
        for (float w : r.weights)
            CHECK(std::isfinite(w));
    }
}

TEST_CASE("the tails of the block t-tests of ours' estimates over fresh seeds",
          "[.tails][rerender]") {
    // Hidden (a measurement, not a check; README "Chains"): the test above with its seeds
    // replaced by MLTEDIT_TAILS_SEEDS fresh ones (default 8, from 100) on MLTEDIT_TAILS_EDIT
    // (default leftwall-blue.pbrt), with --large-step-pixels MLTEDIT_TAILS_PIXELS (uniform,
    // pool or importance; default uniform) and a 4096-spp reference. One line per seed: each
    // estimate's failing blocks and worst |t| at the test's own bound. Run it as
    //   MLTEDIT_TAILS_EDIT=shortbox-glass.pbrt build/test_rerender "[tails]"
    auto env = [](const char* name, const char* fallback) {
        const char* v = std::getenv(name);
        return std::string(v && *v ? v : fallback);
    };
    const std::string edit = env("MLTEDIT_TAILS_EDIT", "leftwall-blue.pbrt");
    const int seeds = std::stoi(env("MLTEDIT_TAILS_SEEDS", "8"));
    const std::string pixels = env("MLTEDIT_TAILS_PIXELS", "uniform");
    const LargeStepPixels mode = pixels == "pool"         ? LargeStepPixels::Pool
                                 : pixels == "importance" ? LargeStepPixels::Importance
                                                          : LargeStepPixels::Uniform;
    SceneDesc s = test::cornell_box();
    SourceImage src = source_of(s, 1024, 3);
    SceneDesc t = apply_edit(s, kEdits + edit);
    RenderedImage ref = test::render_desc(t, 4096, 11, small());
    std::vector<float> var_with_h(ref.variance.size());
    for (size_t i = 0; i < var_with_h.size(); ++i)
        var_with_h[i] = ref.variance[i] + src.variance[i];
    int failing_runs = 0;
    for (int seed = 100; seed < 100 + seeds; ++seed) {
        RerenderOutput r = run(s, t, src, RerenderMethod::Ours, (uint32_t)seed, mode);
        std::string line = fmt::format("{} {} seed {}:", edit, pixels, seed);
        bool failed = false;
        for (auto [name, batches, var] :
             {std::tuple{"cv", &r.cv_batches, &var_with_h},
              std::tuple{"reuse", &r.reuse_batches, &var_with_h},
              std::tuple{"rerender", &r.rerender_batches, &ref.variance}}) {
            test::BlockTestResult b = test::block_t_test(*batches, ref.mean, *var, 32, 32, 8, 0.01);
            line += fmt::format("  {} {} failing, worst |t| {:.2f}", name, b.failures, b.worst_t);
            if (b.failures > 0) line += fmt::format(" ({})", b.first_failure);
            failed = failed || b.failures > 0;
        }
        failing_runs += failed;
        std::printf("%s\n", line.c_str());
    }
    std::printf("%s %s: %d of %d seeds with a failing block\n", edit.c_str(), pixels.c_str(),
                failing_runs, seeds);
    CHECK(seeds > 0);
}

TEST_CASE("the baselines' reuse and re-render converge to PT(T)", "[rerender]") {
    SceneDesc s = test::cornell_box();
    SourceImage src = source_of(s, 1024, 4);
    SceneDesc t = apply_edit(s, kEdits + "tallbox-gold.pbrt");
    RenderedImage ref = test::render_desc(t, 1024, 40, small());
    std::vector<float> var_with_h(ref.variance.size());
    for (size_t i = 0; i < var_with_h.size(); ++i)
        var_with_h[i] = ref.variance[i] + src.variance[i];
    SECTION("rjn16-mlt: batches of the Q0 chain") {
        // 128 mutations per pixel: with Russian roulette in the chains (the default) the batch
        // means of the dim top-left block are skewed at 64, and their t over 32 seeds (41 - 72)
        // had a standard deviation of 1.46 there against t(15)'s 1.07; at 128 it is 1.04, and
        // over all 16 blocks 1.04 with 0.8 % of |t| above 3 (t(15): 0.9 %), 2026-12-22.
        RerenderOutput r =
            run(s, t, src, RerenderMethod::Rjn16Mlt, 41, MltOptions{}.large_step_pixels, 128);
        for (auto [batches, var, name] :
             {std::tuple{&r.reuse_batches, &var_with_h, "reuse"},
              std::tuple{&r.rerender_batches, &ref.variance, "rerender"}}) {
            INFO(name);
            test::BlockTestResult b = test::block_t_test(*batches, ref.mean, *var, 32, 32, 8, 0.01);
            INFO(b.first_failure);
            CHECK(b.tested >= 40);
            CHECK(b.failures == 0);
        }
    }
    SECTION("rjn16: independent samples, per-sample variances") {
        HostScene host = prepare_scene(s, &t, small());
        DeviceScene dscene = upload_scene(test::test_device(), host);
        Rjn16Samples r =
            render_rjn16_samples(test::test_device(), test::test_program(), dscene, 256, 42, true, true);
        std::vector<float> reuse(r.mean_d.size());
        for (size_t i = 0; i < reuse.size(); ++i)
            reuse[i] = src.rgb[i] + r.mean_d[i];
        test::BlockTestResult b1 =
            test::block_z_test(reuse, r.moments.var_d, ref.mean, var_with_h, 32, 32, 8, 0.01);
        INFO(b1.first_failure);
        CHECK(b1.failures == 0);
        test::BlockTestResult b2 =
            test::block_z_test(r.mean_f, r.moments.var_f, ref.mean, ref.variance, 32, 32, 8, 0.01);
        INFO(b2.first_failure);
        CHECK(b2.failures == 0);
    }
}

TEST_CASE("rerender refuses bad input with clear messages", "[rerender][cli]") {
    test::TempDir dir;
    std::string gold = kEdits + "tallbox-gold.pbrt";
    std::string base = "rerender " + kBox + " --edit " + gold + " --resolution 16x16 ";
    // A source of the wrong size.
    test::CliResult r = test::run_mltedit("render " + kBox + " --resolution 8x8 --spp 2 -q -o " +
                                          dir.str("h8.exr"));
    REQUIRE(r.status == 0);
    r = test::run_mltedit(base + "--source " + dir.str("h8.exr") + " -o " + dir.str("o.exr"));
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains("8x8"));
    // A source of another scene (same size): refused unless forced.
    r = test::run_mltedit("render " + kBox + " --edit " + gold +
                          " --resolution 16x16 --spp 2 -q -o " + dir.str("other.exr"));
    REQUIRE(r.status == 0);
    r = test::run_mltedit(base + "--source " + dir.str("other.exr") + " -o " + dir.str("o.exr"));
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains("another scene"));
    // A source with a NaN pixel.
    Image nan_src;
    nan_src.width = nan_src.height = 16;
    nan_src.layers.push_back({"", std::vector<float>(16 * 16 * 3, 0.5f)});
    nan_src.layers[0].rgb[100] = std::nanf("");
    write_exr(dir.str("nan.exr"), nan_src);
    r = test::run_mltedit(base + "--source " + dir.str("nan.exr") + " --force-source -o " +
                          dir.str("o.exr"));
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains("NaN"));
    // Splits that do not add up, and N1 = 0 for ours.
    r = test::run_mltedit(base + "--spp 64 --split 10:20 -o " + dir.str("o.exr"));
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains("adds up to 30"));
    r = test::run_mltedit(base + "--split 0:64 -o " + dir.str("o.exr"));
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains("N1 = 0"));
    // --spp 1 without --split: the default split is to blame, not a --split never given.
    r = test::run_mltedit(base + "--spp 1 -o " + dir.str("o.exr"));
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains("--spp 1 is too few for --method ours") &&
                             !Catch::Contains("--split with"));
    // An unknown material in the edit.
    std::string bad = dir.str("bad.pbrt");
    std::ofstream(bad) << "MakeNamedMaterial \"Nope\" \"string type\" \"diffuse\"\n";
    r = test::run_mltedit("rerender " + kBox + " --edit " + bad + " -o " + dir.str("o.exr"));
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains("Nope"));
    CHECK_FALSE(std::filesystem::exists(dir.str("o.exr")));
}

TEST_CASE("a corrupt cached source render is rendered again with a warning", "[rerender][cli]") {
    // Issue 13: a truncated entry in the source cache made every later rerender fail until it was
    // deleted by hand. The odd resolution gives this test its own cache entry.
    test::TempDir dir;
    std::string cmd = "rerender " + kBox + " --edit " + kEdits +
                      "tallbox-gold.pbrt --resolution 14x10 --source-spp 8 --spp 8 --chains 64 " +
                      "--bootstrap 2000 -o ";
    test::CliResult first = test::run_mltedit(cmd + dir.str("a.exr"));
    INFO(first.output);
    REQUIRE(first.status == 0);
    const std::string marker = "(cached as ";
    const size_t at = first.output.find(marker);
    std::string cached;
    if (at != std::string::npos) {
        const size_t start = at + marker.size();
        cached = first.output.substr(start, first.output.find(')', start) - start);
    } else { // an earlier run of the suite left it: its name is printed on reuse
        const std::string reuse = "reusing the cached render ";
        const size_t r = first.output.find(reuse);
        REQUIRE(r != std::string::npos);
        const size_t start = r + reuse.size();
        cached = first.output.substr(start, first.output.find('\n', start) - start);
    }
    REQUIRE(std::filesystem::exists(cached));
    const auto size = std::filesystem::file_size(cached);
    std::filesystem::resize_file(cached, size / 2);
    test::CliResult second = test::run_mltedit(cmd + dir.str("b.exr"));
    INFO(second.output);
    REQUIRE(second.status == 0);
    CHECK_THAT(second.output, Catch::Contains("warning: the cached source render is unusable") &&
                                  Catch::Contains("rendering it again"));
    CHECK(std::filesystem::file_size(cached) == size); // replaced by a whole render
    // The same seed renders the same source, so the re-render is bit-identical to the first.
    CHECK(read_exr(dir.str("a.exr")).find_layer("")->rgb ==
          read_exr(dir.str("b.exr")).find_layer("")->rgb);
    test::CliResult third = test::run_mltedit(cmd + dir.str("c.exr"));
    CHECK(third.status == 0);
    CHECK_THAT(third.output, !Catch::Contains("unusable"));
}

TEST_CASE("rerender runs every method end to end and N2 = 0 gives CV alone", "[rerender][cli]") {
    test::TempDir dir;
    std::string gold = kEdits + "tallbox-gold.pbrt";
    test::CliResult r = test::run_mltedit("render " + kBox + " --resolution 16x16 --spp 64 -q -o " +
                                          dir.str("h.exr"));
    REQUIRE(r.status == 0);
    std::string base = "rerender " + kBox + " --edit " + gold +
                       " --resolution 16x16 --chains 64 --bootstrap 4000 -q --source " +
                       dir.str("h.exr") + " --spp 16 ";
    for (const char* m : {"ours", "rjn16", "rjn16-mlt", "pssmlt"}) {
        INFO(m);
        r = test::run_mltedit(base + "--method " + m + " -o " + dir.str(std::string(m) + ".exr"));
        INFO(r.output);
        CHECK(r.status == 0);
    }
    // The paper's per-sample variance estimator runs too, and gives another variance layer.
    r = test::run_mltedit(base + "--variance per-sample -o " + dir.str("ps.exr"));
    INFO(r.output);
    REQUIRE(r.status == 0);
    Image ps = read_exr(dir.str("ps.exr")), batch = read_exr(dir.str("ours.exr"));
    CHECK(ps.metadata.at("mltedit:variance") == "per-sample");
    // Step 2's pixel factor is recorded; 0 (ALGORITHM.md §4's absolute factor) is another image.
    CHECK(batch.metadata.at("mltedit:importance_relative") == "0.5");
    r = test::run_mltedit(base + "--importance-relative 0 -o " + dir.str("abs.exr"));
    INFO(r.output);
    REQUIRE(r.status == 0);
    Image absolute = read_exr(dir.str("abs.exr"));
    CHECK(absolute.metadata.at("mltedit:importance_relative") == "0");
    CHECK(absolute.find_layer("")->rgb != batch.find_layer("")->rgb);
    CHECK(ps.find_layer("variance")->rgb != batch.find_layer("variance")->rgb);
    for (float v : ps.find_layer("variance")->rgb)
        CHECK(std::isfinite(v));
    r = test::run_mltedit(base + "--split 16:0 -o " + dir.str("cv.exr"));
    INFO(r.output);
    REQUIRE(r.status == 0);
    Image cv = read_exr(dir.str("cv.exr"));
    const ImageLayer* w = cv.find_layer("weights");
    REQUIRE(w);
    for (size_t i = 0; i < w->rgb.size(); i += 3)
        REQUIRE(w->rgb[i] == 1.0f);
    // The no-change shortcut returns the source image itself.
    r = test::run_mltedit("rerender " + kBox + " --edit " + kEdits + "no-change.pbrt " +
                          "--resolution 16x16 --source " + dir.str("h.exr") + " -o " +
                          dir.str("same.exr"));
    CHECK(r.status == 0);
    CHECK_THAT(r.output, Catch::Contains("changes no material"));
    Image same = read_exr(dir.str("same.exr")), h = read_exr(dir.str("h.exr"));
    CHECK(same.find_layer("")->rgb == h.find_layer("")->rgb);
}
