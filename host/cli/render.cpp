// `mltedit render SCENE`: renders a scene from scratch into an OpenEXR file with the image as
// R,G,B, its per-pixel variance of the mean as variance.R/G/B, and metadata (spp, seed, device,
// render time, scene hash), plus a PNG preview beside it.
//
// --integrator path | pssmlt renders S, or T when --edit is given. --integrator difference renders
// D = F - H directly with the two-scene chain (ALGORITHM.md §4, step 1; needs --edit): signed
// values in the EXR, a diverging blue-white-red PNG.
#include "host/cli/common_options.h"
#include "host/util/image.h"
#include "host/cl/kernel_program.h"
#include "host/render/path_tracer.h"
#include "host/render/pssmlt.h"
#include "host/render/sampling_control.h"
#include "host/upload/scene_hash.h"
#include "host/util/world.h"
#include "meshio/edit.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>

namespace mltedit::cli {
namespace {

// The |Y| that the diverging preview maps to full saturation: the 99th percentile of |Y(D)|, so
// that a few fireflies do not wash the picture out.
float diverging_scale(const std::vector<float>& rgb) {
    std::vector<float> y;
    for (size_t i = 0; i + 2 < rgb.size(); i += 3)
        y.push_back(std::fabs(pixel_luminance(rgb, i / 3)));
    if (y.empty()) return 1.0f;
    size_t k = std::min(y.size() - 1, (size_t)(0.99 * (double)y.size()));
    std::nth_element(y.begin(), y.begin() + k, y.end());
    return y[k] > 0 ? y[k] : 1.0f;
}

struct RenderCli {
    CommonOptions o;
    std::string integrator = "path", edit;
    std::string lanes = "auto";
    MltOptions mlt;
};

// S, and T when --edit is given (with its warnings and the edit's summary on stderr).
std::optional<SceneDesc> load_target(const RenderCli& c, const SceneDesc& source) {
    if (c.edit.empty()) return std::nullopt;
    SceneDesc target = apply_edit(source, c.edit, LoadOptions{c.o.lenient});
    if (!c.o.quiet) {
        for (const std::string& w : target.warnings)
            fmt::print(stderr, "{}\n", w);
        std::vector<std::string> names = edited_material_names(source, target);
        fmt::print(stderr, "edit: {}\n",
                   names.empty() ? "no material changes"
                                 : fmt::format("changes {}", fmt::join(names, ", ")));
    }
    return target;
}

RenderedImage render_image(const RenderCli& c, Device& device, const cl::Program& program,
                           const DeviceScene& scene, int spp, SamplingControl* control,
                           const std::function<void(const RenderedImage&)>& on_snapshot,
                           Image& out) {
    if (c.integrator == "path") {
        PathTraceOptions pt;
        pt.spp = spp;
        pt.seed = c.o.seed;
        pt.quiet = c.o.quiet;
        pt.russian_roulette = russian_roulette(c.o);
        pt.lanes = lane_mode_from(c.lanes);
        pt.control = control;
        pt.on_snapshot = on_snapshot;
        return render_path_traced(device, program, scene, pt);
    }
    MltOptions mo = c.mlt;
    mo.target = c.integrator == "difference" ? MLT_TARGET_DIFFERENCE : MLT_TARGET_LUMINANCE;
    mo.spp = spp;
    mo.seed = c.o.seed;
    mo.quiet = c.o.quiet;
    mo.russian_roulette = russian_roulette(c.o);
    mo.lanes = lane_mode_from(c.lanes);
    mo.control = control;
    // Under a time budget the pool must not eat the budget (quick_bootstrap_count).
    if (c.o.time_budget > 0 && mo.bootstrap <= 0)
        mo.bootstrap = quick_bootstrap_count(scene.info.width * scene.info.height);
    return render_mlt_image(device, program, scene, mo, out.metadata, on_snapshot);
}

void add_render_metadata(const RenderCli& c, const RenderedImage& img, const HostScene& host,
                         const Device& device, const SceneDesc& source, Image& out) {
    auto& md = out.metadata;
    md["mltedit:integrator"] = c.integrator;
    md["mltedit:spp"] = std::to_string(img.spp);
    md["mltedit:seed"] = std::to_string(c.o.seed);
    md["mltedit:maxdepth"] = std::to_string(host.info.max_depth);
    md["mltedit:russian_roulette"] = russian_roulette(c.o) ? "on" : "off";
    md["mltedit:device"] = device.description();
    md["mltedit:film_atomics"] = film_atomics_name(film_atomics(device)); // same bits either way
    md["mltedit:render_seconds"] = fmt::format("{:.3f}", img.seconds);
    md["mltedit:scene"] = source.path;
    if (!c.edit.empty()) md["mltedit:edit"] = c.edit;
    // The hash identifies the scene whose image this is (T for an edited path/pssmlt render),
    // so that a later re-render can check a --source image against its scene.
    if (c.integrator != "difference")
        md["mltedit:scene_hash"] = fmt::format("{:016x}", scene_hash(host));
    md["mltedit:nonfinite_samples"] = std::to_string(img.nonfinite_samples);
    if (!img.kernel.empty()) md["mltedit:kernel"] = img.kernel;
}

int run_render(const RenderCli& cli) {
    auto t_start = std::chrono::steady_clock::now();
    world::refuse_clocks(cli.o.time_budget, cli.o.progressive);
    // Under mpirun, rank 0 speaks and writes; the others render their share quietly.
    RenderCli c = cli;
    if (world::rank() != 0) c.o.quiet = true;
    const bool difference = c.integrator == "difference";
    if (difference && c.edit.empty())
        throw std::runtime_error("--integrator difference needs --edit EDIT (the scene T)");
    SceneDesc source = load_scene_verbose(c.o);
    std::string exr = output_exr_path(c.o, source);
    std::optional<SceneDesc> target = load_target(c, source);
    // path and pssmlt render one scene: T if an edit was given. difference renders both.
    const SceneDesc& single = target ? *target : source;
    HostScene host = difference ? prepare_scene(source, &*target, scene_overrides(c.o))
                                : prepare_scene(single, nullptr, scene_overrides(c.o));

    Device device(c.o.device);
    ProgramBuildStats build;
    // Only the kernels of this integrator (issue 14).
    cl::Program program = build_kernel_program(
        device, {c.integrator == "path" ? "path_tracer.cl" : "pssmlt.cl"}, &build);
    if (!c.o.quiet)
        fmt::print(stderr, "device: {}\nkernels: {} in {:.2f} s\n", device.description(),
                   build.cache_hit ? "loaded from cache" : "compiled", build.seconds);
    DeviceScene dscene = upload_scene(device, host);

    // The EXR and its preview, written together or not at all (OutputSet): the final image, and
    // with --progressive each snapshot before it (metadata mltedit:snapshot).
    auto write_outputs = [&](const RenderedImage& img, Image out, int snapshot) {
        if (world::rank() != 0) return;
        out.width = img.width;
        out.height = img.height;
        out.layers.push_back({"", img.mean});
        out.layers.push_back({"variance", img.variance});
        add_render_metadata(c, img, host, device, source, out);
        if (snapshot > 0) out.metadata["mltedit:snapshot"] = std::to_string(snapshot);
        out.metadata["mltedit:ranks"] = std::to_string(world::size());
        out.metadata["mltedit:reduced_bytes"] = std::to_string(world::reduced_bytes());
        if (c.o.time_budget > 0)
            out.metadata["mltedit:time_budget"] = fmt::format("{:g}", c.o.time_budget);
        out.half = c.o.half;
        if (snapshot == 0) warn_unrepresentable(out, exr);
        OutputSet outputs;
        write_exr(exr, out, &outputs);
        std::string png = png_path_for(exr);
        if (difference)
            write_png_diverging(png, img.mean, img.width, img.height, diverging_scale(img.mean),
                                &outputs);
        else
            write_png_srgb(png, img.mean, img.width, img.height, &outputs);
        outputs.commit_all();
    };
    Image out;
    world::fault_point();
    // The budget counts from here: the first sample (SamplingControl).
    SamplingControl control(c.o.time_budget, c.o.progressive);
    const bool controlled = c.o.time_budget > 0 || c.o.progressive > 0;
    auto on_snapshot = [&](const RenderedImage& part) {
        write_outputs(part, Image{}, control.snapshots_taken());
        if (!c.o.quiet)
            fmt::print(stderr, "snapshot {}: {} spp written to {}\n", control.snapshots_taken(),
                       part.spp, exr);
    };
    RenderedImage img = render_image(
        c, device, program, dscene, sample_ceiling(c.o, source.spp),
        controlled ? &control : nullptr,
        c.o.progressive > 0 ? std::function<void(const RenderedImage&)>(on_snapshot) : nullptr,
        out);
    if (img.nonfinite_samples > 0)
        fmt::print(stderr, "warning: {} samples were NaN or infinite and were dropped\n",
                   img.nonfinite_samples);
    write_outputs(img, out, 0);
    std::string png = png_path_for(exr);
    if (!c.o.quiet) {
        double total =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
        auto b_err = out.metadata.find("mltedit:b_relative_error");
        std::string b_note = b_err == out.metadata.end()
                                 ? ""
                                 : fmt::format(", b ±{:.2g} %", 100 * std::stod(b_err->second));
        fmt::print(stderr,
                   "wrote {} and {} ({}x{}, {} spp, render {:.2f} s, {:.3f} M paths/s{}, "
                   "total {:.2f} s{})\n",
                   exr, png, img.width, img.height, img.spp, img.seconds,
                   img.paths / img.seconds * 1e-6, b_note, total,
                   world::distributed()
                       ? fmt::format(", on {} ranks, {:.2f} MiB reduced", world::size(),
                                     world::reduced_bytes() / 1048576.0)
                       : "");
    }
    return 0;
}

} // namespace

Command add_render_command(CLI::App& app) {
    auto c = std::make_shared<RenderCli>();
    CLI::App* sub =
        app.add_subcommand("render", "Render a scene (or its edited version) from scratch");
    add_common_options(*sub, c->o);
    sub->add_option("--integrator", c->integrator,
                    "path: independent samples with next-event estimation and MIS; "
                    "pssmlt: Metropolis in primary sample space (mutations per pixel = spp); "
                    "difference: D = F - H of --edit with the two-scene chain")
        ->check(CLI::IsMember({"path", "pssmlt", "difference"}));
    sub->add_option("--lanes", c->lanes,
                    "Path tracing and pssmlt: auto (the default: on for CPU devices, off for "
                    "GPUs), on or off. On traces a pixel's samples (pssmlt: eight chains' "
                    "proposals) eight at a time and shades them in SIMD lanes; off uses one path "
                    "(chain) per work-item. Same estimate, other bits; the EXR's mltedit:kernel "
                    "says which ran")
        ->check(CLI::IsMember({"auto", "on", "off"}));
    sub->add_option("--edit", c->edit,
                    "Edit file (MakeNamedMaterial/Texture directives) or a second scene file "
                    "giving the edited scene T")
        ->check(CLI::ExistingFile);
    add_mlt_options(*sub, c->mlt);
    return [c] { return run_render(*c); };
}

} // namespace mltedit::cli
