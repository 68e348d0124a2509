// Time budgets and progressive snapshots (issue 15, host/render/sampling_control.h): a budget is
// honoured within 10 %, a snapshot is a valid estimate of what the run renders (the same block
// tests as the full runs), and snapshots do not change a fixed-spp run's bits.
#include "host/render/path_tracer.h"
#include "host/render/pssmlt.h"
#include "host/render/sampling_control.h"
#include "host/rerender/rerender.h"
#include "meshio/edit.h"
#include "tests/support/block_test.h"
#include "tests/support/render_harness.h"
#include "tests/support/run_cli.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>

using namespace mltedit;

namespace {

const std::string kEdits = MLTEDIT_SOURCE_DIR "/scenes/cornell-box/edits/";
const std::string kBox = MLTEDIT_SOURCE_DIR "/scenes/cornell-box/scene.pbrt";

RenderedImage path_trace(const DeviceScene& scene, int spp, uint32_t seed,
                         SamplingControl* control = nullptr,
                         std::function<void(const RenderedImage&)> on_snapshot = {}) {
    PathTraceOptions o;
    o.spp = spp;
    o.seed = seed;
    o.quiet = true;
    o.control = control;
    o.on_snapshot = std::move(on_snapshot);
    return render_path_traced(test::test_device(), test::test_program(), scene, o);
}

MltOptions chain_options(double spp, uint32_t seed) {
    MltOptions o;
    o.spp = spp;
    o.seed = seed;
    o.quiet = true;
    o.batches = 16;
    o.chains = 1024;
    return o;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// The budget's tolerance of the issue: 10 %.
void check_within_budget(double seconds, double budget) {
    INFO("ran " << seconds << " s of a " << budget << " s budget");
    CHECK(seconds <= 1.1 * budget);
    CHECK(seconds >= 0.9 * budget);
}

} // namespace

TEST_CASE("a time budget ends path tracing and the chains within 10 % of it", "[progressive]") {
    SceneDesc box = test::cornell_box();
    SceneOverrides ov = test::small_box();
    ov.width = ov.height = 64;
    HostScene host = prepare_scene(box, nullptr, ov);
    DeviceScene scene = upload_scene(test::test_device(), host);
    const double budget = 2.0;
    // PoCL compiles a kernel at its first launch of a kind (seconds, with a cold cache): these
    // untimed runs of the same sizes do it before the clock starts.
    path_trace(scene, 2, 1);
    MltOptions warm = chain_options(2, 2);
    run_mlt(test::test_device(), test::test_program(), scene, warm);
    SECTION("path tracing") {
        SamplingControl control(budget, 0);
        RenderedImage img = path_trace(scene, 1 << 20, 1, &control);
        check_within_budget(img.seconds, budget);
        CHECK(img.spp > 0);
        CHECK(img.spp < (1 << 20));
    }
    SECTION("PSSMLT, bootstrap included") {
        SamplingControl control(budget, 0);
        MltOptions o = chain_options(1e5, 2);
        o.control = &control;
        MltResult r = run_mlt(test::test_device(), test::test_program(), scene, o);
        check_within_budget(r.seconds_bootstrap + r.seconds_chains, budget);
        CHECK(r.mutations > 0);
        CHECK(r.mutations < (uint64_t)(1e5 * 64 * 64));
    }
}

TEST_CASE("a rerender's time budget is honoured within 10 %, split in the ratio of --split",
          "[progressive][cli]") {
    test::TempDir dir;
    // The source once, then a timed rerender of it (the budget counts from the first sample: the
    // stage times are what it bounds).
    test::CliResult h = test::run_mltedit("render " + kBox + " --resolution 64x64 --spp 64 -q -o " +
                                          dir.str("h.exr"));
    REQUIRE(h.status == 0);
    const std::string rerender = "rerender " + kBox + " --edit " + kEdits +
                                 "tallbox-gold.pbrt --resolution 64x64 --source " +
                                 dir.str("h.exr") + " --split 1:3 -o " + dir.str("t.exr");
    // A first, short run compiles what PoCL compiles at first launch (a cold cache's seconds).
    REQUIRE(test::run_mltedit(rerender + " --time 0.5 -q").status == 0);
    test::CliResult r = test::run_mltedit(rerender + " --time 3");
    INFO(r.output);
    REQUIRE(r.status == 0);
    // "(64x64, ours N1:N2; blend B s, step 1 S1 s, step 2 S2 s, ...)": N1:N2 is the split reached.
    double n1 = 0, n2 = 0, blend = 0, s1 = 0, s2 = 0;
    const size_t at = r.output.find("ours ");
    REQUIRE(at != std::string::npos);
    REQUIRE(std::sscanf(r.output.c_str() + at, "ours %lf:%lf; blend %lf s, step 1 %lf s, step 2 %lf s",
                        &n1, &n2, &blend, &s1, &s2) == 5);
    check_within_budget(blend + s1 + s2, 3.0);
    // Step 2 had three times step 1's time; its mutations cost a little more each.
    CHECK(s2 / s1 > 2.0);
    CHECK(s2 / s1 < 4.5);
    CHECK(n1 > 0);
    CHECK(n2 > n1);
}

TEST_CASE("a progressive snapshot of path tracing is a valid estimate, and snapshots do not "
          "change the final bits",
          "[progressive]") {
    SceneDesc box = test::cornell_box();
    HostScene host = prepare_scene(box, nullptr, test::small_box());
    DeviceScene scene = upload_scene(test::test_device(), host);
    RenderedImage ref = path_trace(scene, 2048, 100);
    RenderedImage plain = path_trace(scene, 256, 5);
    std::optional<RenderedImage> first;
    int snapshots = 0;
    SamplingControl control(0, 0.02);
    RenderedImage progressive = path_trace(scene, 256, 5, &control, [&](const RenderedImage& s) {
        ++snapshots;
        CHECK(s.spp >= 2); // the variance of one sample is unknown
        // One with enough samples per pixel for its per-pixel variances to be trusted.
        if (!first && s.spp >= 16) first = s;
    });
    REQUIRE(snapshots > 0);
    REQUIRE(first);
    CHECK(first->spp < 256);
    test::BlockTestResult b = test::block_z_test(first->mean, first->variance, ref.mean,
                                                 ref.variance, 32, 32, 4, 0.01);
    INFO(b.first_failure);
    CHECK(b.tested >= 100);
    CHECK(b.failures == 0);
    CHECK(progressive.spp == 256);
    CHECK(same_bits(progressive.mean, plain.mean));
    CHECK(same_bits(progressive.variance, plain.variance));
}

TEST_CASE("a progressive snapshot of the chains is a valid estimate, and snapshots do not change "
          "the final bits",
          "[progressive]") {
    SceneDesc box = test::cornell_box();
    HostScene host = prepare_scene(box, nullptr, test::small_box());
    DeviceScene scene = upload_scene(test::test_device(), host);
    RenderedImage ref = path_trace(scene, 2048, 101);
    MltOptions o = chain_options(256, 6);
    MltResult plain = run_mlt(test::test_device(), test::test_program(), scene, o);
    std::optional<MltResult> middle;
    SamplingControl control(0, 0.02);
    o.control = &control;
    o.on_snapshot = [&](const MltResult& r) {
        // The latest snapshot with at least a quarter of the mutations: every block visited.
        if (r.spp_per_batch * o.batches >= 64) middle = r;
    };
    MltResult progressive = run_mlt(test::test_device(), test::test_program(), scene, o);
    REQUIRE(middle);
    CHECK(middle->mutations < progressive.mutations);
    test::BlockTestResult b =
        test::block_t_test(middle->film_a, ref.mean, ref.variance, 32, 32, 8, 0.01);
    INFO(b.first_failure);
    CHECK(b.tested >= 40);
    CHECK(b.failures == 0);
    REQUIRE(progressive.film_a.size() == plain.film_a.size());
    for (size_t k = 0; k < plain.film_a.size(); ++k)
        CHECK(same_bits(progressive.film_a[k], plain.film_a[k]));
}

TEST_CASE("snapshots of the difference chain change no bit either, with a chain count from its "
          "pool's ESS",
          "[progressive]") {
    // The difference chain sizes its chains by its pool's ESS (chains_per_batch_by_pool_ess), so
    // their count is rarely a multiple of the launches' work-group size, and the last work-group
    // holds work-items past the last chain, which only the kernel's range check stops. A
    // snapshot's pool splat once left its own range (all pool samples) in the chains' parameters:
    // after the first snapshot those work-items ran as chains, and splatted outside the films.
    // The chains' pending splats (mlt_flush) are also added and taken out again around each
    // snapshot, here on a two-scene target with a pool splat of its own.
    SceneDesc s = test::cornell_box();
    SceneDesc t = apply_edit(s, kEdits + "tallbox-gold.pbrt");
    HostScene host = prepare_scene(s, &t, test::small_box());
    DeviceScene scene = upload_scene(test::test_device(), host);
    MltOptions o;
    o.target = MLT_TARGET_DIFFERENCE;
    o.spp = 1024;
    o.seed = 5;
    o.quiet = true;
    o.bootstrap = 65536;
    MltResult plain = run_mlt(test::test_device(), test::test_program(), scene, o);
    INFO("chains " << plain.chains);
    REQUIRE(plain.chains % 64 != 0);
    int snapshots = 0;
    SamplingControl control(0, 0.02);
    o.control = &control;
    o.on_snapshot = [&](const MltResult&) { ++snapshots; };
    MltResult progressive = run_mlt(test::test_device(), test::test_program(), scene, o);
    CHECK(snapshots >= 2);
    CHECK(progressive.chains == plain.chains);
    CHECK(progressive.mutations == plain.mutations);
    REQUIRE(progressive.film_a.size() == plain.film_a.size());
    for (size_t k = 0; k < plain.film_a.size(); ++k)
        CHECK(same_bits(progressive.film_a[k], plain.film_a[k]));
    CHECK(progressive.visits == plain.visits);
}

TEST_CASE("a rerender's snapshots are valid: step 1's CV alone, then the three estimates so far",
          "[progressive][rerender]") {
    SceneDesc s = test::cornell_box();
    SceneDesc t = apply_edit(s, kEdits + "tallbox-gold.pbrt");
    RenderedImage h = test::render_desc(s, 1024, 7, test::small_box());
    SourceImage src{h.width, h.height, h.mean, h.variance};
    RenderedImage ref = test::render_desc(t, 1024, 8, test::small_box());
    HostScene host = prepare_scene(s, &t, test::small_box());
    DeviceScene dscene = upload_scene(test::test_device(), host);
    RerenderOptions o;
    // Step 2 long enough for two snapshots: a snapshot waits four times the last one's cost
    // (SamplingControl::snapshot_written), here about 70 ms, and at 128 spp step 2 took about
    // 90 ms, so its second snapshot came after the end in one run of four.
    o.n1 = 128;
    o.n2 = 512;
    o.seed = 9;
    o.quiet = true;
    o.mlt.batches = 16;
    o.mlt.chains = 1024;
    // A first run without snapshots compiles what PoCL compiles at a kernel's first launch (its
    // work-group code, seconds on a cold cache): inside the timed run it pushed every step-2
    // snapshot past the end, and the test failed on a fresh cache.
    rerender(test::test_device(), test::test_program(), dscene, src, o);
    SamplingControl control(0, 0.02);
    o.control = &control;
    std::optional<RerenderOutput> in_step1, in_step2;
    std::string step2_snapshots; // their spp, for the message
    o.on_snapshot = [&](const RerenderOutput& r) {
        if (r.reuse_batches.empty()) {
            in_step1 = r;
            return;
        }
        step2_snapshots += " " + r.metadata.at("mltedit:step2_spp");
        if (std::stod(r.metadata.at("mltedit:step2_spp")) >= 32) in_step2 = r;
    };
    RerenderOutput final_out = rerender(test::test_device(), test::test_program(), dscene, src, o);
    INFO("step-2 snapshots at spp:" << step2_snapshots);
    REQUIRE(in_step1);
    REQUIRE(in_step2);
    std::vector<float> var_with_h(ref.variance.size());
    for (size_t i = 0; i < var_with_h.size(); ++i)
        var_with_h[i] = ref.variance[i] + src.variance[i];
    // Step 1's snapshot: CV alone, its blend weights (1, 0, 0).
    {
        CHECK(same_bits(in_step1->final_rgb.rgb, in_step1->cv.rgb));
        test::BlockTestResult b =
            test::block_t_test(in_step1->cv_batches, ref.mean, var_with_h, 32, 32, 8, 0.01);
        INFO("step 1 snapshot: " << b.first_failure);
        CHECK(b.tested >= 20);
        CHECK(b.failures == 0);
    }
    // Step 2's: every estimate so far agrees with PT(T), and so does the blend's mean (2 %, the
    // full run's stated tolerance: test_rerender).
    for (auto [batches, var, name] :
         {std::tuple{&in_step2->cv_batches, &var_with_h, "cv"},
          std::tuple{&in_step2->reuse_batches, &var_with_h, "reuse"},
          std::tuple{&in_step2->rerender_batches, &ref.variance, "rerender"}}) {
        INFO("step 2 snapshot: " << name);
        test::BlockTestResult b = test::block_t_test(*batches, ref.mean, *var, 32, 32, 8, 0.01);
        INFO(b.first_failure);
        CHECK(b.tested >= 20);
        CHECK(b.failures == 0);
    }
    double sum_blend = 0, sum_ref = 0;
    for (size_t i = 0; i < ref.mean.size(); ++i)
        sum_blend += in_step2->final_rgb.rgb[i], sum_ref += ref.mean[i];
    CHECK(std::fabs(sum_blend / sum_ref - 1) < 0.02);
    CHECK(std::stod(final_out.metadata.at("mltedit:step2_spp")) >=
          std::stod(in_step2->metadata.at("mltedit:step2_spp")));
}

TEST_CASE("--progressive writes valid snapshot files and leaves no temporary files",
          "[progressive][cli]") {
    test::TempDir dir;
    test::CliResult r = test::run_mltedit("render " + kBox +
                                          " --resolution 64x64 --spp 400 --progressive 0.2 -o " +
                                          dir.str("p.exr"));
    INFO(r.output);
    REQUIRE(r.status == 0);
    CHECK(r.output.find("snapshot 1:") != std::string::npos);
    CHECK(r.output.find("400 spp") != std::string::npos);
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(dir.path()))
        names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    CHECK(names == std::vector<std::string>{"p.exr", "p.png"});
}
