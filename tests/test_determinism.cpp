// Determinism (DEVELOPERS.md): the same scene, seed and device give bit-identical EXR data, run
// after run and whatever PoCL's thread count; a different seed gives different data.
#include "meshio/image_io.h"
#include "tests/support/run_cli.h"

#include <catch2/catch.hpp>

#include <cstring>

using namespace mltedit;

namespace {

Image render(const test::TempDir& dir, const std::string& name, const std::string& env, int seed,
             const std::string& integrator = "path") {
    std::string out = dir.str(name);
    std::string extra =
        integrator == "path"          ? ""
        : integrator == "path-scalar" ? " --lanes off"
        : integrator == "pssmlt"      ? " --integrator pssmlt --chains 256 --bootstrap 8000"
        : integrator == "pssmlt-scalar"
            ? " --integrator pssmlt --chains 256 --bootstrap 8000 --lanes off"
            : " --integrator difference --chains 256 --bootstrap 8000 --edit " MLTEDIT_SOURCE_DIR
              "/scenes/cornell-box/edits/tallbox-gold.pbrt";
    test::CliResult r = test::run_mltedit(
        "render " MLTEDIT_SOURCE_DIR "/scenes/cornell-box/scene.pbrt --resolution 40x32 --spp 8 "
        "--quiet --seed " +
            std::to_string(seed) + " -o " + out + extra,
        env);
    INFO(r.output);
    REQUIRE(r.status == 0);
    return read_exr(out);
}

bool same_bits(const Image& a, const Image& b) {
    if (a.layers.size() != b.layers.size()) return false;
    for (size_t i = 0; i < a.layers.size(); ++i) {
        const auto& x = a.layers[i].rgb;
        const auto& y = b.layers[i].rgb;
        if (a.layers[i].name != b.layers[i].name || x.size() != y.size()) return false;
        if (std::memcmp(x.data(), y.data(), x.size() * sizeof(float)) != 0) return false;
    }
    return true;
}

} // namespace

TEST_CASE("same seed: bit-identical images, also with 1 and 2 PoCL threads", "[determinism]") {
    // path and pssmlt: the Cornell box takes the lane kernels (tests/test_pt_lanes.cpp,
    // test_pssmlt.cpp); path-scalar is render_pt, pssmlt-scalar mlt_step.
    for (const std::string integrator :
         {"path", "path-scalar", "pssmlt", "pssmlt-scalar", "difference"}) {
        INFO(integrator);
        test::TempDir dir;
        Image a = render(dir, "a.exr", "POCL_MAX_PTHREAD_COUNT=2", 7, integrator);
        Image b = render(dir, "b.exr", "POCL_MAX_PTHREAD_COUNT=2", 7, integrator);
        Image c = render(dir, "c.exr", "POCL_MAX_PTHREAD_COUNT=1", 7, integrator);
        REQUIRE(a.layers.size() == 2);
        if (integrator == "path") CHECK(a.metadata.at("mltedit:kernel") == "render_pt_lanes");
        if (integrator == "path-scalar") CHECK(a.metadata.at("mltedit:kernel") == "render_pt");
        if (integrator == "pssmlt") CHECK(a.metadata.at("mltedit:kernel") == "mlt_step_lanes");
        if (integrator == "pssmlt-scalar") CHECK(a.metadata.at("mltedit:kernel") == "mlt_step");
        CHECK(same_bits(a, b));
        CHECK(same_bits(a, c));
        Image d = render(dir, "d.exr", "POCL_MAX_PTHREAD_COUNT=2", 8, integrator);
        CHECK_FALSE(same_bits(a, d));
    }
}

TEST_CASE("the 32-bit carry fallback gives films bit-identical to int64 atomics", "[determinism]") {
    // Issue 14: devices without cl_khr_int64_base_atomics add each 64-bit splat with two 32-bit
    // atomic adds and a carry (mlt_chain.h). MLTEDIT_ATOMICS=split32 forces that path on PoCL.
    // The mean and the batch-means variance are both functions of the films, so equal EXR data
    // means equal films; rerender covers steps 1 and 2 of ours.
    for (const std::string integrator : {"pssmlt", "difference"}) {
        INFO(integrator);
        test::TempDir dir;
        Image a = render(dir, "a.exr", "MLTEDIT_ATOMICS=int64", 7, integrator);
        Image b = render(dir, "b.exr", "MLTEDIT_ATOMICS=split32 POCL_MAX_PTHREAD_COUNT=1", 7,
                         integrator);
        CHECK(a.metadata.at("mltedit:film_atomics") == "int64");
        CHECK(b.metadata.at("mltedit:film_atomics") == "split32");
        CHECK(same_bits(a, b)); // with one PoCL thread against two: thread count changes nothing
    }
    test::TempDir dir;
    const std::string cmd = "rerender " MLTEDIT_SOURCE_DIR "/scenes/cornell-box/scene.pbrt --edit "
                            MLTEDIT_SOURCE_DIR "/scenes/cornell-box/edits/tallbox-gold.pbrt "
                            "--resolution 24x16 --source-spp 8 --spp 16 --chains 128 "
                            "--bootstrap 4000 -q -o ";
    test::CliResult r1 = test::run_mltedit(cmd + dir.str("int64.exr"), "MLTEDIT_ATOMICS=int64");
    test::CliResult r2 = test::run_mltedit(cmd + dir.str("split.exr"), "MLTEDIT_ATOMICS=split32");
    INFO(r1.output << r2.output);
    REQUIRE(r1.status == 0);
    REQUIRE(r2.status == 0);
    CHECK(same_bits(read_exr(dir.str("int64.exr")), read_exr(dir.str("split.exr"))));
    // A bad value is refused, naming the variable.
    test::CliResult bad = test::run_mltedit(cmd + dir.str("bad.exr"), "MLTEDIT_ATOMICS=int128");
    CHECK(bad.status != 0);
    CHECK_THAT(bad.output, Catch::Contains("MLTEDIT_ATOMICS=int128: expected auto, int64 or "
                                           "split32"));
}
