#include "host/render/image_stats.h"

#include "host/util/image.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mltedit {

const std::vector<float>& main_layer(const Image& image, const std::string& name) {
    for (const ImageLayer& l : image.layers)
        if (l.name.empty()) return l.rgb;
    throw std::runtime_error(fmt::format("{}: no R,G,B channels", name));
}

// A NaN or an infinity would turn every figure into NaN, or (through fmax) an RMSE of 0 that
// reads as a perfect match (issue 13), so such an image cannot be compared.
static void require_finite(const std::vector<float>& rgb, int width, const std::string& name,
                           const char* what) {
    size_t bad = 0, first = 0;
    for (size_t i = 0; i < rgb.size(); ++i)
        if (!std::isfinite(rgb[i]) && bad++ == 0) first = i / 3;
    if (bad)
        throw std::runtime_error(fmt::format(
            "{}: {} has {} NaN or infinite value{} (the first at pixel ({}, {})); it cannot be "
            "compared",
            name, what, bad, bad == 1 ? "" : "s", first % size_t(width), first / size_t(width)));
}

ImageDiff diff_images(const Image& a, const Image& b, const std::string& name_a,
                      const std::string& name_b, const std::vector<uint8_t>* mask) {
    if (a.width != b.width || a.height != b.height)
        throw std::runtime_error(fmt::format("{} is {}x{} but {} is {}x{}", name_a, a.width,
                                             a.height, name_b, b.width, b.height));
    const std::vector<float>& pa = main_layer(a, name_a);
    const std::vector<float>& pb = main_layer(b, name_b);
    require_finite(pa, a.width, name_a, "the image");
    require_finite(pb, b.width, name_b, "the image");
    if (const ImageLayer* v = b.find_layer("variance"))
        require_finite(v->rgb, b.width, name_b, "the variance layer");
    ImageDiff d;
    const size_t all = pa.size() / 3;
    if (mask && mask->size() != all)
        throw std::runtime_error(
            fmt::format("{}: the region mask has {} pixels, not {}", name_a, mask->size(), all));
    auto in = [&](size_t i) { return !mask || (*mask)[i] != 0; };
    size_t n = 0;
    for (size_t i = 0; i < all; ++i)
        n += in(i);
    d.pixels = n;
    if (n == 0) return d;
    for (size_t i = 0; i < all; ++i) {
        if (!in(i)) continue;
        for (int c = 0; c < 3; ++c) {
            double x = pa[i * 3 + c], y = pb[i * 3 + c];
            d.mean_a[c] += x;
            d.mean_b[c] += y;
            d.mse += (x - y) * (x - y);
            d.rel_mse += (x - y) * (x - y) / (y * y + 0.01);
        }
    }
    if (const ImageLayer* v = b.find_layer("variance"); v && v->rgb.size() == pb.size()) {
        double sum_v = 0;
        for (size_t i = 0; i < all; ++i)
            if (in(i)) sum_v += (double)v->rgb[i * 3] + v->rgb[i * 3 + 1] + v->rgb[i * 3 + 2];
        d.rmse_denoised = std::sqrt(std::fmax(0.0, (d.mse - sum_v) / (3.0 * n)));
        d.b_noise = std::sqrt(sum_v / (3.0 * n));
    }
    for (int c = 0; c < 3; ++c)
        d.mean_a[c] /= n, d.mean_b[c] /= n;
    d.mse /= 3.0 * n;
    d.rel_mse /= 3.0 * n;
    d.rmse = std::sqrt(d.mse);
    return d;
}

// In double, as the statistics are kept.
static double luminance_at(const std::vector<float>& rgb, size_t i) {
    return luminance<double>(rgb[i * 3], rgb[i * 3 + 1], rgb[i * 3 + 2]);
}

std::vector<uint8_t> edited_region(const Image& difference, const Image& reference,
                                   double threshold, const std::string& name_d,
                                   const std::string& name_r) {
    if (difference.width != reference.width || difference.height != reference.height)
        throw std::runtime_error(fmt::format("{} is {}x{} but {} is {}x{}", name_d,
                                             difference.width, difference.height, name_r,
                                             reference.width, reference.height));
    const std::vector<float>& d = main_layer(difference, name_d);
    const std::vector<float>& r = main_layer(reference, name_r);
    const size_t n = r.size() / 3;
    double mean_y = 0;
    for (size_t i = 0; i < n; ++i)
        mean_y += luminance_at(r, i);
    mean_y /= std::max<size_t>(n, 1);
    std::vector<uint8_t> mask(n, 0);
    for (size_t i = 0; i < n; ++i) {
        double abs_d = luminance<double>(std::fabs(d[i * 3]), std::fabs(d[i * 3 + 1]),
                                         std::fabs(d[i * 3 + 2]));
        mask[i] = abs_d > threshold * luminance_at(r, i) + 1e-3 * mean_y;
    }
    return mask;
}

} // namespace mltedit
