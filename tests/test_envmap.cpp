// test_envmap.cpp: environment maps - the equal-area mapping, loading EXR and PNG maps, and the
// luminance-proportional sampling of kernels/shared/light/envmap_sampling.h: its pdf integrates to
// one over the sphere, its samples follow the pdf (chi-square), and sampling and lookup agree.
#include "host/upload/envmap_distribution.h"
#include "kernels/shared/light/envmap_sampling.h"
#include "kernels/shared/core/vecmath.h"
#include "meshio/envmap_image.h"
#include "meshio/image_io.h"
#include "tests/support/scene_text.h"
#include "tests/support/sphere_chi2.h"

#include <cmath>
#include <random>

using namespace mltedit;
using mltedit_test::load_text;
using mltedit_test::TempDir;

namespace {

// A map with smooth variation, a dark band and one hot pixel, so that the distribution is far
// from uniform.
EnvironmentMap test_map(EnvironmentMap::Mapping mapping, int w, int h) {
    EnvironmentMap map;
    map.mapping = mapping;
    map.width = w, map.height = h;
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            float base = y == h / 2 ? 0.0f : 0.2f + u(rng);
            float hot = (x == w / 3 && y == h / 4) ? 40.0f : 0.0f;
            map.rgb.push_back(base + hot);
            map.rgb.push_back(0.5f * base + hot);
            map.rgb.push_back(u(rng) * base);
        }
    }
    return map;
}

// A rotation: 30 degrees about (1, 1, 0) / sqrt 2, rows.
Transform test_rotation() {
    const double a = 30 * M_PI / 180, c = std::cos(a), s = std::sin(a), k = 1 / std::sqrt(2.0);
    const double x = k, y = k, z = 0;
    double r[3][3] = {{c + x * x * (1 - c), x * y * (1 - c) - z * s, x * z * (1 - c) + y * s},
                      {y * x * (1 - c) + z * s, c + y * y * (1 - c), y * z * (1 - c) - x * s},
                      {z * x * (1 - c) - y * s, z * y * (1 - c) + x * s, c + z * z * (1 - c)}};
    Transform t;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            t.m[i][j] = float(r[i][j]);
    return t;
}

} // namespace

TEST_CASE("equal-area mapping: square -> sphere -> square round trip, unit directions",
          "[envmap]") {
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (int i = 0; i < 100000; ++i) {
        float2 p = make_float2(u(rng), u(rng));
        float3 d = equal_area_square_to_sphere(p);
        CHECK(std::fabs(length(d) - 1.0f) < 1e-5f);
        float2 q = equal_area_sphere_to_square(d);
        if (std::fabs(q.x - p.x) > 2e-5f || std::fabs(q.y - p.y) > 2e-5f) {
            FAIL_CHECK("(" << p.x << ", " << p.y << ") -> (" << q.x << ", " << q.y << ")");
            break;
        }
    }
    // pbrt-v4's layout: the centre is +z, the corners -z, the edge midpoints the equator.
    CHECK(equal_area_square_to_sphere(make_float2(0.5f, 0.5f)).z == Approx(1));
    CHECK(equal_area_square_to_sphere(make_float2(0.0f, 0.0f)).z == Approx(-1));
    CHECK(equal_area_square_to_sphere(make_float2(1.0f, 0.5f)).x == Approx(1));
    CHECK(equal_area_square_to_sphere(make_float2(0.5f, 1.0f)).y == Approx(1));
}

