// Textures (kernels/shared/bsdf/texture.h, meshio/textures.cpp, host/upload/texture_table.h): the
// device's lookup equals the host's and an independent bilinear reference under every wrap mode;
// 8-bit images are decoded by their encoding; checkerboard, scale and mix compose as pbrt-v4's;
// each class parses and its errors name file:line; a constant-colour imagemap renders as the same
// rgb reflectance; and an edit that swaps a material's texture gives D = PT(T) - PT(S).
#include "tests/support/block_test.h"
#include "host/cl/kernel_args.h"
#include "host/cl/kernel_program.h"
#include "host/upload/texture_table.h"
#include "kernels/shared/geometry/surface.h"
#include "kernels/shared/bsdf/texture.h"
#include "meshio/edit.h"
#include "meshio/image_io.h"
#include "tests/support/render_harness.h"
#include "tests/support/scene_text.h"

#include <OpenEXR/ImfRgbaFile.h>
#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <stb_image_write.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <random>

using namespace mltedit;
using mltedit_test::load_text;
using mltedit_test::TempDir;
using mltedit_test::world;

namespace {

TexNode zero_node(uint type) {
    TexNode n;
    std::memset(&n, 0, sizeof n);
    n.type = type;
    n.mapping[0] = n.mapping[1] = 1;
    return n;
}

TexNode constant(float r, float g, float b) {
    TexNode n = zero_node(MLT_TEX_CONSTANT);
    n.value[0] = r, n.value[1] = g, n.value[2] = b;
    return n;
}

TextureView view_of(const TextureBuffers& t) {
    return TextureView{t.texels.data(), t.images.data(), t.nodes.data()};
}

// A 5 x 3 image of random texels (non-square and odd, so that x/y mix-ups and off-by-one wraps
// show), followed by image nodes under each wrap mode and a composed tree.
TextureBuffers random_table(std::mt19937& rng) {
    std::uniform_real_distribution<float> u(0, 1);
    TextureBuffers t;
    TexImage im{};
    im.width = 5, im.height = 3;
    t.images.push_back(im);
    for (uint i = 0; i < im.width * im.height; ++i)
        t.texels.insert(t.texels.end(), {u(rng), u(rng), u(rng), 0.0f});
    for (uint wrap : {MLT_TEX_WRAP_REPEAT, MLT_TEX_WRAP_CLAMP, MLT_TEX_WRAP_BLACK}) {
        TexNode n = zero_node(MLT_TEX_IMAGE);
        n.wrap = wrap;
        n.value[0] = 1.5f; // scale
        n.mapping[0] = 1.25f, n.mapping[1] = 0.75f, n.mapping[2] = 0.1f, n.mapping[3] = -0.2f;
        t.nodes.push_back(n);
    }
    // Node 3: inverted repeat image; 4, 5: constants; 6: checker(4, 5); 7: scale(3, 4);
    // 8: mix(6, 7, amount = node 0).
    TexNode inv = t.nodes[0];
    inv.invert = 1;
    inv.value[0] = 1;
    t.nodes.push_back(inv);
    t.nodes.push_back(constant(0.2f, 0.4f, 0.6f));
    t.nodes.push_back(constant(0.9f, 0.5f, 0.1f));
    TexNode checker = zero_node(MLT_TEX_CHECKER);
    checker.mapping[0] = 3, checker.mapping[1] = 2;
    checker.child[0] = 4, checker.child[1] = 5;
    t.nodes.push_back(checker);
    TexNode scale = zero_node(MLT_TEX_SCALE);
    scale.child[0] = 3, scale.child[1] = 4;
    t.nodes.push_back(scale);
    TexNode mix = zero_node(MLT_TEX_MIX);
    mix.child[0] = 6, mix.child[1] = 7, mix.child[2] = 0;
    t.nodes.push_back(mix);
    return t;
}

// Texel (x, y) under `wrap`, written independently of texture.h (double precision, std::).
std::array<double, 3> ref_texel(const TextureBuffers& t, long x, long y, uint wrap) {
    const long w = t.images[0].width, h = t.images[0].height;
    if (wrap == MLT_TEX_WRAP_REPEAT) {
        x = ((x % w) + w) % w;
        y = ((y % h) + h) % h;
    } else if (wrap == MLT_TEX_WRAP_CLAMP) {
        x = std::clamp(x, 0L, w - 1);
        y = std::clamp(y, 0L, h - 1);
    } else if (x < 0 || y < 0 || x >= w || y >= h) {
        return {0, 0, 0};
    }
    const float* p = &t.texels[4 * (y * w + x)];
    return {p[0], p[1], p[2]};
}

// pbrt-v4's imagemap at uv: s, t from the mapping, t flipped, bilinear between texel centres.
std::array<double, 3> ref_image(const TextureBuffers& t, const TexNode& n, double u, double v) {
    double s = n.mapping[0] * u + n.mapping[2], tt = 1 - (n.mapping[1] * v + n.mapping[3]);
    double x = s * t.images[0].width - 0.5, y = tt * t.images[0].height - 0.5;
    long xi = (long)std::floor(x), yi = (long)std::floor(y);
    double dx = x - xi, dy = y - yi;
    std::array<double, 3> out{};
    for (int c = 0; c < 3; ++c) {
        double val = (1 - dx) * (1 - dy) * ref_texel(t, xi, yi, n.wrap)[c] +
                     dx * (1 - dy) * ref_texel(t, xi + 1, yi, n.wrap)[c] +
                     (1 - dx) * dy * ref_texel(t, xi, yi + 1, n.wrap)[c] +
                     dx * dy * ref_texel(t, xi + 1, yi + 1, n.wrap)[c];
        val *= n.value[0];
        if (n.invert) val = 1 - val;
        out[c] = std::max(val, 0.0);
    }
    return out;
}

// Evaluates node `root` at every uv pair on the default device (introspect.cl, texture_probe).
std::vector<float> device_eval(const TextureBuffers& t, uint root, const std::vector<float>& uv) {
    Device& device = test::test_device();
    auto buffer = [&](const void* data, size_t bytes) {
        return cl::Buffer(device.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, bytes,
                          const_cast<void*>(data));
    };
    const uint n = uint(uv.size() / 2);
    cl::Buffer texels = buffer(t.texels.data(), t.texels.size() * sizeof(float));
    cl::Buffer images = buffer(t.images.data(), t.images.size() * sizeof(TexImage));
    cl::Buffer nodes = buffer(t.nodes.data(), t.nodes.size() * sizeof(TexNode));
    cl::Buffer uvs = buffer(uv.data(), uv.size() * sizeof(float));
    cl::Buffer out(device.context(), CL_MEM_WRITE_ONLY, size_t(4) * n * sizeof(float));
    cl::Kernel k(test::test_program(), "texture_probe");
    KernelArgs(k)
        .buffer<float>(texels)
        .buffer<TexImage>(images)
        .buffer<TexNode>(nodes)
        .value<uint32_t>(root)
        .value<uint32_t>(n)
        .buffer<float>(uvs)
        .buffer<float>(out)
        .done();
    run_kernel_1d(device, k, n);
    std::vector<float> result(size_t(4) * n);
    device.queue().enqueueReadBuffer(out, CL_TRUE, 0, result.size() * sizeof(float), result.data());
    return result;
}

// Writes an 8-bit RGB PNG.
void write_png(const std::string& path, int w, int h, const std::vector<uint8_t>& rgb) {
    REQUIRE(stbi_write_png(path.c_str(), w, h, 3, rgb.data(), 3 * w) != 0);
}

// The merged tables of a loaded scene and node index of its (first) material's reflectance.
TextureBuffers tables_of(const SceneDesc& s, std::vector<Material>& mats) {
    mats = s.materials;
    std::vector<Material> t = mats;
    return merge_textures(s, nullptr, mats, t);
}

float3 eval_named(const SceneDesc& s, const std::string& tex, float2 uv) {
    // A throwaway material that uses the texture makes merge_textures carry its tree.
    SceneDesc copy = s;
    Material m{};
    m.type = MLT_MAT_DIFFUSE;
    m.tex_reflectance = copy.textures.spectrum_nodes.at(tex) + 1;
    copy.materials = {m};
    std::vector<Material> mats;
    TextureBuffers t = tables_of(copy, mats);
    TextureView tv = view_of(t);
    return texture_eval(&tv, mats[0].tex_reflectance - 1, uv);
}

} // namespace

