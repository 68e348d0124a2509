// bench_postprocess: throughput of the re-render's last stages on one OpenCL device: the NL-means
// filter of the 3x3 covariance images (kernels/nlmeans.cl, 6 entries per pixel, the default
// 7x7 window and 3x3 patch) and the host blend (assemble Σ, Cholesky, weights:
// host/rerender/blend.h), in pixels per second, on synthetic images of the given size (their
// content does not change the work: every pixel runs the same window and the same 3x3 solve).
//
//   build/bench_postprocess [--resolution WxH] [--device D] [--repeat R]
//
// Prints one line of key=value figures with the device and thread count.
#include "host/rerender/blend.h"
#include "host/render/estimators.h"
#include "host/cl/device.h"
#include "host/cl/kernel_program.h"
#include "host/rerender/nlmeans.h"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <random>
#include <thread>

using namespace mltedit;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::vector<float> random_image(size_t n, float lo, float hi, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(lo, hi);
    std::vector<float> v(n);
    for (float& x : v)
        x = u(rng);
    return v;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"mltedit NL-means and blend throughput benchmark"};
    std::string device_spec, resolution = "512x512";
    int repeat = 3;
    app.add_option("--resolution", resolution, "WxH");
    app.add_option("--device", device_spec, "OpenCL device");
    app.add_option("--repeat", repeat, "repetitions (the best is reported)");
    CLI11_PARSE(app, argc, argv);
    try {
        int w = 0, h = 0;
        if (std::sscanf(resolution.c_str(), "%dx%d", &w, &h) != 2 || w <= 0 || h <= 0)
            throw std::runtime_error("--resolution: expected WxH");
        const size_t n = (size_t)w * h;
        Device device(device_spec);
        cl::Program program = build_kernel_program(device);

        // Estimates around 0.5 with a small spread; variances ~1e-4: a plausible re-render.
        std::vector<float> cv = random_image(3 * n, 0.45f, 0.55f, 1);
        std::vector<float> reuse = random_image(3 * n, 0.45f, 0.55f, 2);
        std::vector<float> rerender = random_image(3 * n, 0.4f, 0.6f, 3);
        std::vector<float> var_h = random_image(3 * n, 1e-5f, 2e-5f, 4);
        std::vector<float> var_d1 = random_image(3 * n, 1e-4f, 2e-4f, 5);
        Step2Moments m2{random_image(3 * n, 1e-4f, 2e-4f, 6), random_image(3 * n, 1e-3f, 2e-3f, 7),
                        random_image(3 * n, -5e-5f, 5e-5f, 8)};
        std::vector<float> guide_var(3 * n);
        for (size_t i = 0; i < guide_var.size(); ++i)
            guide_var[i] = var_h[i] + var_d1[i];

        double best_nlm = 1e30, best_blend = 1e30;
        std::vector<float> sigma = assemble_sigma(var_h, var_d1, m2);
        // One untimed run: PoCL specialises kernels per launch size on first use.
        nlmeans_filter(device, program, cv, guide_var, sigma, 6, w, h);
        for (int r = 0; r < std::max(repeat, 1); ++r) {
            auto t0 = std::chrono::steady_clock::now();
            std::vector<float> filtered =
                nlmeans_filter(device, program, cv, guide_var, sigma, 6, w, h);
            best_nlm = std::min(best_nlm, seconds_since(t0));
            t0 = std::chrono::steady_clock::now();
            sigma = assemble_sigma(var_h, var_d1, m2); // the next repetition filters it
            BlendResult b = blend_images(cv, reuse, rerender, filtered);
            best_blend = std::min(best_blend, seconds_since(t0));
            if (b.rgb.size() != 3 * n) throw std::runtime_error("blend returned the wrong size");
        }
        const char* pocl_threads = std::getenv("POCL_MAX_PTHREAD_COUNT");
        fmt::print("run=postprocess resolution={}x{} device=\"{}\" compute_units={} "
                   "host_threads={} pocl_max_threads={} nlm_entries=6 nlm_window=7x7 "
                   "nlm_patch=3x3 nlm_seconds={:.4f} nlm_pixels_per_s={:.4g} blend_seconds={:.4f} "
                   "blend_pixels_per_s={:.4g}\n",
                   w, h, device.description(), device.entry().compute_units,
                   std::thread::hardware_concurrency(), pocl_threads ? pocl_threads : "default",
                   best_nlm, n / best_nlm, best_blend, n / best_blend);
    } catch (const std::exception& e) {
        fmt::print(stderr, "bench_postprocess: {}\n", e.what());
        return 1;
    }
    return 0;
}
