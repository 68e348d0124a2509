// test_image_stats.cpp: the image comparisons of `mltedit diff` (host/render/image_stats.h) on
// images small enough to compute by hand: RMSE with the reference's noise removed, the
// edited-region mask of a difference image, and the same figures restricted to that region.
#include "host/render/image_stats.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using namespace mltedit;

namespace {

Image make_image(int w, int h, std::vector<float> rgb, std::vector<float> variance = {}) {
    Image im;
    im.width = w, im.height = h;
    im.layers.push_back({"", std::move(rgb)});
    if (!variance.empty()) im.layers.push_back({"variance", std::move(variance)});
    return im;
}

std::vector<float> grey(std::vector<float> values) {
    std::vector<float> rgb;
    for (float v : values)
        rgb.insert(rgb.end(), {v, v, v});
    return rgb;
}

} // namespace

TEST_CASE("diff removes the reference's variance from the MSE, over all pixels or a mask") {
    // Errors 0.1, 0.2, 0, 0.4 per channel; reference variance 0.01 in every channel.
    Image a = make_image(2, 2, grey({0.6f, 0.7f, 0.5f, 0.9f}));
    Image b = make_image(2, 2, grey({0.5f, 0.5f, 0.5f, 0.5f}), grey({0.01f, 0.01f, 0.01f, 0.01f}));
    ImageDiff all = diff_images(a, b, "a", "b");
    CHECK(all.pixels == 4);
    CHECK(all.mse == Approx((0.01 + 0.04 + 0 + 0.16) / 4).epsilon(1e-5));
    CHECK(all.rmse_denoised == Approx(std::sqrt(0.21 / 4 - 0.01)).epsilon(1e-5));
    CHECK(all.b_noise == Approx(0.1).epsilon(1e-5));

    std::vector<uint8_t> mask = {0, 1, 0, 1};
    ImageDiff in = diff_images(a, b, "a", "b", &mask);
    CHECK(in.pixels == 2);
    CHECK(in.mse == Approx((0.04 + 0.16) / 2).epsilon(1e-5));
    CHECK(in.rmse_denoised == Approx(std::sqrt(0.1 - 0.01)).epsilon(1e-5));

    std::vector<uint8_t> wrong(3, 1);
    CHECK_THROWS_WITH(diff_images(a, b, "a", "b", &wrong), Catch::Contains("mask"));
}

TEST_CASE("the edited region holds the pixels whose difference exceeds the threshold") {
    // Reference luminance 1 everywhere (grey 1); |D| = 0, 0.04, 0.06, 0.5 (signs mixed).
    Image r = make_image(2, 2, grey({1, 1, 1, 1}));
    Image d = make_image(2, 2, grey({0.0f, -0.04f, 0.06f, -0.5f}));
    std::vector<uint8_t> m = edited_region(d, r, 0.05, "d", "r");
    // Threshold 0.05 * 1 + 1e-3 * mean Y(R) = 0.051.
    CHECK(m == std::vector<uint8_t>{0, 0, 1, 1});
    CHECK(edited_region(d, r, 0.6, "d", "r") == std::vector<uint8_t>{0, 0, 0, 0});
    Image small = make_image(1, 1, grey({1}));
    CHECK_THROWS_WITH(edited_region(small, r, 0.05, "d", "r"), Catch::Contains("1x1"));
}