TEST_CASE("texture lookup: device equals host, and the host equals a bilinear reference",
          "[textures][kernels]") {
    std::mt19937 rng(7);
    TextureBuffers t = random_table(rng);
    std::uniform_real_distribution<float> u(-2.0f, 3.0f);
    std::vector<float> uv(2 * 2000);
    for (float& x : uv)
        x = u(rng);
    TextureView tv = view_of(t);
    for (uint root = 0; root < t.nodes.size(); ++root) {
        INFO("node " << root);
        std::vector<float> dev = device_eval(t, root, uv);
        int mismatches = 0;
        for (size_t i = 0; i < uv.size() / 2; ++i) {
            float3 host = texture_eval(&tv, root, make_float2(uv[2 * i], uv[2 * i + 1]));
            const float h[3] = {host.x, host.y, host.z};
            for (int c = 0; c < 3; ++c)
                if (!(std::fabs(dev[4 * i + c] - h[c]) <= 1e-5f * std::max(1.0f, std::fabs(h[c]))))
                    ++mismatches;
            if (root < 4) { // image nodes: against the independent reference
                std::array<double, 3> ref = ref_image(t, t.nodes[root], uv[2 * i], uv[2 * i + 1]);
                for (int c = 0; c < 3; ++c)
                    REQUIRE(h[c] == Approx(ref[c]).margin(2e-5));
            }
        }
        CHECK(mismatches == 0);
    }
    // At a texel centre the bilinear lookup is that texel: (x + 0.5) / w, flipped in v.
    TexNode plain = zero_node(MLT_TEX_IMAGE);
    plain.value[0] = 1; // scale
    t.nodes.push_back(plain);
    tv = view_of(t);
    float3 c = texture_eval(&tv, uint(t.nodes.size() - 1),
                            make_float2(3.5f / 5.0f, 1.0f - 0.5f / 3.0f)); // texel (3, 0)
    CHECK(c.x == Approx(t.texels[4 * 3]));
    CHECK(c.z == Approx(t.texels[4 * 3 + 2]));
}