TEST_CASE("environment map sampling: pdf integrates to 1, chi-square, sample/lookup agree",
          "[envmap][chi2]") {
    for (auto mapping : {EnvironmentMap::EqualArea, EnvironmentMap::LatLong}) {
        const bool equal_area = mapping == EnvironmentMap::EqualArea;
        INFO((equal_area ? "equal-area 8x8" : "lat-long 16x8"));
        EnvironmentMap map = test_map(mapping, equal_area ? 8 : 16, 8);
        std::vector<float> buf = build_envmap_buffer(map, test_rotation());
        const float* m = buf.data();

        std::mt19937 rng(42);
        std::uniform_real_distribution<float> u(0.0f, 1.0f);
        long mismatches = 0, samples = 0;
        auto sampler = [&](float3* w) {
            float3 rgb;
            float pdf;
            if (!envmap_sample(m, make_float2(u(rng), u(rng)), w, &rgb, &pdf)) return false;
            // The lookup of the sampled direction gives the same pixel, away from pixel edges
            // where the round trip through the mapping may cross to the neighbour.
            float pdf_lookup;
            float3 rgb_lookup = envmap_lookup(m, *w, &pdf_lookup);
            ++samples;
            if (std::fabs(pdf_lookup - pdf) > 1e-4f * pdf ||
                std::fabs(rgb_lookup.x - rgb.x) > 1e-6f * (1 + rgb.x))
                ++mismatches;
            return true;
        };
        auto pdf = [&](float3 w) {
            float p;
            envmap_lookup(m, w, &p);
            return double(p);
        };
        stats::SphereGrid grid;
        grid.theta_res = 24;
        grid.phi_res = 48;
        const long n = 400000;
        stats::SphereChi2 r = stats::sphere_chi2_test(grid, sampler, pdf, n);
        INFO("chi2 " << r.chi2.statistic << " dof " << r.chi2.dof << " p " << r.chi2.p_value);
        CHECK(r.chi2.p_value > 1e-3);
        CHECK(r.success_fraction == 1.0); // no poles hit at this resolution of u
        // Simpson's rule refined per cell; the pdf jumps at pixel edges, which limits it to
        // about 1e-4 here.
        CHECK(std::fabs(r.pdf_integral - 1.0) < 1e-3);
        CHECK(mismatches < samples / 1000);

        // The test has power: the same samples against the uniform density fail it.
        stats::SphereChi2 wrong = stats::sphere_chi2_test(
            grid, sampler, [](float3) { return 1.0 / (4 * M_PI); }, n);
        CHECK(wrong.chi2.p_value < 1e-6);

        // The solid-angle pdf is proportional to luminance (lat-long: up to sin(theta) at the
        // row centre against sin(theta) at the point): equal-area exactly, per pixel.
        if (equal_area) {
            double ratio = -1;
            for (int i = 0; i < 1000; ++i) {
                float3 w = make_float3(0, 0, 0), rgb = make_float3(0, 0, 0);
                float p = 0;
                REQUIRE(envmap_sample(m, make_float2(u(rng), u(rng)), &w, &rgb, &p));
                double k = p / luminance(rgb);
                if (ratio < 0) ratio = k;
                CHECK(k == Approx(ratio).epsilon(1e-4));
            }
        }
    }
}

