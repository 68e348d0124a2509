// The path tracer's lane kernels (kernels/shared/integrator/path_lanes.h: eight samples of a
// pixel shaded together in float8 lanes) against render_pt, the one-path-per-work-item kernel
// whose estimator the z-tests elsewhere check against references: which scenes take the lanes,
// that from the same primary samples they trace the same paths, and that with independent seeds
// the two images agree block by block.
#include "host/render/path_tracer.h"
#include "host/upload/lane_support.h"
#include "meshio/edit.h"
#include "tests/support/block_test.h"
#include "tests/support/render_harness.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <string>

using namespace mltedit;

namespace {

const std::string kEdits = MLTEDIT_SOURCE_DIR "/scenes/cornell-box/edits/";

SceneDesc box_with(const std::string& edit) {
    SceneDesc box = test::cornell_box();
    return edit.empty() ? box : apply_edit(box, kEdits + edit);
}

RenderedImage render(const SceneDesc& scene, int spp, uint32_t seed, bool lanes, bool rr,
                     const SceneOverrides& ov) {
    DeviceScene ds = upload_scene(test::test_device(), prepare_scene(scene, nullptr, ov));
    PathTraceOptions opt;
    opt.spp = spp;
    opt.seed = seed;
    opt.quiet = true;
    opt.russian_roulette = rr;
    opt.lanes = lanes ? LaneMode::On : LaneMode::Off;
    return render_path_traced(test::test_device(), test::test_program(), ds, opt);
}

SceneOverrides box_size(int w, int h, int depth) {
    SceneOverrides ov;
    ov.width = w;
    ov.height = h;
    ov.max_depth = depth;
    return ov;
}

} // namespace

TEST_CASE("lane support: which kernel each Cornell box edit and a few shapes and lights take",
          "[lanes]") {
    struct Expect {
        const char* edit;
        const char* kernel;
    };
    for (const Expect& e :
         {Expect{"", "render_pt_lanes"}, Expect{"leftwall-blue.pbrt", "render_pt_lanes"},
          Expect{"tallbox-gold.pbrt", "render_pt_lanes_conductor"},
          Expect{"floor-rough-copper.pbrt", "render_pt_lanes_conductor"},
          Expect{"shortbox-glass.pbrt", "render_pt_lanes_mixed"},      // a dielectric
          Expect{"floor-mirror.pbrt", "render_pt_lanes_mixed"},        // a smooth conductor
          Expect{"backwall-checker.pbrt", "render_pt_lanes_mixed"}}) { // a texture
        INFO(e.edit);
        HostScene host = prepare_scene(box_with(e.edit), nullptr, box_size(16, 16, 3));
        LaneSupport s = lane_support(host);
        CHECK(std::string(s.kernel()) == e.kernel);
        CHECK(s.supported);
        CHECK(s.fallback == (std::string(e.kernel) == "render_pt_lanes_mixed"));
        CHECK(upload_scene(test::test_device(), host).lane_kernel == e.kernel);
    }
    // A sphere takes the fallback; an infinite light or a point light the kernel that samples
    // any light.
    struct Extra {
        const char* text;
        const char* kernel;
    };
    for (const Extra& x :
         {Extra{"AttributeBegin Material \"diffuse\" Shape \"sphere\" \"float radius\" [0.1] "
                "AttributeEnd",
                "render_pt_lanes_mixed"},
          Extra{"LightSource \"infinite\" \"rgb L\" [0.1 0.1 0.1]", "render_pt_lanes_any"},
          Extra{"LightSource \"point\" \"rgb I\" [1 1 1] \"point3 from\" [0 1 0]",
                "render_pt_lanes_any"}}) {
        INFO(x.text);
        const std::string text =
            "LookAt 0 1 3  0 1 0  0 1 0\nCamera \"perspective\" \"float fov\" [40]\n"
            "Film \"rgb\" \"integer xresolution\" [8] \"integer yresolution\" [8]\n"
            "WorldBegin\n"
            "AttributeBegin AreaLightSource \"diffuse\" \"rgb L\" [4 4 4]\n"
            "Shape \"trianglemesh\" \"point3 P\" [-0.5 1.9 -0.5 0.5 1.9 -0.5 0 1.9 0.5] "
            "\"integer indices\" [0 1 2] AttributeEnd\n"
            "Material \"diffuse\"\nShape \"trianglemesh\" \"point3 P\" [-1 0 -1 1 0 -1 0 0 1] "
            "\"integer indices\" [0 1 2]\n" +
            std::string(x.text) + "\n";
        HostScene host = prepare_scene(load_scene_from_string(text, "<lanes>", MLTEDIT_SOURCE_DIR),
                                       nullptr, SceneOverrides{});
        LaneSupport s = lane_support(host);
        CHECK(std::string(s.kernel()) == x.kernel);
    }
}

