#include "host/rerender/source_image.h"
#include "host/util/world.h"

#include "host/cl/kernel_sources.h"
#include "host/render/path_tracer.h"
#include "host/util/hash.h"
#include "host/upload/scene_hash.h"
#include "meshio/image_io.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace mltedit {
namespace {

bool all_finite(const std::vector<float>& v) {
    for (float x : v)
        if (!std::isfinite(x)) return false;
    return true;
}

// Path traces S at the request's spp and seed and writes it, with its variance and the scene hash
// that identifies it, to the cache file `path`.
SourceImage render_and_cache(Device& device, const cl::Program& program, const HostScene& s_host,
                             const SourceRequest& r, const std::string& hash,
                             const std::string& path) {
    DeviceScene ds = upload_scene(device, s_host);
    PathTraceOptions pt;
    pt.spp = r.spp;
    pt.seed = r.seed;
    pt.russian_roulette = r.russian_roulette;
    pt.quiet = r.quiet;
    RenderedImage img = render_path_traced(device, program, ds, pt);
    Image out;
    out.width = img.width;
    out.height = img.height;
    out.layers.push_back({"", img.mean});
    out.layers.push_back({"variance", img.variance});
    out.metadata["mltedit:scene_hash"] = hash;
    out.metadata["mltedit:spp"] = std::to_string(pt.spp);
    out.metadata["mltedit:integrator"] = "path";
    out.metadata["mltedit:russian_roulette"] = r.russian_roulette ? "on" : "off";
    // Rank 0 caches it; under mpirun every rank already holds the gathered image.
    if (world::rank() == 0) {
        std::filesystem::create_directories(std::filesystem::path(path).parent_path());
        write_exr(path, out);
    }
    SourceImage src;
    src.width = img.width;
    src.height = img.height;
    src.rgb = img.mean;
    src.variance = img.variance;
    return src;
}

// Unless forced, the file must name the scene it shows, and that must be S.
void check_origin(const Image& img, const std::string& path, const std::string& hash) {
    auto it = img.metadata.find("mltedit:scene_hash");
    if (it == img.metadata.end())
        throw std::runtime_error(
            fmt::format("--source {} was not written by `mltedit render` (no scene hash): pass "
                        "--force-source to use it anyway",
                        path));
    if (it->second != hash)
        throw std::runtime_error(
            fmt::format("--source {} shows another scene, resolution or maxdepth (hash {} vs {}): "
                        "pass --force-source to use it anyway",
                        path, it->second, hash));
}

SourceImage read_and_check(const std::string& path, int w, int h, const std::string& hash,
                           const SourceRequest& r) {
    Image img = read_image_file(path);
    if (img.width != w || img.height != h)
        throw std::runtime_error(
            fmt::format("--source {} is {}x{}, but the render is {}x{} (use --resolution to match)",
                        path, img.width, img.height, w, h));
    const ImageLayer* main = img.find_layer("");
    if (!main) throw std::runtime_error(fmt::format("--source {}: no R,G,B channels", path));
    if (!all_finite(main->rgb))
        throw std::runtime_error(fmt::format("--source {} has NaN or infinite pixels", path));
    if (!r.force) check_origin(img, path, hash);
    SourceImage src;
    src.width = w;
    src.height = h;
    src.rgb = main->rgb;
    if (const ImageLayer* v = img.find_layer("variance")) {
        if (!all_finite(v->rgb))
            throw std::runtime_error(fmt::format("--source {}: variance layer has NaN/Inf", path));
        src.variance = v->rgb;
    } else if (!r.quiet) {
        fmt::print(stderr, "source: {} has no variance layer: H_M is taken as exact\n", path);
    }
    return src;
}

// What else decides a source render's bits besides the scene, spp, seed and roulette: the path
// tracer's kernel text and the device that ran it. Part of the cache's file name, so that a
// cached render is reused only where rendering again would give the same bits: after an upgrade
// changed the kernels, or on another device, the rerender is the one a cold cache would give (a
// stale entry is not wrong, only another sample, but "same seed, same image" then failed).
uint64_t renderer_hash(const Device& device) {
    const DeviceEntry& e = device.entry();
    Fnv1a64 h;
    h.add(assemble_kernel_program({"path_tracer.cl"}));
    h.add(e.platform_name).add(e.device_name).add(e.device_version).add(e.driver_version);
    return h.value();
}

} // namespace

SourceImage obtain_source_image(Device& device, const cl::Program& program, const HostScene& s_host,
                                const SourceRequest& r) {
    const std::string hash = fmt::format("{:016x}", scene_hash(s_host));
    const int w = (int)s_host.info.width, h = (int)s_host.info.height;
    if (!r.path.empty()) return read_and_check(r.path, w, h, hash, r);
    // Russian roulette changes the bits, not what is estimated: its renders get their own name;
    // so do those of other kernels or devices (renderer_hash).
    const std::string path =
        fmt::format("{}/sources/{}-{}spp-seed{}{}-k{:016x}.exr", cache_root_dir(), hash, r.spp,
                    r.seed, r.russian_roulette ? "-rr" : "", renderer_hash(device));
    if (!std::filesystem::exists(path)) {
        if (!r.quiet)
            fmt::print(stderr, "source: path tracing S at {} spp (cached as {})\n", r.spp, path);
        return render_and_cache(device, program, s_host, r, hash, path);
    }
    // A cached render is read back and checked like a --source file. One that cannot be read
    // (truncated, overwritten, NaN pixels, another scene's hash) is the cache's fault, not the
    // user's: it is rendered again and replaced, with a warning, instead of failing every rerender
    // until someone deletes it by hand (issue 13).
    try {
        SourceImage src = read_and_check(path, w, h, hash, r);
        if (!r.quiet) fmt::print(stderr, "source: reusing the cached render {}\n", path);
        return src;
    } catch (const std::exception& e) {
        fmt::print(stderr, "warning: the cached source render is unusable ({}); rendering it again\n",
                   e.what());
    }
    if (!r.quiet)
        fmt::print(stderr, "source: path tracing S at {} spp (cached as {})\n", r.spp, path);
    return render_and_cache(device, program, s_host, r, hash, path);
}

} // namespace mltedit
