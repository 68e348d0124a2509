// test_path_finite.cpp: long paths through near-specular rough lobes stay finite.
//
// A GGX lobe just above the smooth threshold (alpha 0.002; the coffee scene's coateddiffuse has
// 0.001) is not a delta lobe, so its f and pdf are ordinary numbers of order 1 / (pi alpha^2) =
// 8e4 and more. A path that bounces a dozen times between two such surfaces has a throughput
// product f |cos| and a pdf product far beyond the float range, although their ratio is about 1;
// the path sampler keeps both divided by a common scale (path_sampler.h) so that every
// contribution g / denom is a ratio of representable numbers. Before that, both products
// overflowed to infinity and every such sample was inf / inf = NaN (dropped and counted).
//
// The scene: the camera between two large parallel plates one unit apart, both a rough, nearly
// white conductor (eta 0.01, k 10: F = 0.9996 at normal incidence), the far one also a two-sided
// area light of radiance 1. Looking at the near plate, a path alternates between the plates;
// with maxdepth 17 it reaches the emitting plate at bounces 1, 3, ..., 17, after 1, 3, ..., 17
// reflections, so a pixel sees sum_j F^(2j - 1) (about 8.97) times the emitted radiance, less what
// masking-shadowing loses at these near-normal angles (of order alpha^2, negligible) and the
// light that leaves the 100 x 100 plates (none: the rays drift sideways by at most 2 units).
#include "kernels/shared/bsdf/fresnel.h"
#include "tests/support/render_harness.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <string>

using namespace mltedit;

namespace {

std::string corridor(float alpha) {
    std::string a = std::to_string(alpha);
    return R"(
Film "rgb" "integer xresolution" [ 8 ] "integer yresolution" [ 8 ]
LookAt 0 0 0.5  0 0 0  0 1 0
Camera "perspective" "float fov" [ 10 ]
Integrator "path" "integer maxdepth" [ 17 ]
WorldBegin
Material "conductor" "float roughness" [ )" +
           a + R"( ] "bool remaproughness" false
    "rgb eta" [ 0.01 0.01 0.01 ] "rgb k" [ 10 10 10 ]
Shape "trianglemesh" "point3 P" [ -50 -50 0  50 -50 0  50 50 0  -50 50 0 ]
    "integer indices" [ 0 1 2  0 2 3 ]
AttributeBegin
AreaLightSource "diffuse" "rgb L" [ 1 1 1 ] "bool twosided" true
Shape "trianglemesh" "point3 P" [ -50 -50 1  50 -50 1  50 50 1  -50 50 1 ]
    "integer indices" [ 0 1 2  0 2 3 ]
AttributeEnd
)";
}

} // namespace

TEST_CASE("paths of many near-specular rough bounces give finite samples", "[render][finite]") {
    SceneDesc scene = load_scene_from_string(corridor(0.002f), "corridor", MLTEDIT_SOURCE_DIR);
    RenderedImage img = test::render_desc(scene, 16, 3);
    REQUIRE(img.mean.size() == size_t(8 * 8 * 3));
    CHECK(img.nonfinite_samples == 0);
    // The 9 emitter hits (header comment), per channel, with F at normal incidence (the rays are
    // within 7 degrees of the normal, where F changes by less than 1e-5).
    const Material& plate = scene.materials.at(scene.meshes.at(0).material);
    for (int c = 0; c < 3; ++c) {
        double F = fr_complex(1.0f, plate.cond_eta[c], plate.cond_k[c]), expected = 0;
        for (int j = 1; j <= 9; ++j)
            expected += std::pow(F, 2 * j - 1);
        double sum = 0;
        for (size_t i = c; i < img.mean.size(); i += 3)
            sum += img.mean[i];
        INFO("channel " << c << " F " << F);
        CHECK(sum / (img.mean.size() / 3) == Approx(expected).epsilon(0.01));
    }
}

TEST_CASE("two-scene chains through near-specular rough bounces give finite samples",
          "[two-scene][finite]") {
    // S and T differ in the plates' roughness, so both scenes evaluate every vertex and the
    // two-scene denominators mix their pdf products.
    SceneDesc s = load_scene_from_string(corridor(0.002f), "corridor-s", MLTEDIT_SOURCE_DIR);
    SceneDesc t = load_scene_from_string(corridor(0.003f), "corridor-t", MLTEDIT_SOURCE_DIR);
    MltOptions o;
    o.target = MLT_TARGET_DIFFERENCE;
    o.spp = 16;
    o.batches = 2;
    o.chains = 64;
    o.bootstrap = 4096;
    o.seed = 9;
    MltResult d = test::mlt_desc(s, &t, o);
    CHECK(d.stats.counts[MLT_STAT_NONFINITE] == 0);
    for (double b : d.b)
        CHECK(std::isfinite(b));
    for (const auto& batch : d.film_a)
        for (float v : batch)
            REQUIRE(std::isfinite(v));
}
