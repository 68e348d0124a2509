// test_textures_render.cpp: textured materials rendered: a constant imagemap matches rgb
// reflectance, and a texture edit's D (split from test_textures.cpp).
#include "tests/support/block_test.h"
#include "host/cl/kernel_args.h"
#include "host/cl/kernel_program.h"
#include "host/upload/texture_table.h"
#include "kernels/shared/geometry/surface.h"
#include "kernels/shared/bsdf/texture.h"
#include "meshio/edit.h"
#include "tests/support/render_harness.h"
#include "tests/support/scene_text.h"

#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <stb_image_write.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>

using namespace mltedit;
using mltedit_test::load_text;
using mltedit_test::TempDir;
using mltedit_test::world;

namespace {

// Writes an 8-bit RGB PNG.
void write_png(const std::string& path, int w, int h, const std::vector<uint8_t>& rgb) {
    REQUIRE(stbi_write_png(path.c_str(), w, h, 3, rgb.data(), 3 * w) != 0);
}

// A unit quad facing the camera (uv over it), under a uniform white sky, one bounce: each pixel
// that sees the quad has expectation = reflectance.
std::string quad_scene(const std::string& material) {
    return R"(Film "rgb" "integer xresolution" [ 16 ] "integer yresolution" [ 16 ]
LookAt 0 0 -3  0 0 0  0 1 0
Camera "perspective" "float fov" [ 20 ]
Integrator "path" "integer maxdepth" [ 1 ]
WorldBegin
LightSource "infinite" "rgb L" [ 1 1 1 ]
)" + material +
           R"(
Shape "trianglemesh" "point3 P" [ -1 -1 0  1 -1 0  1 1 0  -1 1 0 ]
      "integer indices" [ 0 2 1  0 3 2 ] "point2 uv" [ 0 0  1 0  1 1  0 1 ]
)";
}

} // namespace

TEST_CASE("a diffuse quad with a constant-colour imagemap renders as the same rgb reflectance",
          "[textures][render]") {
    // diffusetransmission too (issue 13): its reflectance takes the same texture slot.
    for (const std::string type : {"diffuse", "diffusetransmission"}) {
        INFO(type);
        const std::string extra =
            type == "diffuse" ? "" : " \"rgb transmittance\" [ 0.3 0.2 0.1 ]";
        TempDir dir;
        write_png(dir.file("flat.png"), 3, 2,
                  std::vector<uint8_t>{180, 100, 40, 180, 100, 40, 180, 100, 40, 180, 100, 40,
                                       180, 100, 40, 180, 100, 40});
        SceneDesc textured = load_scene_from_string(
            quad_scene("Texture \"flat\" \"spectrum\" \"imagemap\" \"string filename\" "
                       "\"flat.png\"\nMaterial \"" +
                       type + "\" \"texture reflectance\" \"flat\"" + extra),
            "quad", dir.path().string());
        const std::vector<float>& c = textured.textures.images.at(0)->rgb;
        SceneDesc plain = load_scene_from_string(
            quad_scene(fmt::format(R"(Material "{}" "rgb reflectance" [ {} {} {} ]{})", type,
                                   c[0], c[1], c[2], extra)),
            "quad", ".");
        RenderedImage a = test::render_desc(textured, 64, 11);
        RenderedImage b = test::render_desc(plain, 64, 12);
        REQUIRE(a.nonfinite_samples == 0);
        test::BlockTestResult blocks =
            test::block_z_test(a.mean, a.variance, b.mean, b.variance, 16, 16, 4, 0.01);
        INFO(blocks.first_failure);
        CHECK(blocks.tested > 0);
        CHECK(blocks.failures == 0);
        // The image means, whose standard errors are far smaller than a pixel's.
        for (int ch = 0; ch < 3; ++ch) {
            double ma = 0, mb = 0, va = 0, vb = 0;
            for (size_t i = ch; i < a.mean.size(); i += 3)
                ma += a.mean[i], mb += b.mean[i], va += a.variance[i], vb += b.variance[i];
            double n = a.mean.size() / 3.0;
            CHECK(std::fabs(ma / n - mb / n) < 4 * std::sqrt(va + vb) / n + 1e-6);
        }
        // And a texture that is not constant changes the picture (the check above can fail).
        write_png(dir.file("flat.png"), 1, 1, {20, 20, 20});
        SceneDesc dark = load_scene_from_string(
            quad_scene("Texture \"flat\" \"spectrum\" \"imagemap\" \"string filename\" "
                       "\"flat.png\"\nMaterial \"" +
                       type + "\" \"texture reflectance\" \"flat\"" + extra),
            "quad", dir.path().string());
        RenderedImage d = test::render_desc(dark, 64, 13);
        test::BlockTestResult differ =
            test::block_z_test(d.mean, d.variance, b.mean, b.variance, 16, 16, 4, 0.01);
        CHECK(differ.failures > 0);
    }
}

