// bench_mlt: Markov-chain throughput (mutations/s), acceptance rates, chain memory and peak RSS
// of PSSMLT against the path tracer at the same samples per pixel, on one OpenCL device.
//
//   build/bench_mlt SCENE [--edit EDIT] [--resolution WxH] [--spp N] [--maxdepth N]
//                   [--chains C] [--batches K] [--bootstrap N] [--chains-sweep C1,C2,...]
//                   [--device D] [--seed S] [--repeat R] [--no-warmup]
//
// Runs, each printed as one line of key=value figures (run=...):
//   pt          the path tracer at --spp: the reference paths/s;
//   pssmlt      single-scene PSSMLT of scene S (MLT_TARGET_LUMINANCE), mutations per pixel = --spp;
//   difference  with --edit: the two-scene chain (S, T) with MLT_TARGET_DIFFERENCE (step 1);
//   pair        with --edit: the two-scene chain with MLT_TARGET_PAIR, importance 1 (Q = Q0);
//   sweep       with --chains-sweep: single-scene PSSMLT at each chain count, same total
//               mutations (spp x pixels), instead of the pssmlt/difference/pair runs;
//   summary     the two ratios of the issue with their targets:
//               mlt_over_pt = PSSMLT mutations/s (chain phase) / PT paths/s        (>= 0.9),
//               two_scene_cost = two-scene s per mutation / single-scene s per mutation (<= 1.15),
//               two_scene_cost_per_ray = the same per traced ray (issue 12's own measure: the
//               chains prefer different paths, longer ones for an edited glossy surface).
// Every run is preceded by an untimed warm-up with the same launch sizes (one mutation per
// chain, one sample per pixel), so PoCL's per-size kernel specialisation is not timed; the best of
// --repeat timed runs is reported, the kinds interleaved round by round. peak_rss_mib is the
// process's peak so far (getrusage).
#include "host/cl/device.h"
#include "host/cl/kernel_program.h"
#include "host/render/path_tracer.h"
#include "host/render/pssmlt.h"
#include "host/upload/scene_setup.h"
#include "meshio/edit.h"
#include "meshio/scene_desc.h"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <string>
#include <sys/resource.h>
#include <thread>
#include <vector>

using namespace mltedit;

namespace {

double peak_rss_mib() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_maxrss / 1024.0; // KiB on Linux
}

// The fields every line carries: where it ran and what was rendered.
std::string context_fields(Device& device, const SceneInfo& info, const std::string& scene,
                           const std::string& edit, bool rr) {
    const char* pocl_threads = std::getenv("POCL_MAX_PTHREAD_COUNT");
    return fmt::format("scene={} edit={} device=\"{}\" compute_units={} host_threads={} "
                       "pocl_max_threads={} resolution={}x{} maxdepth={} dims={} rr={}",
                       scene, edit.empty() ? "none" : edit, device.description(),
                       device.entry().compute_units, std::thread::hardware_concurrency(),
                       pocl_threads ? pocl_threads : "default", info.width, info.height,
                       info.max_depth, MLT_NUM_DIMS_RR(info.max_depth, rr), rr ? "on" : "off");
}

std::string acceptance(const MltStats& s, int proposed) {
    return s.counts[proposed] ? fmt::format("{:.4f}", s.acceptance(proposed)) : "n/a";
}

double chain_rate(const MltResult& r) {
    return r.mutations / r.seconds_chains;
}

MltOptions with_chains(const DeviceScene& scene, MltOptions o) {
    const double pixels = (double)scene.info.width * scene.info.height;
    if (o.chains <= 0) o.chains = default_chain_count(o.spp * pixels, o.batches);
    o.quiet = true;
    return o;
}

// An untimed run with the launch sizes of o: one mutation per chain.
void warm_up_mlt(Device& device, const cl::Program& program, const DeviceScene& scene,
                 MltOptions o) {
    o = with_chains(scene, o);
    o.spp = o.chains / ((double)scene.info.width * scene.info.height);
    run_mlt(device, program, scene, o);
}