TEST_CASE("imagemap: 8-bit images are decoded by their encoding (sRGB default, linear, gamma)",
          "[textures][parser]") {
    TempDir dir;
    write_png(dir.file("t.png"), 2, 1, {0, 10, 128, 255, 200, 60});
    auto load = [&](const std::string& extra, const char* type = "spectrum") {
        return load_text(
            world(fmt::format(R"(Texture "t" "{}" "imagemap" "string filename" "t.png" {}
)",
                              type, extra)),
            false, dir.path().string());
    };
    auto srgb = [](double v) {
        v /= 255;
        return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
    };
    const double codes[6] = {0, 10, 128, 255, 200, 60};
    SECTION("sRGB (default)") {
        SceneDesc s = load("");
        const std::vector<float>& rgb = s.textures.images.at(0)->rgb;
        REQUIRE(rgb.size() == 6);
        for (int i = 0; i < 6; ++i)
            CHECK(rgb[i] == Approx(srgb(codes[i])).margin(1e-6));
        CHECK(rgb[1] == Approx(0.0030352698)); // 10 / 255 lies on the linear segment
        CHECK(rgb[2] == Approx(0.2158605));    // 128: (0.557 / 1.055)^2.4
    }
    SECTION("linear and gamma") {
        SceneDesc lin = load(R"("string encoding" "linear")");
        SceneDesc gam = load(R"("string encoding" "gamma 2.2")");
        for (int i = 0; i < 6; ++i) {
            CHECK(lin.textures.images.at(0)->rgb[i] == Approx(codes[i] / 255).margin(1e-7));
            CHECK(gam.textures.images.at(0)->rgb[i] ==
                  Approx(std::pow(codes[i] / 255, 2.2)).margin(1e-6));
        }
    }
    SECTION("a float texture holds the channel mean") {
        SceneDesc s = load("", "float");
        const std::vector<float>& rgb = s.textures.images.at(0)->rgb;
        double mean = (srgb(0) + srgb(10) + srgb(128)) / 3;
        CHECK(rgb[0] == Approx(mean));
        CHECK(rgb[1] == Approx(mean));
    }
}

