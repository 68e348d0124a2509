// test_shared_scenes.cpp: the shared public scenes (cornell-box, veach-mis, coffee; pbrt-v4 files,
// as published) load unchanged and render: 4 spp at 64 x 64 give finite pixels only, and the image
// mean of two seeds agrees within its noise.
//
// The scenes live outside the repository (MLTEDIT_SHARED_SCENES, ../shared/scenes from the source
// tree); a missing folder skips the test with a warning, as test_scene_files does.
#include "tests/support/render_harness.h"
#include "tests/support/stats.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

using namespace mltedit;

namespace {

const std::string kShared = MLTEDIT_SHARED_SCENES;

struct ImageMean {
    double mean = 0, variance = 0; // of the image's mean luminance (variance of that mean)
    size_t nonfinite_pixels = 0;
};

ImageMean image_mean(const RenderedImage& img) {
    ImageMean r;
    const size_t n = size_t(img.width) * img.height;
    for (size_t i = 0; i < n; ++i) {
        const float* m = &img.mean[3 * i];
        const float* v = &img.variance[3 * i];
        bool finite = true;
        for (int c = 0; c < 3; ++c)
            finite &= std::isfinite(m[c]) && std::isfinite(v[c]);
        if (!finite) {
            ++r.nonfinite_pixels;
            continue;
        }
        // The variance of a pixel's luminance sum_c w_c x_c is at most (sum_c w_c sd_c)^2
        // (Cauchy-Schwarz on the channels' unknown covariances): an upper bound, so the
        // z-test below errs towards passing only by the channels' correlation.
        const double w[3] = {0.2126, 0.7152, 0.0722};
        double sd = 0;
        for (int c = 0; c < 3; ++c) {
            r.mean += w[c] * m[c];
            sd += w[c] * std::sqrt(v[c]);
        }
        r.variance += sd * sd;
    }
    r.mean /= double(n);
    r.variance /= double(n) * double(n);
    return r;
}

} // namespace

TEST_CASE("shared scenes load unchanged and render finite, seed-stable images", "[shared]") {
    for (const char* name : {"cornell-box", "veach-mis", "coffee"}) {
        INFO(name);
        const std::string path = kShared + "/" + name + "/scene-v4.pbrt";
        if (!std::filesystem::exists(path)) {
            WARN("shared scene not found at " << path << "; skipped");
            continue;
        }
        SceneDesc scene = load_scene(path);
        for (const std::string& w : scene.warnings)
            UNSCOPED_INFO(w);
        SceneOverrides small;
        small.width = small.height = 64;
        RenderedImage a = test::render_desc(scene, 4, 1, small);
        RenderedImage b = test::render_desc(scene, 4, 2, small);
        REQUIRE(a.width == 64);
        CHECK(a.nonfinite_samples == 0);
        CHECK(b.nonfinite_samples == 0);
        ImageMean ma = image_mean(a), mb = image_mean(b);
        CHECK(ma.nonfinite_pixels == 0);
        CHECK(mb.nonfinite_pixels == 0);
        CHECK(ma.mean > 0); // the scene is lit
        // Two independent estimates of the same mean: a z-test at alpha = 1e-4 (two-sided).
        double z = std::fabs(ma.mean - mb.mean) / std::sqrt(ma.variance + mb.variance);
        INFO("means " << ma.mean << " and " << mb.mean << ", z = " << z);
        CHECK(z < stats::normal_quantile(1 - 1e-4 / 2));
    }
}
