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
        integrator == "path" ? ""
        : integrator == "pssmlt"
            ? " --integrator pssmlt --chains 256 --bootstrap 8000"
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
    for (const std::string integrator : {"path", "pssmlt", "difference"}) {
        INFO(integrator);
        test::TempDir dir;
        Image a = render(dir, "a.exr", "POCL_MAX_PTHREAD_COUNT=2", 7, integrator);
        Image b = render(dir, "b.exr", "POCL_MAX_PTHREAD_COUNT=2", 7, integrator);
        Image c = render(dir, "c.exr", "POCL_MAX_PTHREAD_COUNT=1", 7, integrator);
        REQUIRE(a.layers.size() == 2);
        CHECK(same_bits(a, b));
        CHECK(same_bits(a, c));
        Image d = render(dir, "d.exr", "POCL_MAX_PTHREAD_COUNT=2", 8, integrator);
        CHECK_FALSE(same_bits(a, d));
    }
}