TEST_CASE("an edit that swaps a material's texture gives D = PT(T) - PT(S)",
          "[textures][two-scene]") {
    TempDir dir;
    std::vector<uint8_t> px;
    std::mt19937 rng(3);
    for (int i = 0; i < 4 * 4 * 3; ++i)
        px.push_back(uint8_t(rng() % 256));
    write_png(dir.file("tiles.png"), 4, 4, px);
    dir.write("scene.pbrt", R"(Film "rgb" "integer xresolution" [ 32 ] "integer yresolution" [ 32 ]
LookAt 0 2 -4  0 0 0  0 1 0
Camera "perspective" "float fov" [ 40 ]
Integrator "path" "integer maxdepth" [ 3 ]
WorldBegin
LightSource "infinite" "rgb L" [ 0.5 0.5 0.5 ]
Material "diffuse"
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [ 4 4 4 ]
  Shape "sphere" "float radius" [ 0.4 ]
AttributeEnd
Texture "checks" "spectrum" "checkerboard" "float uscale" 4 "float vscale" 4
        "rgb tex1" [ 0.8 0.1 0.1 ] "rgb tex2" [ 0.1 0.1 0.8 ]
Texture "rough" "float" "checkerboard" "float uscale" 3 "float vscale" 3
        "float tex1" 0.02 "float tex2" 0.3
MakeNamedMaterial "Floor" "string type" "diffuse" "texture reflectance" "checks"
MakeNamedMaterial "Metal" "string type" "conductor" "texture roughness" "rough"
AttributeBegin
  NamedMaterial "Floor"
  Translate 0 -1 0
  Shape "trianglemesh" "point3 P" [ -3 0 -3  3 0 -3  3 0 3  -3 0 3 ]
        "integer indices" [ 0 2 1  0 3 2 ] "point2 uv" [ 0 0  1 0  1 1  0 1 ]
AttributeEnd
AttributeBegin
  NamedMaterial "Metal"
  Translate 1.2 -0.4 0.5
  Shape "sphere" "float radius" [ 0.6 ]
AttributeEnd
)");
    dir.write("edit.pbrt", R"(Texture "tiles" "spectrum" "imagemap" "string filename" "tiles.png"
        "float uscale" 2 "float vscale" 2
MakeNamedMaterial "Floor" "string type" "diffuse" "texture reflectance" "tiles"
)");
    // Redefines the textures and materials exactly as they were: nothing is edited.
    dir.write("same.pbrt", R"(Texture "checks" "spectrum" "checkerboard" "float uscale" 4
        "float vscale" 4 "rgb tex1" [ 0.8 0.1 0.1 ] "rgb tex2" [ 0.1 0.1 0.8 ]
MakeNamedMaterial "Floor" "string type" "diffuse" "texture reflectance" "checks"
)");
    SceneDesc s = load_scene(dir.file("scene.pbrt"));
    SceneDesc t = apply_edit(s, dir.file("edit.pbrt"));
    SceneDesc same = apply_edit(s, dir.file("same.pbrt"));
    SceneOverrides ov;
    ov.max_depth = 3;
    {
        HostScene host = prepare_scene(s, &t, ov);
        CHECK(host.edited[s.named_materials.at("Floor")] == 1);
        CHECK(host.edited[s.named_materials.at("Metal")] == 0);
        HostScene unchanged = prepare_scene(s, &same, ov);
        for (uint32_t e : unchanged.edited)
            CHECK(e == 0);
        // T's new texture lies beyond S's part of the merged table (the part scene_hash covers).
        CHECK(host.textures.nodes.size() > host.textures.source_nodes);
        // The meshio view agrees, though `same` numbers its (appended) nodes differently.
        CHECK(edited_material_names(s, t) == std::vector<std::string>{"Floor"});
        CHECK(edited_material_names(s, same).empty());
    }
    RenderedImage hs = test::render_desc(s, 512, 101, ov);
    RenderedImage ft = test::render_desc(t, 512, 102, ov);
    std::vector<float> ref_mean(hs.mean.size()), ref_var(hs.mean.size());
    double moved = 0;
    for (size_t i = 0; i < ref_mean.size(); ++i) {
        ref_mean[i] = ft.mean[i] - hs.mean[i];
        ref_var[i] = ft.variance[i] + hs.variance[i];
        moved += std::fabs(ref_mean[i]);
    }
    CHECK(moved / ref_mean.size() > 0.01); // the edit is visible
    MltOptions o;
    o.target = MLT_TARGET_DIFFERENCE;
    o.spp = 64;
    o.batches = 16;
    o.chains = 1024;
    o.seed = 40;
    MltResult d = test::mlt_desc(s, &t, o, ov);
    CHECK(d.stats.counts[MLT_STAT_NONFINITE] == 0);
    test::BlockTestResult blocks = test::block_t_test(d.film_a, ref_mean, ref_var, 32, 32, 8, 0.01);
    INFO(blocks.first_failure);
    CHECK(blocks.tested > 0);
    CHECK(blocks.failures == 0);
    test::BlockTestResult mean = test::image_mean_t_test(d.film_a, ref_mean, ref_var, 0.01);
    INFO(mean.first_failure);
    CHECK(mean.failures == 0);
}
