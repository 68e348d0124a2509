// `mltedit rerender SCENE --edit EDIT`: T's image after a material edit (ALGORITHM.md §4-§5).
//
// The source image H_M of S comes from --source (an EXR written by `mltedit render`, whose
// metadata names the scene it shows) or is path traced at --source-spp and cached
// (host/rerender/source_image.h). --method picks one of the methods of
// host/rerender/rerender_methods.h. Output layers: the final image as R,G,B; cv, reuse, rerender,
// difference; weights (R,G,B = w_cv, w_reuse, w_rerender); variance (of the final, per channel);
// importance (the step-2 pixel factor of Q, in all three channels); samples (step-2 chain states
// per pixel, in all three channels). pssmlt writes the final image and its variance only.
#include "host/cli/rerender_cli.h"
#include "host/cl/kernel_program.h"
#include "host/render/sampling_control.h"
#include "host/rerender/rerender_methods.h"
#include "host/rerender/source_image.h"
#include "host/util/world.h"
#include "meshio/edit.h"

#include <fmt/format.h>

#include <chrono>
#include <limits>
#include <regex>

namespace mltedit::cli {


void add_rerender_options(CLI::App& sub, RerenderCli& c) {
    sub.add_option("--edit", c.edit, "Edit file (or a second scene file) giving T")
        ->required()
        ->check(CLI::ExistingFile);
    sub.add_option("--source", c.source,
                   "High-quality render of S (from `mltedit render`); default: path trace it at "
                   "--source-spp and cache it")
        ->check(CLI::ExistingFile);
    sub.add_option("--source-spp", c.source_spp, "Samples per pixel of the source render (4096)")
        ->check(whole_number(1, std::numeric_limits<int>::max()));
    sub.add_flag("--force-source", c.force_source,
                 "Use a --source of unknown or different origin (a source without a variance "
                 "layer then counts as exact)");
    sub.add_option("--split", c.split,
                   "N1:N2 mutations per pixel of step 1 and step 2, adding up to --spp "
                   "(default: half and half)");
    sub.add_option("--method", c.method, rerender_methods_help())
        ->check(CLI::IsMember(rerender_method_names()));
    sub.add_option("--variance", c.variance,
                   "Variance of the chains' estimates: batch (from the K batch means) or "
                   "per-sample (the paper's formula, ignoring chain correlation)")
        ->check(CLI::IsMember({"batch", "per-sample"}));
    sub.add_flag("--no-shortcut", c.no_shortcut,
                 "Run the full pipeline even when the edit changes no material");
    sub.add_option("--nlm-window", c.nlm.window_radius, "NL-means window radius (3: 7x7)")
        ->check(CLI::Range(0, 16));
    sub.add_option("--nlm-patch", c.nlm.patch_radius, "NL-means patch radius (1: 3x3)")
        ->check(CLI::Range(0, 8));
    sub.add_option("--nlm-k", c.nlm.k, "NL-means k (0.45)")->check(finite_number(false));
    sub.add_option("--importance-noise", c.importance_noise,
                   "Ours: step 2's pixel factor adds K x the source's standard error to Y|D~| "
                   "(default 0: off)")
        ->check(finite_number(true));
    sub.add_option("--importance-relative", c.importance_relative,
                   "Ours: step 2's pixel factor divided by the source's brightness Y(H) + K x its "
                   "mean, so that noise is spent by relative error (default 0.5; 0: absolute)")
        ->check(finite_number(true));
}

// N1 and N2 from --split and --spp (default 256, half and half), checked against the method.
std::pair<double, double> split_of(const RerenderCli& c, const RerenderMethodInfo& method) {
    const CommonOptions& o = c.common;
    const int spp = o.spp > 0 ? o.spp : 256;
    double n1 = spp / 2, n2 = spp - spp / 2;
    if (!c.split.empty()) {
        std::smatch m;
        if (!std::regex_match(c.split, m, std::regex(R"(([0-9]+):([0-9]+))")))
            throw std::runtime_error(fmt::format("--split {}: expected N1:N2", c.split));
        n1 = std::stod(m[1]);
        n2 = std::stod(m[2]);
        if (o.spp > 0 && n1 + n2 != spp)
            throw std::runtime_error(
                fmt::format("--split {} adds up to {}, but --spp is {}", c.split, n1 + n2, spp));
    }
    if (method.needs_n1 && n1 <= 0 && c.split.empty())
        throw std::runtime_error(fmt::format(
            "--spp {} is too few for --method {}: the default split (half and half) leaves step "
            "1 no samples, and step 2's importance needs its difference image; use --spp 2 or "
            "more",
            spp, method.name));
    if (method.needs_n1 && n1 <= 0)
        throw std::runtime_error(fmt::format("--split with N1 = 0 is refused for --method {}: "
                                             "step 2's importance needs the step-1 difference "
                                             "image",
                                             method.name));
    if (n1 + n2 <= 0) throw std::runtime_error("--spp must be positive");
    // Under --time without --spp the split is a ratio: ceilings it does not reach in practice.
    if (o.time_budget > 0 && o.spp <= 0) {
        const double scale = kTimedSampleCeiling / (n1 + n2);
        n1 *= scale;
        n2 *= scale;
    }
    return {n1, n2};
}

RerenderOptions rerender_options(const RerenderCli& c, const RerenderMethodInfo& method, double n1,
                                 double n2) {
    RerenderOptions ro;
    ro.method = method.id;
    ro.n1 = n1;
    ro.n2 = n2;
    ro.seed = c.common.seed;
    ro.quiet = c.common.quiet;
    ro.mlt = c.mlt;
    ro.mlt.russian_roulette = russian_roulette(c.common);
    ro.rr_paths = russian_roulette(c.common);
    ro.nlm = c.nlm;
    ro.variance = c.variance == "per-sample" ? VarianceMode::PerSample : VarianceMode::Batch;
    ro.importance_noise = c.importance_noise;
    ro.importance_relative = c.importance_relative;
    return ro;
}

SourceRequest source_request(const RerenderCli& c) {
    SourceRequest r;
    r.path = c.source;
    r.spp = c.source_spp;
    r.seed = c.common.seed;
    r.force = c.force_source;
    r.russian_roulette = russian_roulette(c.common);
    r.quiet = c.common.quiet;
    return r;
}

// Writes the re-render's layers and metadata into `out`; returns the stage-time summary.
std::string take_output(const RerenderOutput& r, Image& out) {
    out.layers = rerender_layers(r);
    for (const auto& [key, value] : r.metadata)
        out.metadata[key] = value;
    std::string summary;
    for (const auto& [stage, sec] : r.seconds)
        summary += fmt::format("{}{} {:.2f} s", summary.empty() ? "" : ", ", stage, sec);
    // b's relative standard error of each chain that ran (ALGORITHM.md §3.1).
    for (const char* step : {"step1_", "step2_", ""}) {
        auto it = r.metadata.find(fmt::format("mltedit:{}b_relative_error", step));
        if (it != r.metadata.end())
            summary += fmt::format("{}{}b ±{:.2g} %", summary.empty() ? "" : ", ",
                                   *step ? fmt::format("step {} ", step[4]) : "",
                                   100 * std::stod(it->second));
    }
    return summary;
}

// The mutations (samples) per pixel each step reached, as "N1:N2" (mltedit:split under a time
// budget), from the method's metadata: rjn16 and pssmlt count as one step ("N:0"), rjn16-mlt's
// chain as step 2 ("0:N").
std::string reached_split(const RerenderOutput& r) {
    auto get = [&](const char* key, double fallback) {
        auto it = r.metadata.find(key);
        return it == r.metadata.end() ? fallback : std::stod(it->second);
    };
    double total = get("mltedit:rjn16_spp", get("mltedit:pssmlt_spp", -1));
    if (total >= 0) return fmt::format("{:.4g}:0", total);
    double r1 = get("mltedit:step1_spp", 0), r2 = get("mltedit:step2_spp", 0);
    return fmt::format("{:.4g}:{:.4g}", r1, r2);
}

namespace {

// "N1:N2 spp" reached so far, for a snapshot's line.
std::string reached_summary(const RerenderOutput& r) {
    return fmt::format("{} spp", reached_split(r));
}

} // namespace

EditedScene load_edit(const RerenderCli& c) {
    EditedScene e;
    e.s = load_scene_verbose(c.common);
    e.exr = output_exr_path(c.common, e.s);
    e.t = apply_edit(e.s, c.edit, LoadOptions{c.common.lenient});
    if (!c.common.quiet)
        for (const std::string& w : e.t.warnings)
            fmt::print(stderr, "{}\n", w);
    e.edited = edited_material_names(e.s, e.t);
    return e;
}

void add_run_metadata(const RerenderCli& c, double n1, double n2, const EditedScene& e,
                      const Device& device, Image& out) {
    auto& md = out.metadata;
    md["mltedit:method"] = c.method;
    md["mltedit:variance"] = c.variance;
    md["mltedit:seed"] = std::to_string(c.common.seed);
    md["mltedit:split"] = fmt::format("{}:{}", n1, n2);
    if (c.method == "ours") { // step 2's pixel factor (RerenderOptions), to reproduce the render
        md["mltedit:importance_relative"] = fmt::format("{}", c.importance_relative);
        md["mltedit:importance_noise"] = fmt::format("{}", c.importance_noise);
    }
    md["mltedit:scene"] = e.s.path;
    md["mltedit:edit"] = c.edit;
    md["mltedit:device"] = device.description();
    md["mltedit:film_atomics"] = film_atomics_name(film_atomics(device)); // same bits either way
}

// An edit that changes no material: the source image itself.
void take_source(const RerenderCli& c, const SourceImage& src, Image& out) {
    if (!c.common.quiet)
        fmt::print(stderr, "notice: the edit changes no material: writing the source "
                           "image (use --no-shortcut to run the pipeline anyway)\n");
    out.layers.push_back({"", src.rgb});
    if (!src.variance.empty()) out.layers.push_back({"variance", src.variance});
    out.metadata["mltedit:shortcut"] = "no material differs";
}

namespace {

int run_rerender(const RerenderCli& cli) {
    auto t_start = std::chrono::steady_clock::now();
    world::refuse_clocks(cli.common.time_budget, cli.common.progressive);
    // Under mpirun, rank 0 speaks and writes; the others render their share quietly.
    RerenderCli c = cli;
    if (world::rank() != 0) c.common.quiet = true;
    const CommonOptions& o = c.common;
    const RerenderMethodInfo& method = *find_rerender_method(c.method);
    const auto [n1, n2] = split_of(c, method);
    EditedScene e = load_edit(c);
    SceneOverrides ov = scene_overrides(o);
    HostScene s_host = prepare_scene(e.s, nullptr, ov);

    Device device(o.device);
    ProgramBuildStats build;
    // Only the kernels this run needs (issue 14); the path tracer for a source to render.
    std::vector<std::string> kernel_files = method.kernel_files;
    if (c.source.empty()) kernel_files.push_back("path_tracer.cl");
    cl::Program program = build_kernel_program(device, kernel_files, &build);
    if (!o.quiet)
        fmt::print(stderr, "device: {}\nkernels: {} in {:.2f} s\nedit: {}\n", device.description(),
                   build.cache_hit ? "loaded from cache" : "compiled", build.seconds,
                   e.edited.empty() ? "no material changes"
                                    : fmt::format("changes {}", fmt::join(e.edited, ", ")));
    SourceImage src = obtain_source_image(device, program, s_host, source_request(c));

    Image out;
    out.width = src.width;
    out.height = src.height;
    add_run_metadata(c, n1, n2, e, device, out);
    const std::string png = png_path_for(e.exr);
    // The EXR and its preview appear together or not at all (OutputSet): the final image, and
    // with --progressive each snapshot before it.
    auto write_outputs = [&](const Image& image) {
        if (world::rank() != 0) return;
        OutputSet outputs;
        write_exr(e.exr, image, &outputs);
        write_png_srgb(png, image.layers[0].rgb, image.width, image.height, &outputs);
        outputs.commit_all();
    };
    std::string summary;
    if (e.edited.empty() && !c.no_shortcut) {
        take_source(c, src, out);
    } else {
        HostScene host = method.scenes == MethodScenes::SourceAndTarget
                             ? prepare_scene(e.s, &e.t, ov)
                             : prepare_scene(e.t, nullptr, ov);
        DeviceScene scene = upload_scene(device, host);
        RerenderOptions ro = rerender_options(c, method, n1, n2);
        world::fault_point();
        // The budget counts from here: the first sample (SamplingControl).
        SamplingControl control(o.time_budget, o.progressive);
        if (o.time_budget > 0 || o.progressive > 0) ro.control = &control;
        // Under a time budget the pools must not eat the budget (quick_bootstrap_count).
        if (o.time_budget > 0 && ro.mlt.bootstrap <= 0)
            ro.mlt.bootstrap = quick_bootstrap_count(scene.info.width * scene.info.height);
        if (o.progressive > 0)
            ro.on_snapshot = [&](const RerenderOutput& part) {
                Image snap = out;
                take_output(part, snap);
                snap.metadata["mltedit:snapshot"] = std::to_string(control.snapshots_taken());
                snap.half = o.half;
                write_outputs(snap);
                if (!o.quiet)
                    fmt::print(stderr, "snapshot {}: {} written to {}\n",
                               control.snapshots_taken(), reached_summary(part), e.exr);
            };
        RerenderOutput result = rerender(device, program, scene, src, ro);
        if (o.time_budget > 0) {
            out.metadata["mltedit:time_budget"] = fmt::format("{:g}", o.time_budget);
            out.metadata["mltedit:split"] = reached_split(result);
        }
        summary = take_output(result, out);
    }
    out.half = o.half;
    out.metadata["mltedit:ranks"] = std::to_string(world::size());
    out.metadata["mltedit:reduced_bytes"] = std::to_string(world::reduced_bytes());
    warn_unrepresentable(out, e.exr);
    write_outputs(out);
    if (!o.quiet) {
        double total =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
        // The split reached (under --time) or the one asked for.
        fmt::print(stderr, "wrote {} and {} ({}x{}, {} {}{}{}, total {:.2f} s{})\n", e.exr, png,
                   out.width, out.height, c.method, out.metadata["mltedit:split"],
                   summary.empty() ? "" : "; ", summary, total,
                   world::distributed()
                       ? fmt::format(", on {} ranks, {:.2f} MiB reduced", world::size(),
                                     world::reduced_bytes() / 1048576.0)
                       : "");
    }
    return 0;
}

} // namespace

Command add_rerender_command(CLI::App& app) {
    auto c = std::make_shared<RerenderCli>();
    CLI::App* sub = app.add_subcommand("rerender", "Render scene T after a material edit of S");
    add_common_options(*sub, c->common);
    add_mlt_options(*sub, c->mlt);
    add_rerender_options(*sub, *c);
    return [c] { return run_rerender(*c); };
}

} // namespace mltedit::cli