TEST_CASE("lanes: from the same primary samples they trace render_pt's paths", "[lanes]") {
    // Same seed, so sample s of pixel p reads the same hash stream in both kernels; without
    // roulette the lanes compute the same vertices in another order, so the images differ only
    // where rounding sends a path another way. Independent renders would differ by about
    // sqrt(2) times the noise; the lanes measured about 0.1 of it on the Cornell box (it fails
    // if a lane samples a different direction, light point or lobe).
    struct Case {
        const char* edit;
        const char* kernel;
    };
    for (const Case& c :
         {Case{"", "render_pt_lanes"}, Case{"tallbox-gold.pbrt", "render_pt_lanes_conductor"},
          Case{"shortbox-glass.pbrt", "render_pt_lanes_mixed"},
          Case{"backwall-checker.pbrt", "render_pt_lanes_mixed"}}) {
        const char* edit = c.edit;
        INFO(edit);
        const SceneDesc scene = box_with(edit);
        const SceneOverrides ov = box_size(48, 48, 5);
        RenderedImage a = render(scene, 32, 11, true, false, ov);
        RenderedImage b = render(scene, 32, 11, false, false, ov);
        CHECK(a.kernel == c.kernel);
        CHECK(b.kernel == "render_pt");
        double d2 = 0, var = 0;
        for (size_t i = 0; i < a.mean.size(); ++i) {
            d2 += (double)(a.mean[i] - b.mean[i]) * (a.mean[i] - b.mean[i]);
            var += b.variance[i];
        }
        const double rms_diff = std::sqrt(d2 / a.mean.size());
        const double noise = std::sqrt(var / a.mean.size());
        INFO("rms difference " << rms_diff << ", noise " << noise);
        CHECK(noise > 0);
        CHECK(rms_diff < 0.25 * noise);
        CHECK(a.nonfinite_samples == 0);
        // Shadow rays: the lanes cast one per light sample that passed its checks, render_pt
        // one per sampled light, so the counts agree within a few per cent, not exactly.
        CHECK(std::fabs((double)a.rays / (double)b.rays - 1.0) < 0.1);
    }
}

TEST_CASE("lanes: independent seeds agree with render_pt block by block, with and without "
          "roulette",
          "[lanes]") {
    for (const char* edit : {"", "tallbox-gold.pbrt", "shortbox-glass.pbrt", "floor-mirror.pbrt"}) {
        for (bool rr : {true, false}) {
            INFO(edit << (rr ? " with roulette" : " without roulette"));
            const SceneDesc scene = box_with(edit);
            const SceneOverrides ov = box_size(32, 32, 5);
            // 250 samples: not a multiple of 8, so the last group of each pass is masked.
            RenderedImage a = render(scene, 250, 21, true, rr, ov);
            RenderedImage b = render(scene, 256, 22, false, rr, ov);
            REQUIRE(a.kernel != "render_pt");
            test::BlockTestResult z =
                test::block_z_test(a.mean, a.variance, b.mean, b.variance, 32, 32, 4, 0.01);
            INFO(z.first_failure << " (worst |z| " << z.worst_t << ")");
            CHECK(z.tested == 3 * 64);
            CHECK(z.failures == 0);
            test::BlockTestResult whole =
                test::block_z_test(a.mean, a.variance, b.mean, b.variance, 32, 32, 32, 0.01);
            INFO(whole.first_failure);
            CHECK(whole.failures == 0);
        }
    }
}