// Best (shortest chain phase) of `repeat` runs, after one warm-up of the same launch sizes.
MltResult timed_mlt(Device& device, const cl::Program& program, const DeviceScene& scene,
                    MltOptions o, bool warmup, int repeat) {
    o = with_chains(scene, o);
    if (warmup) warm_up_mlt(device, program, scene, o);
    MltResult best;
    const uint32_t seed = o.seed;
    for (int r = 0; r < std::max(repeat, 1); ++r) {
        o.seed = seed + (uint32_t)r;
        MltResult run = run_mlt(device, program, scene, o);
        if (r == 0 || run.seconds_chains < best.seconds_chains) best = std::move(run);
    }
    return best;
}

std::string mlt_fields(const MltResult& r, double spp, uint32_t dims) {
    const double total = r.seconds_bootstrap + r.seconds_chains;
    return fmt::format(
        "spp={:g} chains={} batches={} mutations={} mutations_per_s={:.4g} "
        "mutations_per_s_with_bootstrap={:.4g} seconds_chains={:.3f} seconds_bootstrap={:.3f} "
        "acceptance_large={} acceptance_small={} acceptance_flip={} clamped_splats={} "
        "nonfinite={} state_bytes={} bytes_per_chain_dim={:.2f} peak_rss_mib={:.0f} "
        "rays_per_mutation={:.2f} rays_per_s={:.4g} kernel={}",
        spp, r.chains, r.batches, r.mutations, chain_rate(r), r.mutations / total, r.seconds_chains,
        r.seconds_bootstrap, acceptance(r.stats, MLT_STAT_LARGE_PROPOSED),
        acceptance(r.stats, MLT_STAT_SMALL_PROPOSED), acceptance(r.stats, MLT_STAT_FLIP_PROPOSED),
        r.stats.counts[MLT_STAT_CLAMPED], r.stats.counts[MLT_STAT_NONFINITE], r.state_bytes,
        (double)r.state_bytes / ((double)r.chains * dims), peak_rss_mib(),
        (double)r.stats.counts[MLT_STAT_RAYS] / (double)r.mutations,
        (double)r.stats.counts[MLT_STAT_RAYS] / r.seconds_chains, r.kernel);
}

