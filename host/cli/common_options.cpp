#include "host/cli/common_options.h"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <regex>

namespace mltedit::cli {

CLI::Validator whole_number(long long lo, long long hi) {
    const std::string range = fmt::format("a whole number from {} to {}", lo, hi);
    return CLI::Validator(
        [lo, hi, range](std::string& text) -> std::string {
            errno = 0;
            char* end = nullptr;
            const long long v = std::strtoll(text.c_str(), &end, 10);
            if (text.empty() || *end != '\0' || errno == ERANGE || v < lo || v > hi)
                return fmt::format("expected {}, got '{}'", range, text);
            return "";
        },
        range);
}

CLI::Validator finite_number(bool zero_allowed) {
    const std::string range = zero_allowed ? "a finite number of 0 or more" : "a finite number above 0";
    return CLI::Validator(
        [zero_allowed, range](std::string& text) -> std::string {
            char* end = nullptr;
            const double v = std::strtod(text.c_str(), &end);
            if (text.empty() || *end != '\0' || !std::isfinite(v) || v < 0 ||
                (v == 0 && !zero_allowed))
                return fmt::format("expected {}, got '{}'", range, text);
            return "";
        },
        range);
}

void add_common_options(CLI::App& sub, CommonOptions& o) {
    sub.add_option("scene", o.scene, "pbrt-v4 scene file")->required()->check(CLI::ExistingFile);
    sub.add_option("-o,--output", o.output,
                   "Output OpenEXR file (default: the scene's Film filename, else mltedit.exr); "
                   "an sRGB PNG preview is written beside it");
    sub.add_option("--spp", o.spp, "Samples per pixel (default: the scene's pixelsamples)")
        ->check(whole_number(1, std::numeric_limits<int>::max()));
    sub.add_option("--seed", o.seed, "Random seed (same seed, device and options: same bits)");
    sub.add_option("--device", o.device,
                   "OpenCL device: index or name substring from `mltedit devices` "
                   "(default: PoCL's CPU device)");
    sub.add_option("--resolution", o.resolution, "Image size WxH (default: the scene's Film)");
    sub.add_option("--maxdepth", o.max_depth,
                   "Maximum number of scattering events (default: the scene's Integrator maxdepth)")
        ->check(whole_number(0, std::numeric_limits<int>::max()));
    sub.add_option("--rr", o.rr,
                   "Russian roulette: on (the default, for every integrator and method: path "
                   "tracing, the source image, rjn16 and the Metropolis chains) or off; auto is "
                   "accepted and means on")
        ->check(CLI::IsMember({"auto", "on", "off"}));
    sub.add_flag("-q,--quiet", o.quiet, "No progress line or summary on stderr");
    sub.add_flag("--lenient", o.lenient,
                 "Substitute grey diffuse for unsupported materials and skip unsupported shapes, "
                 "with a warning, instead of failing");
    sub.add_flag(
        "--half", o.half,
        "Write the EXR's channels as 16-bit half floats (half the size, 11-bit precision)");
    sub.add_option("--time", o.time_budget,
                   "Sampling time budget in seconds: stop there (--spp, if given, is then the "
                   "most it renders). Counts from the first sample: loading, kernel build and "
                   "upload come before it. Not bit-reproducible: the samples reached depend on "
                   "the machine, and are recorded in the EXR")
        ->check(finite_number(false));
    sub.add_option("--progressive", o.progressive,
                   "Every SECONDS, write the estimate so far (EXR and PNG, atomically): a valid "
                   "estimate at each write, the final image at the end")
        ->check(finite_number(false));
}

int sample_ceiling(const CommonOptions& o, int scene_spp) {
    if (o.spp > 0) return o.spp;
    return o.time_budget > 0 ? kTimedSampleCeiling : scene_spp;
}

void add_mlt_options(CLI::App& sub, MltOptions& o) {
    sub.add_option(
           "--chains", o.chains,
           "Markov chains, all batches together (default: 16384, fewer for tiny jobs; the "
           "difference chain: at most its bootstrap pool's effective sample size per batch, "
           "at least 64; EXR mltedit:chains has the count used)")
        ->check(whole_number(1, std::numeric_limits<int>::max()));
    sub.add_option("--batches", o.batches,
                   "Independent batches of chains, for the variance estimate (default 8)")
        ->check(CLI::Range(2, 1024));
    sub.add_option("--bootstrap", o.bootstrap,
                   "Bootstrap samples, all batches, at least: each batch's share is rounded up to whole "
                   "strata grids, up to twice as many (default: 200000 or 8 per pixel, the "
                   "larger; EXR mltedit:bootstrap has the pool used)")
        ->check(whole_number(1, std::numeric_limits<int>::max()));
    sub.add_option("--burnin", o.burnin,
                   "Mutations per chain run before the first splat (default 0)");
    sub.add_option_function<std::string>(
        "--step-range",
        [&o](const std::string& v) {
            // S1:S2, each a number or a fraction such as 1/16; the chain's plan checks
            // 0 < S1 <= S2 < 1.
            auto number = [&v](const std::string& t) {
                size_t slash = t.find('/'), n = 0;
                double x = std::stod(t.substr(0, slash), &n);
                if (n != std::min(slash, t.size())) throw std::invalid_argument(v);
                if (slash == std::string::npos) return x;
                double d = std::stod(t.substr(slash + 1), &n);
                if (n != t.size() - slash - 1) throw std::invalid_argument(v);
                return x / d;
            };
            size_t colon = v.find(':');
            try {
                if (colon == std::string::npos) throw std::invalid_argument(v);
                o.s1 = (float)number(v.substr(0, colon));
                o.s2 = (float)number(v.substr(colon + 1));
            } catch (const std::exception&) {
                throw CLI::ValidationError("--step-range",
                                           "expected S1:S2 (numbers or fractions, e.g. "
                                           "1/512:1/32), got '" +
                                               v + "'");
            }
        },
        "Small-step sizes S1:S2 of Kelemen's perturbation (default 1/512:1/32)");
    sub.add_option_function<std::string>(
           "--large-steps",
           [&o](const std::string& v) { o.large_step_mis = v == "mis"; },
           "How large steps are splatted: mis (as independent samples, ALGORITHM.md §3.1; "
           "default) or plain (Kelemen's expected values only)")
        ->check(CLI::IsMember({"mis", "plain"}));
    sub.add_option_function<std::string>(
           "--large-step-pixels",
           [&o](const std::string& v) {
               o.large_step_pixels = v == "importance" ? LargeStepPixels::Importance
                                     : v == "pool"     ? LargeStepPixels::Pool
                                                       : LargeStepPixels::Uniform;
           },
           "Where the two-scene chains' large steps land: uniform, pool (the difference "
           "chain's in proportion to a block map of its bootstrap pool) or importance (also "
           "step 2's, in proportion to its pixel factor; default)")
        ->check(CLI::IsMember({"uniform", "pool", "importance"}));
    sub.add_option_function<std::string>(
           "--b-from",
           [&o](const std::string& v) { o.b_from_large_steps = v == "all"; },
           "Samples that estimate the normalisation b: all (bootstrap and every large step; "
           "default) or bootstrap")
        ->check(CLI::IsMember({"all", "bootstrap"}));
    sub.add_option_function<std::string>(
           "--pool-splats", [&o](const std::string& v) { o.pool_splats = v == "on"; },
           "With --large-steps mis: splat the bootstrap pool's samples too, as independent "
           "samples beside the large steps (on, default) or use them only for b and the starts "
           "(off)")
        ->check(CLI::IsMember({"on", "off"}));
    sub.add_option("--plarge", o.p_large,
                   "Probability of a large step (default 0.3; the difference chain's 0.15)")
        ->check(CLI::Range(0.0, 1.0));
    sub.add_option("--pflip", o.p_flip,
                   "Two-scene chains: probability that a small step flips the scene (default 0.1)")
        ->check(CLI::Range(0.0, 1.0));
}

SceneDesc load_scene_verbose(const CommonOptions& o) {
    LoadOptions lo;
    lo.lenient = o.lenient;
    SceneDesc scene = load_scene(o.scene, lo);
    if (!o.quiet) {
        for (const std::string& w : scene.warnings)
            fmt::print(stderr, "{}\n", w);
        // A black image is the likely outcome; say why before the render rather than after.
        bool emits = !scene.lights.empty();
        for (const TriangleMeshDesc& m : scene.meshes)
            emits = emits || m.area_light >= 0;
        for (const SphereDesc& s : scene.spheres)
            emits = emits || s.area_light >= 0;
        if (!emits)
            fmt::print(stderr, "{}: warning: the scene has no light source (no LightSource, and "
                               "no shape with an AreaLightSource): its image is black\n",
                       o.scene);
    }
    return scene;
}

SceneOverrides scene_overrides(const CommonOptions& o) {
    SceneOverrides ov;
    if (!o.resolution.empty()) {
        std::smatch m;
        if (!std::regex_match(o.resolution, m, std::regex(R"(([0-9]{1,5})x([0-9]{1,5}))")))
            throw std::runtime_error(
                fmt::format("--resolution {}: expected WIDTHxHEIGHT, e.g. 256x256", o.resolution));
        ov.width = std::stoi(m[1]);
        ov.height = std::stoi(m[2]);
        if (ov.width <= 0 || ov.height <= 0)
            throw std::runtime_error(
                fmt::format("--resolution {}: must be positive", o.resolution));
    }
    ov.max_depth = o.max_depth;
    return ov;
}

std::string output_exr_path(const CommonOptions& o, const SceneDesc& scene) {
    std::string path = o.output;
    if (path.empty()) path = scene.film_filename.empty() ? "mltedit.exr" : scene.film_filename;
    if (path.size() < 4 || path.compare(path.size() - 4, 4, ".exr") != 0)
        throw std::runtime_error(fmt::format(
            "output {}: expected a .exr file name (a .png preview is written beside it)", path));
    return path;
}

std::string png_path_for(const std::string& exr_path) {
    return exr_path.substr(0, exr_path.size() - 4) + ".png";
}

void warn_unrepresentable(const Image& image, const std::string& exr_path) {
    const float limit = image.half ? 65504.0f : std::numeric_limits<float>::max();
    for (const ImageLayer& layer : image.layers) {
        size_t count = 0;
        float largest = 0;
        for (float v : layer.rgb)
            if (!(std::fabs(v) <= limit)) ++count, largest = std::fmax(largest, std::fabs(v));
        if (count == 0) continue;
        fmt::print(stderr,
                   "{}: warning: {} values of layer '{}' are beyond the range of {} floats{} "
                   "and are stored as inf{}\n",
                   exr_path, count, layer.name.empty() ? "main" : layer.name,
                   image.half ? "16-bit half" : "32-bit",
                   std::isfinite(largest) ? fmt::format(" (up to {:.3g})", largest) : "",
                   image.half ? " (write without --half)"
                              : " (the scene's emission is too bright for a float variance: "
                                "scale it down)");
    }
}

bool russian_roulette(const CommonOptions& o) {
    return o.rr != "off";
}

} // namespace mltedit::cli