TEST_CASE("lanes with any light: point, spot, distant, infinite and sphere lights, and veach-mis",
          "[lanes]") {
    // render_pt_lanes_any draws each lane's light sample by sample_light and adds escaped rays'
    // infinite light by the fallback; a delta light's sample has no BSDF technique.
    const std::string room =
        "LookAt 0 1.2 3.2  0 0.6 0  0 1 0\nCamera \"perspective\" \"float fov\" [45]\n"
        "Film \"rgb\" \"integer xresolution\" [32] \"integer yresolution\" [32]\n"
        "WorldBegin\n"
        "Material \"diffuse\" \"rgb reflectance\" [0.6 0.5 0.4]\n"
        "Shape \"trianglemesh\" \"point3 P\" [-2 0 -2 2 0 -2 2 0 2 -2 0 2] "
        "\"integer indices\" [0 1 2 0 2 3]\n"
        "Shape \"trianglemesh\" \"point3 P\" [-2 0 -1.5 2 0 -1.5 2 2.5 -1.5 -2 2.5 -1.5] "
        "\"integer indices\" [0 1 2 0 2 3]\n"
        "AttributeBegin Material \"conductor\" \"spectrum eta\" \"metal-Au-eta\" "
        "\"spectrum k\" \"metal-Au-k\" \"float roughness\" [0.2]\n"
        "Translate 0.5 0.4 0 Shape \"sphere\" \"float radius\" [0.4] AttributeEnd\n"
        "AttributeBegin Material \"diffuse\"\n"
        "Shape \"trianglemesh\" \"point3 P\" [-1 0 0.3 -0.3 0 0.3 -0.3 0.7 0.3] "
        "\"integer indices\" [0 1 2] AttributeEnd\n";
    struct Light {
        const char* name;
        const char* text;
    };
    for (const Light& l :
         {Light{"point", "LightSource \"point\" \"rgb I\" [3 3 3] \"point3 from\" [0 2 1]"},
          Light{"spot", "LightSource \"spot\" \"rgb I\" [6 6 6] \"point3 from\" [0 2.2 1] "
                        "\"point3 to\" [0 0 0] \"float coneangle\" [35]"},
          Light{"distant", "LightSource \"distant\" \"rgb L\" [1.5 1.5 1.5] \"point3 from\" "
                           "[1 3 2] \"point3 to\" [0 0 0]"},
          Light{"infinite", "LightSource \"infinite\" \"rgb L\" [0.6 0.7 0.9]"},
          Light{"sphere", "AttributeBegin AreaLightSource \"diffuse\" \"rgb L\" [8 8 8] "
                          "Translate -0.6 1.6 0.6 Shape \"sphere\" \"float radius\" [0.2] "
                          "AttributeEnd"}}) {
        INFO(l.name);
        const SceneDesc scene =
            load_scene_from_string(room + l.text + "\n", "<lights>", MLTEDIT_SOURCE_DIR);
        const SceneOverrides ov = box_size(32, 32, 4);
        RenderedImage a = render(scene, 64, 5, true, false, ov);
        RenderedImage b = render(scene, 64, 5, false, false, ov);
        CHECK(a.kernel == "render_pt_lanes_any");
        double d2 = 0, var = 0;
        for (size_t i = 0; i < a.mean.size(); ++i) {
            d2 += (double)(a.mean[i] - b.mean[i]) * (a.mean[i] - b.mean[i]);
            var += b.variance[i];
        }
        INFO("rms difference " << std::sqrt(d2 / a.mean.size()) << ", noise "
                               << std::sqrt(var / a.mean.size()));
        CHECK(var > 0);
        // Here the light samples come from sample_light itself, so the paths agree to rounding:
        // 1e-6 of the noise or less was measured, and one path in a hundred sent another way
        // would read about 0.01. With the lane-wide diffuse weight 5 % too red in one channel
        // this read 0.12 - 0.44 in four of the five scenes.
        CHECK(std::sqrt(d2 / a.mean.size()) < 0.02 * std::sqrt(var / a.mean.size()));
        RenderedImage c = render(scene, 256, 6, true, true, ov);
        RenderedImage d = render(scene, 256, 7, false, true, ov);
        test::BlockTestResult z =
            test::block_z_test(c.mean, c.variance, d.mean, d.variance, 32, 32, 8, 0.01);
        INFO(z.first_failure << " (worst |z| " << z.worst_t << ")");
        CHECK(z.failures == 0);
    }
    // The shared veach-mis: sphere lights of four sizes over rough conductor plates.
    const SceneDesc veach = load_scene(MLTEDIT_SHARED_SCENES "/veach-mis/scene-v4.pbrt");
    const SceneOverrides ov = box_size(64, 36, 3);
    RenderedImage a = render(veach, 32, 8, true, false, ov);
    RenderedImage b = render(veach, 32, 8, false, false, ov);
    CHECK(a.kernel == "render_pt_lanes_any");
    test::BlockTestResult z =
        test::block_z_test(a.mean, a.variance, b.mean, b.variance, 64, 36, 4, 0.01);
    INFO(z.first_failure << " (worst |z| " << z.worst_t << ")");
    CHECK(z.failures == 0);
}
