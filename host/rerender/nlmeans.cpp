// nlmeans.cpp: runs kernels/nlmeans.cl, and the host reference of the same filter. The formula
// and its derivation are at the top of kernels/nlmeans.cl (ALGORITHM.md §5, "NL-means").
#include "host/rerender/nlmeans.h"

#include "host/cl/device_memory.h"
#include "host/cl/kernel_args.h"
#include "host/cl/kernel_program.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mltedit {

namespace {

void check_sizes(const std::vector<float>& guide, const std::vector<float>& var,
                 const std::vector<float>& entries, int n, int width, int height) {
    size_t pixels = (size_t)width * (size_t)height;
    if (guide.size() != 3 * pixels || var.size() != 3 * pixels || entries.size() != n * pixels)
        throw std::invalid_argument(fmt::format(
            "nlmeans: {}x{} image with {} entries per pixel needs guide, variance and entries of "
            "{}, {} and {} floats, got {}, {} and {}",
            width, height, n, 3 * pixels, 3 * pixels, n * pixels, guide.size(), var.size(),
            entries.size()));
}

} // namespace

std::vector<float> nlm_lent_entries(const std::vector<float>& entries, int entries_per_pixel,
                                    int width, int height) {
    const int n = entries_per_pixel, W = width, H = height;
    std::vector<float> magnitude((size_t)W * H);
    for (size_t i = 0; i < magnitude.size(); ++i) {
        float m = 0.0f;
        for (int e = 0; e < n; ++e)
            m = std::max(m, std::fabs(entries[i * n + e]));
        magnitude[i] = m;
    }
    std::vector<float> lent = entries;
    float window[9];
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            int count = 0;
            for (int qy = std::max(y - 1, 0); qy <= std::min(y + 1, H - 1); ++qy)
                for (int qx = std::max(x - 1, 0); qx <= std::min(x + 1, W - 1); ++qx)
                    window[count++] = magnitude[(size_t)qy * W + qx];
            std::nth_element(window, window + count / 2, window + count);
            const float bound = kNlmOutlierRatio * window[count / 2];
            const size_t i = (size_t)y * W + x;
            // A non-finite entry is lent as it is: scaled, +inf would become NaN (0 x inf), and
            // the blend's fallback for non-finite Σ reads inf as "no weight", NaN as nothing.
            if (bound > 0.0f && std::isfinite(magnitude[i]) && magnitude[i] > bound) {
                const float scale = bound / magnitude[i];
                for (int e = 0; e < n; ++e)
                    lent[i * n + e] *= scale;
            }
        }
    return lent;
}

NlmParams make_nlm_params(int width, int height, int entries_per_pixel, const NlmOptions& options) {
    if (width <= 0 || height <= 0)
        throw std::invalid_argument(fmt::format("nlmeans: bad image size {}x{}", width, height));
    if (entries_per_pixel < 1 || entries_per_pixel > (int)MLT_NLM_MAX_ENTRIES)
        throw std::invalid_argument(fmt::format("nlmeans: {} entries per pixel (1 to {})",
                                                entries_per_pixel, MLT_NLM_MAX_ENTRIES));
    if (options.window_radius < 0 || options.patch_radius < 0 ||
        options.patch_radius > MLT_NLM_MAX_PATCH_RADIUS || !(options.k > 0.0f))
        throw std::invalid_argument(fmt::format(
            "nlmeans: window radius {}, patch radius {}, k {} (need >= 0, 0 to {}, > 0)",
            options.window_radius, options.patch_radius, options.k, MLT_NLM_MAX_PATCH_RADIUS));
    NlmParams p{};
    p.width = (uint)width;
    p.height = (uint)height;
    p.window_radius = options.window_radius;
    p.patch_radius = options.patch_radius;
    p.k = options.k;
    p.entries = (uint)entries_per_pixel;
    return p;
}

