// `mltedit render SCENE`: renders a scene from scratch into an OpenEXR file with the image as
// R,G,B, its per-pixel variance of the mean as variance.R/G/B, and metadata (spp, seed, device,
// render time, scene hash), plus a PNG preview beside it.
//
// --integrator path | pssmlt renders S, or T when --edit is given. --integrator difference renders
// D = F - H directly with the two-scene chain (ALGORITHM.md §4, step 1; needs --edit): signed
// values in the EXR, a diverging blue-white-red PNG.
#include "host/cli/common_options.h"
#include "host/image.h"
#include "host/kernel_program.h"
#include "host/path_tracer.h"
#include "host/pssmlt.h"
#include "host/scene_hash.h"
#include "meshio/edit.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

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

} // namespace

Command add_render_command(CLI::App& app) {
    auto o = std::make_shared<CommonOptions>();
    auto integrator = std::make_shared<std::string>("path");
    auto edit = std::make_shared<std::string>();
    auto mlt = std::make_shared<MltOptions>();
    CLI::App* sub =
        app.add_subcommand("render", "Render a scene (or its edited version) from scratch");
    add_common_options(*sub, *o);
    sub->add_option("--integrator", *integrator,
                    "path: independent samples with next-event estimation and MIS; "
                    "pssmlt: Metropolis in primary sample space (mutations per pixel = spp); "
                    "difference: D = F - H of --edit with the two-scene chain")
        ->check(CLI::IsMember({"path", "pssmlt", "difference"}));
    sub->add_option("--edit", *edit,
                    "Edit file (MakeNamedMaterial/Texture directives) or a second scene file "
                    "giving the edited scene T")
        ->check(CLI::ExistingFile);
    add_mlt_options(*sub, *mlt);
    return [o, integrator, edit, mlt] {
        auto t_start = std::chrono::steady_clock::now();
        const bool difference = *integrator == "difference";
        if (difference && edit->empty())
            throw std::runtime_error("--integrator difference needs --edit EDIT (the scene T)");
        SceneDesc source = load_scene_verbose(*o);
        std::string exr = output_exr_path(*o, source);
        std::optional<SceneDesc> target;
        if (!edit->empty()) {
            target = apply_edit(source, *edit, LoadOptions{o->lenient});
            if (!o->quiet) {
                for (const std::string& w : target->warnings)
                    fmt::print(stderr, "{}\n", w);
                std::vector<std::string> names = edited_material_names(source, *target);
                fmt::print(stderr, "edit: {}\n",
                           names.empty() ? "no material changes"
                                         : fmt::format("changes {}", fmt::join(names, ", ")));
            }
        }
        // path and pssmlt render one scene: T if an edit was given. difference renders both.
        const SceneDesc& single = target ? *target : source;
        HostScene host = difference ? prepare_scene(source, &*target, scene_overrides(*o))
                                    : prepare_scene(single, nullptr, scene_overrides(*o));

        Device device(o->device);
        ProgramBuildStats build;
        cl::Program program = build_kernel_program(device, &build);
        if (!o->quiet)
            fmt::print(stderr, "device: {}\nkernels: {} in {:.2f} s\n", device.description(),
                       build.cache_hit ? "loaded from cache" : "compiled", build.seconds);
        DeviceScene dscene = upload_scene(device, host);

        RenderedImage img;
        Image out;
        const int spp = o->spp > 0 ? o->spp : source.spp;
        if (*integrator == "path") {
            PathTraceOptions pt;
            pt.spp = spp;
            pt.seed = o->seed;
            pt.quiet = o->quiet;
            img = render_path_traced(device, program, dscene, pt);
        } else {
            MltOptions mo = *mlt;
            mo.target = difference ? MLT_TARGET_DIFFERENCE : MLT_TARGET_LUMINANCE;
            mo.spp = spp;
            mo.seed = o->seed;
            mo.quiet = o->quiet;
            img = render_mlt_image(device, program, dscene, mo, out.metadata);
        }
        if (img.nonfinite_samples > 0)
            fmt::print(stderr, "warning: {} samples were NaN or infinite and were dropped\n",
                       img.nonfinite_samples);

        out.width = img.width;
        out.height = img.height;
        out.layers.push_back({"", img.mean});
        out.layers.push_back({"variance", img.variance});
        out.metadata["mltedit:integrator"] = *integrator;
        out.metadata["mltedit:spp"] = std::to_string(img.spp);
        out.metadata["mltedit:seed"] = std::to_string(o->seed);
        out.metadata["mltedit:maxdepth"] = std::to_string(host.info.max_depth);
        out.metadata["mltedit:device"] = device.description();
        out.metadata["mltedit:render_seconds"] = fmt::format("{:.3f}", img.seconds);
        out.metadata["mltedit:scene"] = source.path;
        if (!edit->empty()) out.metadata["mltedit:edit"] = *edit;
        // The hash identifies the scene whose image this is (T for an edited path/pssmlt render),
        // so that a later re-render can check a --source image against its scene.
        if (!difference)
            out.metadata["mltedit:scene_hash"] = fmt::format("{:016x}", scene_hash(host));
        out.metadata["mltedit:nonfinite_samples"] = std::to_string(img.nonfinite_samples);
        out.half = o->half;
        write_exr(exr, out);
        std::string png = png_path_for(exr);
        if (difference)
            write_png_diverging(png, img.mean, img.width, img.height, diverging_scale(img.mean));
        else
            write_png_srgb(png, img.mean, img.width, img.height);
        if (!o->quiet) {
            double total =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
            fmt::print(stderr,
                       "wrote {} and {} ({}x{}, {} spp, render {:.2f} s, {:.3f} M paths/s, "
                       "total {:.2f} s)\n",
                       exr, png, img.width, img.height, img.spp, img.seconds,
                       img.paths / img.seconds * 1e-6, total);
        }
        return 0;
    };
}

} // namespace mltedit::cli