TEST_CASE("imagemap: 1-channel PNG and EXR and PFM images are grey textures", "[textures][parser]") {
    // Issue 13: 1-channel EXR textures were refused with "layer '' lacks channel R".
    TempDir dir;
    const uint8_t grey_codes[2] = {0, 255};
    REQUIRE(stbi_write_png(dir.file("g.png").c_str(), 2, 1, 1, grey_codes, 2) != 0);
    Image y;
    y.width = 2, y.height = 1;
    y.layers.push_back({"", {0.25f, 0.25f, 0.25f, 4.0f, 4.0f, 4.0f}});
    write_exr(dir.file("rgb.exr"), y);
    {
        // The same pixels as a Y-only EXR: its one channel written through OpenEXR's RGBA API.
        Imf::RgbaOutputFile out(dir.file("y.exr").c_str(), 2, 1, Imf::WRITE_Y);
        Imf::Rgba px[2] = {Imf::Rgba(0.25f, 0.25f, 0.25f), Imf::Rgba(4.0f, 4.0f, 4.0f)};
        out.setFrameBuffer(px, 1, 2);
        out.writePixels(1);
    }
    std::string pfm = "Pf\n2 1\n-1\n";
    for (float v : {0.25f, 4.0f})
        pfm.append(reinterpret_cast<const char*>(&v), 4);
    std::ofstream(dir.file("g.pfm"), std::ios::binary) << pfm;
    for (const char* file : {"g.png", "y.exr", "g.pfm", "rgb.exr"}) {
        INFO(file);
        SceneDesc s = load_text(
            world(fmt::format(R"(Texture "t" "spectrum" "imagemap" "string filename" "{}"
)",
                              file)),
            false, dir.path().string());
        const std::vector<float>& rgb = s.textures.images.at(0)->rgb;
        REQUIRE(rgb.size() == 6);
        const bool png = std::string(file) == "g.png";
        for (int c = 0; c < 3; ++c) {
            CHECK(rgb[c] == Approx(png ? 0.0f : 0.25f));
            CHECK(rgb[3 + c] == Approx(png ? 1.0f : 4.0f));
        }
    }
}