TEST_CASE("environment maps load from EXR and PNG; square is equal-area, else lat-long",
          "[envmap][parser]") {
    TempDir dir;
    Image exr;
    exr.width = 4, exr.height = 4;
    exr.layers.push_back(ImageLayer{"", std::vector<float>(48, 0.25f)});
    exr.layers[0].rgb[3 * 5 + 1] = 2.0f;
    write_exr(dir.file("sky.exr"), exr);
    std::vector<float> png_rgb(8 * 4 * 3);
    for (size_t i = 0; i < png_rgb.size(); ++i)
        png_rgb[i] = float(i % 7) / 6.0f;
    write_png_srgb(dir.file("sky.png"), png_rgb, 8, 4);
    dir.write("sky.txt", "not an image");

    SceneDesc s =
        load_text("WorldBegin\n"
                  "AttributeBegin\nRotate -90 1 0 0\n"
                  "LightSource \"infinite\" \"string filename\" \"sky.exr\" \"float scale\" 3\n"
                  "AttributeEnd\n",
                  false, dir.path().string());
    REQUIRE(s.lights.size() == 1);
    const LightDesc& l = s.lights[0];
    REQUIRE(l.map);
    CHECK(l.map->mapping == EnvironmentMap::EqualArea);
    CHECK(l.map->width == 4);
    CHECK(l.map->rgb[3 * 5 + 1] == 2.0f);
    CHECK(l.L.x == 3);
    // Rotate -90 about x: light +z is world +y.
    CHECK(l.light_to_world.m[1][2] == Approx(1));
    CHECK(s.warnings.empty());

    SceneDesc p = load_text("WorldBegin\nLightSource \"infinite\" \"string filename\" "
                            "\"sky.png\"\n",
                            false, dir.path().string());
    REQUIRE(p.lights[0].map);
    const EnvironmentMap& pm = *p.lights[0].map;
    CHECK(pm.mapping == EnvironmentMap::LatLong);
    REQUIRE(pm.rgb.size() == png_rgb.size());
    for (size_t i = 0; i < png_rgb.size(); ++i) {
        // 8-bit sRGB codes decode to linear (IEC 61966-2-1).
        float v = srgb_encode_8bit(png_rgb[i]) / 255.0f;
        float linear = v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
        CHECK(pm.rgb[i] == Approx(linear).epsilon(1e-6));
    }
    REQUIRE(p.warnings.size() == 1);
    CHECK(p.warnings[0].find("test.pbrt:2:24: warning: the environment map") == 0);
    CHECK(p.warnings[0].find("is 8x4, not square: read as a latitude-longitude map") !=
          std::string::npos);

    // illuminance: a constant map of luminance Y gives an upward point pi Y.
    SceneDesc e = load_text("WorldBegin\nLightSource \"infinite\" \"string filename\" "
                            "\"sky.exr\" \"float illuminance\" 10\n"
                            "LightSource \"infinite\" \"rgb L\" [ 1 1 1 ] \"float illuminance\" "
                            "10\n",
                            false, dir.path().string());
    CHECK(e.lights[1].L.x == Approx(10 / M_PI).epsilon(1e-6));

    CHECK_THROWS_WITH(load_text("WorldBegin\nLightSource \"infinite\" \"string filename\" "
                                "\"sky.txt\"\n",
                                false, dir.path().string()),
                      Catch::Contains("test.pbrt:2:24: error: the environment map") &&
                          Catch::Contains("has the extension '.txt' (supported: .exr, .pfm, "
                                          ".png, .hdr)"));
    // PFM maps (13 folders of the public pbrt-v4 collection): little-endian RGB, rows bottom-up,
    // read like the EXR (issue 13).
    {
        std::string pfm = "PF\n4 4\n-1\n";
        for (int y = 3; y >= 0; --y) // the file's first row is the image's bottom row
            for (int x = 0; x < 4; ++x)
                for (int c = 0; c < 3; ++c) {
                    const float v = exr.layers[0].rgb[3 * (4 * y + x) + c];
                    pfm.append(reinterpret_cast<const char*>(&v), 4); // x86: little-endian
                }
        dir.write("sky.pfm", pfm);
        SceneDesc f = load_text("WorldBegin\nLightSource \"infinite\" \"string filename\" "
                                "\"sky.pfm\"\n",
                                false, dir.path().string());
        REQUIRE(f.lights[0].map);
        CHECK(f.lights[0].map->rgb == exr.layers[0].rgb);
        CHECK(f.lights[0].map->mapping == EnvironmentMap::EqualArea);
    }
    CHECK_THROWS_WITH(load_text("WorldBegin\nScale 1 2 1\nLightSource \"infinite\" \"string "
                                "filename\" \"sky.exr\"\n",
                                false, dir.path().string()),
                      Catch::Contains("test.pbrt:3:1: error: LightSource \"infinite\" with an "
                                      "environment map under a non-uniform scale"));
}