std::vector<float> nlmeans_filter(Device& device, const cl::Program& program,
                                  const std::vector<float>& guide_rgb,
                                  const std::vector<float>& guide_var_rgb,
                                  const std::vector<float>& entries, int entries_per_pixel,
                                  int width, int height, const NlmOptions& options) {
    NlmParams p = make_nlm_params(width, height, entries_per_pixel, options);
    check_sizes(guide_rgb, guide_var_rgb, entries, entries_per_pixel, width, height);
    const size_t image_bytes = guide_rgb.size() * sizeof(float);
    check_device_memory(device, fmt::format("the NL-means filter of a {}x{} image", width, height),
                        {{"the guide", image_bytes},
                         {"the guide's variance", image_bytes},
                         {"the covariance entries", entries.size() * sizeof(float)},
                         {"the entries lent to neighbours", entries.size() * sizeof(float)},
                         {"the filtered entries", entries.size() * sizeof(float)}});
    const cl::Context& ctx = device.context();
    auto input = [&](const std::vector<float>& v) {
        return cl::Buffer(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, v.size() * sizeof(float),
                          const_cast<float*>(v.data()));
    };
    const std::vector<float> lent_entries =
        nlm_lent_entries(entries, entries_per_pixel, width, height);
    cl::Buffer guide = input(guide_rgb), var = input(guide_var_rgb), in = input(entries),
               lent = input(lent_entries);
    cl::Buffer out(ctx, CL_MEM_WRITE_ONLY, entries.size() * sizeof(float));
    cl::Kernel kernel(program, "nlm_filter");
    KernelArgs(kernel)
        .value(p)
        .buffer<float>(guide)
        .buffer<float>(var)
        .buffer<float>(in)
        .buffer<float>(lent)
        .buffer<float>(out)
        .done();
    // One work-item per run of MLT_NLM_RUN pixels of a row (kernels/nlmeans.cl).
    run_kernel_1d(device, kernel, (size_t)((width + MLT_NLM_RUN - 1) / MLT_NLM_RUN) * height);
    std::vector<float> result(entries.size());
    device.queue().enqueueReadBuffer(out, CL_TRUE, 0, result.size() * sizeof(float), result.data());
    return result;
}

std::vector<float> nlmeans_filter_reference(const std::vector<float>& guide_rgb,
                                            const std::vector<float>& guide_var_rgb,
                                            const std::vector<float>& entries,
                                            int entries_per_pixel, int width, int height,
                                            const NlmOptions& options) {
    make_nlm_params(width, height, entries_per_pixel, options);
    check_sizes(guide_rgb, guide_var_rgb, entries, entries_per_pixel, width, height);
    const int W = width, H = height, R = options.window_radius, P = options.patch_radius;
    const int n = entries_per_pixel;
    const double k2 = (double)options.k * options.k;
    auto at = [W](int x, int y) { return (size_t)y * W + x; };
    auto clampi = [](int x, int hi) { return std::min(std::max(x, 0), hi - 1); };
    // Mean over patch offsets and channels of d²_c(p+o, q+o), borders clamped.
    auto distance = [&](int px, int py, int qx, int qy) {
        double sum = 0;
        for (int oy = -P; oy <= P; ++oy)
            for (int ox = -P; ox <= P; ++ox) {
                size_t a = at(clampi(px + ox, W), clampi(py + oy, H));
                size_t b = at(clampi(qx + ox, W), clampi(qy + oy, H));
                for (int c = 0; c < 3; ++c) {
                    double du = (double)guide_rgb[3 * a + c] - guide_rgb[3 * b + c];
                    double vp = guide_var_rgb[3 * a + c], vq = guide_var_rgb[3 * b + c];
                    sum += (du * du - (vp + std::min(vp, vq))) / (1e-10 + k2 * (vp + vq));
                }
            }
        return sum / (3.0 * (2 * P + 1) * (2 * P + 1));
    };
    const std::vector<float> lent = nlm_lent_entries(entries, n, W, H);
    std::vector<float> out(entries.size());
    std::vector<double> acc(n);
    for (int py = 0; py < H; ++py)
        for (int px = 0; px < W; ++px) {
            std::fill(acc.begin(), acc.end(), 0.0);
            double wsum = 0;
            for (int qy = std::max(py - R, 0); qy <= std::min(py + R, H - 1); ++qy)
                for (int qx = std::max(px - R, 0); qx <= std::min(px + R, W - 1); ++qx) {
                    double d2 = distance(px, py, qx, qy);
                    const bool self = qx == px && qy == py;
                    double w = self ? 1.0 : std::isnan(d2) ? 0.0 : std::exp(-std::max(0.0, d2));
                    wsum += w;
                    const std::vector<float>& src = self ? entries : lent;
                    for (int e = 0; e < n; ++e)
                        acc[e] += w * src[at(qx, qy) * n + e];
                }
            for (int e = 0; e < n; ++e)
                out[at(px, py) * n + e] = (float)(acc[e] / wsum);
        }
    return out;
}

} // namespace mltedit