TEST_CASE("checkerboard, scale and mix compose as pbrt-v4's", "[textures][parser]") {
    TempDir dir;
    // One column, two rows: top (v near 1) red-ish, bottom (v near 0) blue-ish, linear encoding.
    write_png(dir.file("col.png"), 1, 2, {255, 0, 0, 0, 0, 255});
    SceneDesc s = load_text(world(R"(
Texture "c" "spectrum" "checkerboard" "float uscale" 2 "float vscale" 2
        "rgb tex1" [ 0.1 0.2 0.3 ] "rgb tex2" [ 0.7 0.8 0.9 ]
Texture "img" "spectrum" "imagemap" "string filename" "col.png" "string encoding" "linear"
        "string wrap" "clamp"
Texture "half" "float" "constant" "float value" 0.5
Texture "s" "spectrum" "scale" "texture tex" "c" "texture scale" "half"
Texture "sc" "spectrum" "scale" "rgb tex" [ 0.2 0.4 0.6 ] "float scale" 0.5
Texture "m" "spectrum" "mix" "texture tex1" "c" "texture tex2" "img" "float amount" 0.25
Texture "inv" "spectrum" "imagemap" "string filename" "col.png" "string encoding" "linear"
        "bool invert" true "float scale" 0.5 "string wrap" "clamp"
)"),
                            false, dir.path().string());
    auto near = [](float3 a, float x, float y, float z) {
        CHECK(a.x == Approx(x).margin(1e-6));
        CHECK(a.y == Approx(y).margin(1e-6));
        CHECK(a.z == Approx(z).margin(1e-6));
    };
    // Checkerboard: s = 2u, t = 2v; floor(s) + floor(t) even -> tex1.
    near(eval_named(s, "c", make_float2(0.25f, 0.25f)), 0.1f, 0.2f, 0.3f);
    near(eval_named(s, "c", make_float2(0.75f, 0.25f)), 0.7f, 0.8f, 0.9f);
    near(eval_named(s, "c", make_float2(0.75f, 0.75f)), 0.1f, 0.2f, 0.3f);
    near(eval_named(s, "c", make_float2(-0.25f, 0.25f)), 0.7f, 0.8f, 0.9f); // floor(-0.5) = -1
    // Scale by a float texture.
    near(eval_named(s, "s", make_float2(0.75f, 0.25f)), 0.35f, 0.4f, 0.45f);
    // A scale of constants folds into a constant that every parameter accepts.
    REQUIRE(s.textures.spectra.count("sc"));
    CHECK(s.textures.spectra.at("sc").y == Approx(0.2f));
    // Mix: 0.75 checker + 0.25 image; image at v = 0.9 (top row, clamp) is red.
    near(eval_named(s, "m", make_float2(0.25f, 0.9f)), 0.75f * 0.7f + 0.25f, 0.75f * 0.8f,
         0.75f * 0.9f);
    // Invert after the scale: 1 - 0.5 * texel.
    near(eval_named(s, "inv", make_float2(0.5f, 0.1f)), 1.0f, 1.0f, 0.5f);
    // Material parameters: a varying texture goes to tex_*, a constant one is baked in.
    SceneDesc m = load_text(world(R"(
Texture "c" "spectrum" "checkerboard"
Texture "r" "float" "checkerboard" "float tex1" 0.04 "float tex2" 0.25
Texture "k" "spectrum" "constant" "rgb value" [ 0.3 0.3 0.3 ]
MakeNamedMaterial "a" "string type" "diffuse" "texture reflectance" "c"
MakeNamedMaterial "b" "string type" "conductor" "texture roughness" "r"
MakeNamedMaterial "c" "string type" "coateddiffuse" "texture reflectance" "k"
      "texture uroughness" "r" "float vroughness" 0.1 "bool remaproughness" false
)"));
    const Material& a = m.materials[m.named_materials.at("a")];
    const Material& b = m.materials[m.named_materials.at("b")];
    const Material& c = m.materials[m.named_materials.at("c")];
    CHECK(a.tex_reflectance == m.textures.spectrum_nodes.at("c") + 1);
    CHECK(b.tex_alpha_x == m.textures.float_nodes.at("r") + 1);
    CHECK(b.tex_alpha_y == b.tex_alpha_x);
    CHECK(b.tex_flags == MLT_MAT_TEX_REMAP_ROUGHNESS);
    CHECK(c.tex_reflectance == 0);
    CHECK(c.reflectance[0] == Approx(0.3f));
    CHECK(c.tex_alpha_x != 0);
    CHECK(c.tex_alpha_y == 0);
    CHECK(c.tex_flags == 0);
    // Resolved at a hit: alpha = sqrt(roughness) with remapping, the raw value without.
    std::vector<Material> mats;
    TextureBuffers t = tables_of(m, mats);
    TextureView tv = view_of(t);
    Material hit = mats[m.named_materials.at("b")];
    material_apply_textures(&hit, &tv, make_float2(0.25f, 0.25f)); // floor sum 0: tex1
    CHECK(hit.alpha_x == Approx(0.2f));
    CHECK(hit.alpha_y == Approx(0.2f));
    Material hc = mats[m.named_materials.at("c")];
    material_apply_textures(&hc, &tv, make_float2(1.5f, 0.25f)); // tex2
    CHECK(hc.alpha_x == Approx(0.25f));
    CHECK(hc.alpha_y == Approx(0.1f));
}

TEST_CASE("every texture class parses; errors name file:line and what was expected",
          "[textures][parser]") {
    TempDir dir;
    write_png(dir.file("a.png"), 1, 1, {10, 20, 30});
    auto parse = [&](const std::string& body) {
        return load_text(world(body), false, dir.path().string());
    };
    auto fails = [&](const std::string& body, const std::string& what) {
        INFO(body);
        CHECK_THROWS_WITH(parse(body), Catch::Contains(what));
    };
    SceneDesc s = parse(R"(Texture "k" "float" "constant" "float value" 0.3
Texture "i" "spectrum" "imagemap" "string filename" "a.png" "string wrap" "black"
    "float uscale" 2 "float vscale" 3 "float udelta" 0.1 "float vdelta" 0.2 "string filter" "bilinear"
Texture "c" "float" "checkerboard" "texture tex1" "k" "float tex2" 0.9 "integer dimension" 2
Texture "s" "spectrum" "scale" "texture tex" "i" "float scale" 2
Texture "m" "float" "mix" "texture tex1" "c" "float tex2" 1 "texture amount" "c"
)");
    const TextureTable& t = s.textures;
    CHECK(t.nodes[t.float_nodes.at("k")].type == MLT_TEX_CONSTANT);
    const TexNode& img = t.nodes[t.spectrum_nodes.at("i")];
    CHECK(img.type == MLT_TEX_IMAGE);
    CHECK(img.wrap == MLT_TEX_WRAP_BLACK);
    CHECK(img.mapping[0] == 2);
    CHECK(img.mapping[3] == Approx(0.2f));
    CHECK(t.nodes[t.float_nodes.at("c")].type == MLT_TEX_CHECKER);
    CHECK(t.nodes[t.spectrum_nodes.at("s")].type == MLT_TEX_SCALE);
    CHECK(t.nodes[t.float_nodes.at("m")].type == MLT_TEX_MIX);

    fails(R"(Texture "i" "spectrum" "imagemap" "string filename" "missing.png")",
          "test.pbrt:2:"); // world() puts WorldBegin on line 1
    fails(R"(Texture "i" "spectrum" "imagemap" "string filename" "missing.png")",
          "missing.png' does not exist");
    fails(R"(Texture "i" "spectrum" "imagemap")", "needs the parameter \"string filename\"");
    fails(R"(Texture "i" "spectrum" "imagemap" "string filename" "a.png" "string wrap" "mirror")",
          "expected \"repeat\", \"clamp\" or \"black\"");
    fails(R"(Texture "i" "spectrum" "imagemap" "string filename" "a.png" "string encoding" "x")",
          "is not an encoding");
    fails(
        R"(Texture "i" "spectrum" "imagemap" "string filename" "a.png" "string mapping" "spherical")",
        "only the \"uv\" mapping");
    fails(R"(Texture "c" "float" "checkerboard" "integer dimension" 3)", "only 2D");
    fails(R"(Texture "f" "float" "fbm")", "texture class \"fbm\" is not supported (supported: "
                                          "constant, imagemap, checkerboard, scale, mix)");
    // A texture name that does not exist: the error lists the names that do.
    fails(R"(Texture "a" "spectrum" "checkerboard"
Texture "b" "spectrum" "checkerboard"
Texture "s" "spectrum" "scale" "texture tex" "nope")",
          "test.pbrt:4:");
    fails(R"(Texture "a" "spectrum" "checkerboard"
Texture "b" "spectrum" "checkerboard"
Texture "s" "spectrum" "scale" "texture tex" "nope")",
          "the spectrum textures are: \"a\", \"b\"");
    fails(R"(Texture "a" "spectrum" "checkerboard"
MakeNamedMaterial "m" "string type" "diffuse" "texture reflectance" "nope")",
          "the spectrum textures are: \"a\"");
    fails(R"(Texture "r" "float" "checkerboard"
MakeNamedMaterial "m" "string type" "diffuse" "texture reflectance" "r")",
          "(it is a float texture)");
    // A varying texture where mltedit takes only values.
    fails(R"(Texture "a" "spectrum" "checkerboard"
MakeNamedMaterial "m" "string type" "conductor" "texture eta" "a")",
          "test.pbrt:3:");
    fails(R"(Texture "a" "spectrum" "checkerboard"
MakeNamedMaterial "m" "string type" "conductor" "texture eta" "a")",
          "varies over the surface");
}

