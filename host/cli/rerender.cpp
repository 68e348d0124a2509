// `mltedit rerender SCENE --edit EDIT`: T's image after a material edit (ALGORITHM.md §4-§5).
//
// The source image H_M of S comes from --source (an EXR written by `mltedit render`, whose
// metadata names the scene it shows) or is path traced here at --source-spp and cached under
// mltedit's cache folder, keyed by the scene's hash, resolution, maxdepth, spp and seed, so the
// next edit of the same scene reuses it. Output layers: the final image as R,G,B; cv, reuse,
// rerender, difference; weights (R,G,B = w_cv, w_reuse, w_rerender); variance (of the final,
// per channel); importance (the step-2 pixel factor of Q, in all three channels); samples
// (step-2 chain states per pixel, in all three channels).
#include "host/cli/common_options.h"
#include "host/kernel_program.h"
#include "host/path_tracer.h"
#include "host/rerender.h"
#include "host/scene_hash.h"
#include "meshio/edit.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <regex>

namespace mltedit::cli {
namespace {

struct RerenderCli {
    CommonOptions common;
    std::string edit, source, split, method = "ours", variance = "batch";
    int source_spp = 4096;
    bool force_source = false, no_shortcut = false;
    MltOptions mlt;
    NlmOptions nlm;
};

bool all_finite(const std::vector<float>& v) {
    for (float x : v)
        if (!std::isfinite(x)) return false;
    return true;
}

// The source image: read and checked, or rendered and cached.
SourceImage obtain_source(const RerenderCli& c, const HostScene& s_host, Device& device,
                          const cl::Program& program) {
    const std::string hash = fmt::format("{:016x}", scene_hash(s_host));
    const int w = (int)s_host.info.width, h = (int)s_host.info.height;
    SourceImage src;
    src.width = w;
    src.height = h;
    std::string path = c.source;
    bool rendered = false;
    if (path.empty()) {
        path = fmt::format("{}/sources/{}-{}spp-seed{}.exr", cache_root_dir(), hash, c.source_spp,
                           c.common.seed);
        if (std::filesystem::exists(path)) {
            if (!c.common.quiet) fmt::print(stderr, "source: reusing the cached render {}\n", path);
        } else {
            if (!c.common.quiet)
                fmt::print(stderr, "source: path tracing S at {} spp (cached as {})\n",
                           c.source_spp, path);
            DeviceScene ds = upload_scene(device, s_host);
            PathTraceOptions pt;
            pt.spp = c.source_spp;
            pt.seed = c.common.seed;
            pt.quiet = c.common.quiet;
            RenderedImage img = render_path_traced(device, program, ds, pt);
            Image out;
            out.width = w;
            out.height = h;
            out.layers.push_back({"", img.mean});
            out.layers.push_back({"variance", img.variance});
            out.metadata["mltedit:scene_hash"] = hash;
            out.metadata["mltedit:spp"] = std::to_string(pt.spp);
            out.metadata["mltedit:integrator"] = "path";
            std::filesystem::create_directories(std::filesystem::path(path).parent_path());
            write_exr(path, out);
            src.rgb = img.mean;
            src.variance = img.variance;
            rendered = true;
        }
    }
    if (!rendered) {
        Image img = read_exr(path);
        if (img.width != w || img.height != h)
            throw std::runtime_error(fmt::format(
                "--source {} is {}x{}, but the render is {}x{} (use --resolution to match)", path,
                img.width, img.height, w, h));
        const ImageLayer* main = img.find_layer("");
        if (!main) throw std::runtime_error(fmt::format("--source {}: no R,G,B channels", path));
        if (!all_finite(main->rgb))
            throw std::runtime_error(fmt::format("--source {} has NaN or infinite pixels", path));
        auto it = img.metadata.find("mltedit:scene_hash");
        if (!c.force_source) {
            if (it == img.metadata.end())
                throw std::runtime_error(fmt::format(
                    "--source {} was not written by `mltedit render` (no scene hash): pass "
                    "--force-source to use it anyway",
                    path));
            if (it->second != hash)
                throw std::runtime_error(fmt::format(
                    "--source {} shows another scene, resolution or maxdepth (hash {} vs {}): "
                    "pass --force-source to use it anyway",
                    path, it->second, hash));
        }
        src.rgb = main->rgb;
        if (const ImageLayer* v = img.find_layer("variance")) {
            if (!all_finite(v->rgb))
                throw std::runtime_error(
                    fmt::format("--source {}: variance layer has NaN/Inf", path));
            src.variance = v->rgb;
        } else if (!c.common.quiet) {
            fmt::print(stderr, "source: {} has no variance layer: H_M is taken as exact\n", path);
        }
    }
    return src;
}

} // namespace

Command add_rerender_command(CLI::App& app) {
    auto c = std::make_shared<RerenderCli>();
    CLI::App* sub = app.add_subcommand("rerender", "Render scene T after a material edit of S");
    add_common_options(*sub, c->common);
    add_mlt_options(*sub, c->mlt);
    sub->add_option("--edit", c->edit, "Edit file (or a second scene file) giving T")
        ->required()
        ->check(CLI::ExistingFile);
    sub->add_option("--source", c->source,
                    "High-quality render of S (from `mltedit render`); default: path trace it at "
                    "--source-spp and cache it")
        ->check(CLI::ExistingFile);
    sub->add_option("--source-spp", c->source_spp, "Samples per pixel of the source render (4096)")
        ->check(CLI::PositiveNumber);
    sub->add_flag("--force-source", c->force_source,
                  "Use a --source of unknown or different origin (a source without a variance "
                  "layer then counts as exact)");
    sub->add_option("--split", c->split,
                    "N1:N2 mutations per pixel of step 1 and step 2, adding up to --spp "
                    "(default: half and half)");
    sub->add_option("--method", c->method,
                    "ours: the paper's method; rjn16: image-space control variates with "
                    "independent samples; rjn16-mlt: the paper's baseline; pssmlt: T from scratch")
        ->check(CLI::IsMember({"ours", "rjn16", "rjn16-mlt", "pssmlt"}));
    sub->add_option("--variance", c->variance,
                    "Variance of the chains' estimates: batch (from the K batch means) or "
                    "per-sample (the paper's formula, ignoring chain correlation)")
        ->check(CLI::IsMember({"batch", "per-sample"}));
    sub->add_flag("--no-shortcut", c->no_shortcut,
                  "Run the full pipeline even when the edit changes no material");
    sub->add_option("--nlm-window", c->nlm.window_radius, "NL-means window radius (3: 7x7)")
        ->check(CLI::Range(0, 16));
    sub->add_option("--nlm-patch", c->nlm.patch_radius, "NL-means patch radius (1: 3x3)")
        ->check(CLI::Range(0, 8));
    sub->add_option("--nlm-k", c->nlm.k, "NL-means k (0.45)")->check(CLI::PositiveNumber);
    return [c] {
        auto t_start = std::chrono::steady_clock::now();
        CommonOptions& o = c->common;
        const int spp = o.spp > 0 ? o.spp : 256;
        double n1 = spp / 2, n2 = spp - spp / 2;
        if (!c->split.empty()) {
            std::smatch m;
            if (!std::regex_match(c->split, m, std::regex(R"(([0-9]+):([0-9]+))")))
                throw std::runtime_error(fmt::format("--split {}: expected N1:N2", c->split));
            n1 = std::stod(m[1]);
            n2 = std::stod(m[2]);
            if (o.spp > 0 && n1 + n2 != spp)
                throw std::runtime_error(fmt::format("--split {} adds up to {}, but --spp is {}",
                                                     c->split, n1 + n2, spp));
        }
        if (c->method == "ours" && n1 <= 0)
            throw std::runtime_error("--split with N1 = 0 is refused for --method ours: step 2's "
                                     "importance needs the step-1 difference image");
        if (n1 + n2 <= 0) throw std::runtime_error("--spp must be positive");

        SceneDesc s = load_scene_verbose(o);
        std::string exr = output_exr_path(o, s);
        SceneDesc t = apply_edit(s, c->edit, LoadOptions{o.lenient});
        if (!o.quiet)
            for (const std::string& w : t.warnings)
                fmt::print(stderr, "{}\n", w);
        std::vector<std::string> edited = edited_material_names(s, t);
        SceneOverrides ov = scene_overrides(o);
        HostScene s_host = prepare_scene(s, nullptr, ov);

        Device device(o.device);
        ProgramBuildStats build;
        cl::Program program = build_kernel_program(device, &build);
        if (!o.quiet)
            fmt::print(stderr, "device: {}\nkernels: {} in {:.2f} s\nedit: {}\n",
                       device.description(), build.cache_hit ? "loaded from cache" : "compiled",
                       build.seconds,
                       edited.empty() ? "no material changes"
                                      : fmt::format("changes {}", fmt::join(edited, ", ")));
        SourceImage src = obtain_source(*c, s_host, device, program);

        Image out;
        out.width = src.width;
        out.height = src.height;
        auto& md = out.metadata;
        md["mltedit:method"] = c->method;
        md["mltedit:variance"] = c->variance;
        md["mltedit:seed"] = std::to_string(o.seed);
        md["mltedit:split"] = fmt::format("{}:{}", n1, n2);
        md["mltedit:scene"] = s.path;
        md["mltedit:edit"] = c->edit;
        md["mltedit:device"] = device.description();
        std::string summary;
        if (edited.empty() && !c->no_shortcut) {
            if (!o.quiet)
                fmt::print(stderr, "notice: the edit changes no material: writing the source "
                                   "image (use --no-shortcut to run the pipeline anyway)\n");
            out.layers.push_back({"", src.rgb});
            if (!src.variance.empty()) out.layers.push_back({"variance", src.variance});
            md["mltedit:shortcut"] = "no material differs";
        } else if (c->method == "pssmlt") {
            HostScene t_host = prepare_scene(t, nullptr, ov);
            DeviceScene dt = upload_scene(device, t_host);
            MltOptions mo = c->mlt;
            mo.target = MLT_TARGET_LUMINANCE;
            mo.spp = n1 + n2;
            mo.seed = o.seed;
            mo.quiet = o.quiet;
            RenderedImage img = render_mlt_image(device, program, dt, mo, md);
            out.layers.push_back({"", img.mean});
            out.layers.push_back({"variance", img.variance});
            md["mltedit:seconds_pssmlt"] = fmt::format("{:.3f}", img.seconds);
        } else {
            HostScene st_host = prepare_scene(s, &t, ov);
            DeviceScene dst = upload_scene(device, st_host);
            RerenderOptions ro;
            ro.method = c->method == "ours"    ? RerenderMethod::Ours
                        : c->method == "rjn16" ? RerenderMethod::Rjn16
                                               : RerenderMethod::Rjn16Mlt;
            ro.n1 = n1;
            ro.n2 = n2;
            ro.seed = o.seed;
            ro.quiet = o.quiet;
            ro.mlt = c->mlt;
            ro.nlm = c->nlm;
            ro.variance =
                c->variance == "per-sample" ? VarianceMode::PerSample : VarianceMode::Batch;
            RerenderOutput r = rerender(device, program, dst, src, ro);
            out.layers = {{"", r.final_rgb},
                          {"cv", r.cv},
                          {"reuse", r.reuse},
                          {"rerender", r.rerender},
                          {"difference", r.difference},
                          {"weights", r.weights},
                          {"variance", r.variance},
                          {"importance", r.importance},
                          {"samples", r.samples}};
            for (auto& [k, v] : r.metadata)
                md[k] = v;
            for (auto& [stage, sec] : r.seconds) {
                md["mltedit:seconds_" + std::regex_replace(stage, std::regex(" "), "_")] =
                    fmt::format("{:.3f}", sec);
                summary += fmt::format("{}{} {:.2f} s", summary.empty() ? "" : ", ", stage, sec);
            }
            for (int p = 0; p < kBlendPathCount; ++p)
                md[std::string("mltedit:blend_") + blend_path_name((BlendPath)p)] =
                    std::to_string(r.blend_paths[p]);
        }
        out.half = o.half;
        write_exr(exr, out);
        std::string png = png_path_for(exr);
        write_png_srgb(png, out.layers[0].rgb, out.width, out.height);
        if (!o.quiet) {
            double total =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
            fmt::print(stderr, "wrote {} and {} ({}x{}, {} {}:{}{}{}, total {:.2f} s)\n", exr, png,
                       out.width, out.height, c->method, n1, n2, summary.empty() ? "" : "; ",
                       summary, total);
        }
        return 0;
    };
}

} // namespace mltedit::cli