std::vector<int> parse_counts(const std::string& list) {
    std::vector<int> counts;
    size_t pos = 0;
    while (pos < list.size()) {
        size_t end = list.find(',', pos);
        if (end == std::string::npos) end = list.size();
        int c = std::atoi(list.substr(pos, end - pos).c_str());
        if (c <= 0)
            throw std::runtime_error("--chains-sweep: expected positive counts, e.g. 1024,4096");
        counts.push_back(c);
        pos = end + 1;
    }
    return counts;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"mltedit Markov-chain throughput benchmark"};
    std::string scene_path, edit_path, device_spec, resolution = "256x256", sweep;
    int max_depth = 5, repeat = 1;
    bool no_warmup = false;
    MltOptions mo;
    mo.spp = 16;
    app.add_option("scene", scene_path, "pbrt scene (S)")->required()->check(CLI::ExistingFile);
    app.add_option("--edit", edit_path, "edit file or second scene (T): adds the two-scene runs")
        ->check(CLI::ExistingFile);
    app.add_option("--resolution", resolution, "WxH (default 256x256)");
    app.add_option("--spp", mo.spp, "mutations (PT: samples) per pixel (default 16)");
    app.add_option("--maxdepth", max_depth, "maximum scattering events (default 5)");
    app.add_option("--chains", mo.chains, "Markov chains, all batches (default: run_mlt's)");
    app.add_option("--batches", mo.batches, "independent batches (default 8)");
    app.add_option("--bootstrap", mo.bootstrap, "bootstrap samples, all batches (default 100000)");
    app.add_option("--chains-sweep", sweep, "comma-separated chain counts: PSSMLT at each");
    app.add_option("--device", device_spec, "OpenCL device");
    app.add_option("--seed", mo.seed, "random seed");
    app.add_option("--repeat", repeat, "timed repetitions per run (the best is reported)");
    app.add_flag("--no-warmup", no_warmup, "time the first launch too");
    std::string rr = "off";
    app.add_option("--rr", rr,
                   "Russian roulette in the chains and the PT reference alike (default off: the "
                   "chains' per-mutation cost without it, comparable with the earlier runs in "
                   "bench/results; mltedit's default is on)")
        ->check(CLI::IsMember({"on", "off"}));
    std::string lanes = "auto";
    app.add_option("--lanes", lanes,
                   "float8 lanes for path tracing and the single-scene chains alike: auto (the "
                   "product's default: on for CPU devices), on or off")
        ->check(CLI::IsMember({"auto", "on", "off"}));
    CLI11_PARSE(app, argc, argv);
    try {
        SceneOverrides ov;
        if (std::sscanf(resolution.c_str(), "%dx%d", &ov.width, &ov.height) != 2)
            throw std::runtime_error("--resolution: expected WxH");
        ov.max_depth = max_depth;
        if (!(mo.spp > 0)) throw std::runtime_error("--spp must be positive");
        mo.russian_roulette = rr == "on";
        mo.lanes = lane_mode_from(lanes);
        const std::vector<int> sweep_counts =
            sweep.empty() ? std::vector<int>{} : parse_counts(sweep);
        const bool warmup = !no_warmup;

        SceneDesc source = load_scene(scene_path, LoadOptions{});
        Device device(device_spec);
        cl::Program program = build_kernel_program(device); // MLTEDIT_CACHE_DIR: binary cache
        HostScene host_s = prepare_scene(source, nullptr, ov);
        DeviceScene single = upload_scene(device, host_s);
        const SceneInfo& info = host_s.info;
        const uint32_t dims = MLT_NUM_DIMS_RR(info.max_depth, mo.russian_roulette);
        const double pixels = (double)info.width * info.height;
        const std::string ctx =
            context_fields(device, info, scene_path, edit_path, mo.russian_roulette);

        // (a) Path tracing at the same spp: the reference paths/s. (b) Single-scene PSSMLT.
        // (c) With --edit, the two-scene chains: step 1's difference target and step 2's pair
        // target. Each kind is warmed up once, then the --repeat rounds run every kind in turn
        // and the best (shortest) of each is reported: on a shared machine a burst of load lasts
        // seconds, and runs of one kind after another put it into one ratio's side only (run in
        // turn, the same single-scene chain read 0.68 and 1.24 x PT in one report, 2026-12-22).
        PathTraceOptions pt;
        pt.spp = std::max(1, (int)std::lround(mo.spp));
        pt.seed = mo.seed;
        pt.quiet = true;
        pt.russian_roulette = mo.russian_roulette; // like for like with the chains
        pt.lanes = mo.lanes;
        if (warmup) {
            PathTraceOptions w = pt;
            w.spp = 1;
            render_path_traced(device, program, single, w);
        }
        std::optional<DeviceScene> two;
        if (!edit_path.empty() && sweep_counts.empty()) { // the sweep runs single-scene only
            SceneDesc target = apply_edit(source, edit_path);
            two = upload_scene(device, prepare_scene(source, &target, ov));
        }
        auto chain_options = [&](uint32_t target) {
            MltOptions o = mo;
            o.target = target;
            return o;
        };
        const std::vector<uint32_t> chain_targets =
            two ? std::vector<uint32_t>{MLT_TARGET_LUMINANCE, MLT_TARGET_DIFFERENCE,
                                        MLT_TARGET_PAIR}
                : std::vector<uint32_t>{MLT_TARGET_LUMINANCE};
        auto scene_of = [&](uint32_t t) -> const DeviceScene& {
            return t == MLT_TARGET_LUMINANCE ? single : *two;
        };
        if (warmup && sweep_counts.empty())
            for (uint32_t t : chain_targets)
                warm_up_mlt(device, program, scene_of(t), chain_options(t));
        RenderedImage best;
        std::vector<MltResult> chain_best(chain_targets.size());
        for (int r = 0; r < std::max(repeat, 1); ++r) {
            pt.seed = mo.seed + (uint32_t)r;
            RenderedImage run = render_path_traced(device, program, single, pt);
            if (r == 0 || run.seconds < best.seconds) best = std::move(run);
            if (!sweep_counts.empty()) continue;
            for (size_t k = 0; k < chain_targets.size(); ++k) {
                MltOptions o = chain_options(chain_targets[k]);
                o.seed = mo.seed + (uint32_t)r;
                MltResult m = timed_mlt(device, program, scene_of(chain_targets[k]), o, false, 1);
                if (r == 0 || m.seconds_chains < chain_best[k].seconds_chains)
                    chain_best[k] = std::move(m);
            }
        }
        const double pt_rate = best.paths / best.seconds;
        fmt::print("run=pt {} spp={} paths={} paths_per_s={:.4g} rays_per_s={:.4g} "
                   "rays_per_path={:.2f} seconds={:.3f} peak_rss_mib={:.0f} kernel={}\n",
                   ctx, pt.spp, best.paths, pt_rate, best.rays / best.seconds,
                   (double)best.rays / best.paths, best.seconds, peak_rss_mib(), best.kernel);
        std::fflush(stdout);

        // Chain-count sweep: fixed total mutations, single-scene PSSMLT at each count.
        if (!sweep_counts.empty()) {
            for (int c : sweep_counts) {
                MltOptions o = mo;
                o.target = MLT_TARGET_LUMINANCE;
                o.chains = std::max(o.batches, c / o.batches * o.batches);
                if (o.chains > o.spp * pixels)
                    throw std::runtime_error(
                        fmt::format("--chains-sweep {}: more chains than mutations ({:g} x {:g})",
                                    c, o.spp, pixels));
                MltResult r = timed_mlt(device, program, single, o, warmup, repeat);
                fmt::print("run=sweep {} {} mlt_over_pt={:.3f}\n", ctx, mlt_fields(r, o.spp, dims),
                           chain_rate(r) / pt_rate);
                std::fflush(stdout);
            }
            return 0;
        }

        const MltResult& r1 = chain_best[0];
        const double mlt_over_pt = chain_rate(r1) / pt_rate;
        fmt::print("run=pssmlt {} {} mlt_over_pt={:.3f}\n", ctx, mlt_fields(r1, mo.spp, dims),
                   mlt_over_pt);
        std::fflush(stdout);
        std::string summary = fmt::format("run=summary {} mlt_over_pt={:.3f} mlt_over_pt_ok={}",
                                          ctx, mlt_over_pt, mlt_over_pt >= 0.9 ? "yes" : "no");
        if (two) {
            const double single_cost = r1.seconds_chains / r1.mutations;
            const double single_ray = r1.seconds_chains / (double)r1.stats.counts[MLT_STAT_RAYS];
            double worst = 0, worst_ray = 0;
            for (size_t k = 1; k < chain_targets.size(); ++k) {
                const MltResult& r = chain_best[k];
                const double cost = (r.seconds_chains / r.mutations) / single_cost;
                // The same per ray: the chains sample different paths, so this separates the
                // cost of evaluating two scenes from the cost of the paths they prefer.
                const double ray_cost =
                    (r.seconds_chains / (double)r.stats.counts[MLT_STAT_RAYS]) / single_ray;
                worst = std::max(worst, cost);
                worst_ray = std::max(worst_ray, ray_cost);
                fmt::print("run={} {} {} two_scene_cost={:.3f} two_scene_cost_per_ray={:.3f}\n",
                           chain_targets[k] == MLT_TARGET_PAIR ? "pair" : "difference", ctx,
                           mlt_fields(r, mo.spp, dims), cost, ray_cost);
                std::fflush(stdout);
            }
            summary += fmt::format(" two_scene_cost={:.3f} two_scene_cost_ok={}"
                                   " two_scene_cost_per_ray={:.3f} two_scene_cost_per_ray_ok={}",
                                   worst, worst <= 1.15 ? "yes" : "no", worst_ray,
                                   worst_ray <= 1.15 ? "yes" : "no");
        }
        fmt::print("{}\n", summary);
    } catch (const std::exception& e) {
        fmt::print(stderr, "bench_mlt: {}\n", e.what());
        return 1;
    }
    return 0;
}