TEST_CASE("uv: triangles without uv get pbrt-v4's default, spheres pbrt's (phi, theta) uv",
          "[textures][kernels]") {
    Vertex v[3] = {};
    const float p[3][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
    for (int i = 0; i < 3; ++i)
        for (int c = 0; c < 3; ++c)
            v[i].p[c] = p[i][c];
    v[0].uv[0] = 0.5f, v[1].uv[0] = 0.5f, v[2].uv[0] = 0.5f;
    Primitive prim{};
    prim.kind = MLT_PRIM_TRIANGLE;
    prim.v0 = 0, prim.v1 = 1, prim.v2 = 2;
    Hit hit{};
    hit.b1 = 0.25f, hit.b2 = 0.5f;
    SurfacePoint none = surface_at_triangle(&prim, v, hit);
    CHECK(none.uv.x == Approx(0.75f)); // b1 (1,0) + b2 (1,1)
    CHECK(none.uv.y == Approx(0.5f));
    prim.flags = MLT_PRIM_HAS_UV;
    SurfacePoint given = surface_at_triangle(&prim, v, hit);
    CHECK(given.uv.x == Approx(0.5f));
    CHECK(given.uv.y == Approx(0.0f));
    // A unit sphere hit on +y: phi = pi / 2 -> u = 1/4; on the equator theta = pi / 2 -> v = 1/2.
    Sphere sph{{0, 0, 0}, 1};
    Primitive sp{};
    sp.kind = MLT_PRIM_SPHERE;
    Ray r;
    r.o = make_float3(0, 5, 0);
    r.d = make_float3(0, -1, 0);
    r.tmax = MLT_INF;
    Hit sh{};
    sh.t = 4;
    SurfacePoint s = surface_at_sphere(&sp, &sph, r, sh);
    CHECK(s.uv.x == Approx(0.25f));
    CHECK(s.uv.y == Approx(0.5f));
}
