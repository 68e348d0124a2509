// bench_wavefront: issue 12's feasibility probe of SIMD across rays (bench/wavefront/wavefront.cl).
// --shade paths8: eight whole paths per work-item, their rays traced lane by lane with the
// product's traversal and their vertices shaded in float8 lanes. --shade simd8 and scalar: the
// same path tracing split into wavefront stages over structure-of-arrays state, the shade stage
// in float8 lanes or in scalar work-items, timed per stage. Not product code: it supports the
// Cornell boxes' features only (untextured diffuse materials, isotropic rough conductors in the
// float8 forms, triangle area lights of equal power, shading normals equal to the face's) and
// refuses other scenes; bench/ab_wavefront.sh times it against bench_pathtrace, one thread each.
//
//   build/bench_wavefront SCENE [--resolution WxH] [--spp N] [--maxdepth N]
//                         [--shade paths8|simd8|scalar] [--paths-per-pixel K] [--repeat R]
//                         [--device D] [--kernels FILE] [--edit EDIT]
//
// Prints one line of key=value figures: paths/s of the fastest repetition, rays per path, the
// seconds of each stage in it (paths8: all in shade_s), and the image mean (to compare with
// `mltedit render --rr off`).
#include "host/cl/device.h"
#include "host/cl/kernel_args.h"
#include "host/cl/kernel_program.h"
#include "host/cl/kernel_sources.h"
#include "host/upload/scene_setup.h"
#include "meshio/edit.h"
#include "meshio/scene_desc.h"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

using namespace mltedit;

namespace {

constexpr int kStateFields = 26; // WF_FIELDS in wavefront.cl

// The probe's source: the product headers it includes (as assemble_kernel_program expands
// them), then its own lines.
std::string probe_source(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(fmt::format("cannot read the probe's kernels {}", path));
    std::vector<std::string> headers;
    std::string line, body = fmt::format("#line 1 \"{}\"\n", path);
    const std::string prefix = "#include \"kernels/";
    while (std::getline(in, line)) {
        if (line.compare(0, prefix.size(), prefix) == 0) {
            headers.push_back(line.substr(prefix.size(), line.rfind('"') - prefix.size()));
            body += "\n"; // keeps the line numbers
        } else {
            body += line + "\n";
        }
    }
    return assemble_kernel_program(headers) + body;
}

// What wavefront.cl handles; anything else is refused by name. Returns whether the scene has a
// conductor (the shade stage is compiled with the material types the scene has).
bool check_supported(const HostScene& host) {
    if (host.info.num_lights == 0 || host.info.infinite_light >= 0)
        throw std::runtime_error("the probe needs triangle area lights and no infinite light");
    for (const Light& l : host.lights)
        if (l.type != MLT_LIGHT_AREA || l.shape != MLT_AREA_TRIANGLE ||
            l.select_prob != host.lights[0].select_prob)
            throw std::runtime_error("the probe supports triangle area lights of equal power only");
    bool has_conductor = false;
    for (const Material& m : host.materials_s) {
        has_conductor |= m.type == MLT_MAT_CONDUCTOR;
        const bool diffuse = m.type == MLT_MAT_DIFFUSE && m.tex_reflectance == 0;
        const bool rough_conductor = m.type == MLT_MAT_CONDUCTOR && m.tex_alpha_x == 0 &&
                                     m.tex_alpha_y == 0 && m.alpha_x == m.alpha_y &&
                                     m.alpha_x >= MLT_SMOOTH_ALPHA;
        if (!diffuse && !rough_conductor)
            throw std::runtime_error("the probe supports untextured diffuse materials and "
                                     "isotropic rough conductors only");
    }
    // Shading normals are ignored, so they must be the face's own (a flat mesh's).
    const auto& v = host.geometry.vertices;
    for (const Primitive& p : host.geometry.prims) {
        if (p.kind != MLT_PRIM_TRIANGLE)
            throw std::runtime_error("the probe supports triangles only");
        if (!(p.flags & MLT_PRIM_HAS_NORMALS)) continue;
        const float* a = v[p.v0].p;
        const float* b = v[p.v1].p;
        const float* c = v[p.v2].p;
        const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        const double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        const double ng[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                              e1[0] * e2[1] - e1[1] * e2[0]};
        const double lg = std::sqrt(ng[0] * ng[0] + ng[1] * ng[1] + ng[2] * ng[2]);
        for (uint32_t k : {p.v0, p.v1, p.v2}) {
            const float* n = v[k].n;
            const double ln = std::sqrt((double)n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            const double c = (ng[0] * n[0] + ng[1] * n[1] + ng[2] * n[2]) / (lg * ln);
            if (!(std::fabs(c) > 1.0 - 1e-6))
                throw std::runtime_error(
                    "the probe supports triangles whose shading normals are the face normal only");
        }
    }
    return has_conductor;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"mltedit wavefront probe (issue 12)"};
    std::string scene_path, device_spec, resolution = "256x256", shade = "simd8";
    std::string kernel_file = std::string(MLTEDIT_BENCH_DIR) + "/wavefront/wavefront.cl";
    int spp = 16, max_depth = 5, repeat = 3, per_pixel = 1;
    app.add_option("scene", scene_path, "pbrt scene")->required()->check(CLI::ExistingFile);
    app.add_option("--resolution", resolution, "WxH");
    app.add_option("--spp", spp, "samples per pixel per repetition");
    app.add_option("--maxdepth", max_depth, "maximum scattering events");
    app.add_option("--shade", shade,
                   "the shade stage: float8 lanes, scalar work-items, or float8 lanes with all "
                   "stages of 8 paths in one work-item (no wavefront)")
        ->check(CLI::IsMember({"simd8", "scalar", "paths8"}));
    app.add_option("--paths-per-pixel", per_pixel, "paths of a pixel in flight in one wave")
        ->check(CLI::Range(1, 64));
    bool pixel_major = false;
    app.add_flag("--pixel-major", pixel_major,
                 "a pixel's paths of a wave side by side (eight lanes: eight of its samples)");
    app.add_option("--repeat", repeat, "repetitions (the fastest is reported)");
    app.add_option("--device", device_spec, "OpenCL device");
    app.add_option("--kernels", kernel_file, "the probe's kernel file");
    std::string edit;
    app.add_option("--edit", edit, "render the scene with this edit applied (T)")
        ->check(CLI::ExistingFile);
    CLI11_PARSE(app, argc, argv);
    try {
        SceneOverrides ov;
        if (std::sscanf(resolution.c_str(), "%dx%d", &ov.width, &ov.height) != 2)
            throw std::runtime_error("--resolution: expected WxH");
        ov.max_depth = max_depth;
        if (spp % per_pixel != 0)
            throw std::runtime_error("--spp must be a multiple of --paths-per-pixel");
        SceneDesc desc = load_scene(scene_path, LoadOptions{false});
        if (!edit.empty()) desc = apply_edit(desc, edit, LoadOptions{false});
        HostScene host = prepare_scene(desc, nullptr, ov);
        const bool has_conductor = check_supported(host);
        if (has_conductor && shade == "scalar")
            throw std::runtime_error("--shade scalar supports diffuse materials only");
        const uint32_t pixels = host.info.width * host.info.height;
        const uint32_t n = pixels * (uint32_t)per_pixel;
        if (n % 8 != 0) throw std::runtime_error("the probe needs a multiple of 8 paths per wave");

        Device device(device_spec);
        cl::Program program = device.build_program(
            probe_source(kernel_file),
            fmt::format("-cl-kernel-arg-info -DWF_K={}u -DWF_CONDUCTOR={}{}", per_pixel,
                        has_conductor ? 1 : 0, pixel_major ? " -DWF_PIXEL_MAJOR" : ""),
            nullptr);
        DeviceScene ds = upload_scene(device, host);
        const cl::Context& ctx = device.context();
        cl::Buffer state(ctx, CL_MEM_READ_WRITE, (size_t)n * kStateFields * sizeof(float));
        cl::Buffer prim_hit(ctx, CL_MEM_READ_WRITE, n * sizeof(uint32_t));
        cl::Buffer flags(ctx, CL_MEM_READ_WRITE, n * sizeof(uint32_t));
        cl::Buffer rays(ctx, CL_MEM_READ_WRITE, n * sizeof(uint32_t));
        cl::Buffer image(ctx, CL_MEM_READ_WRITE, (size_t)n * 3 * sizeof(float));

        cl::Kernel kg(program, "wf_generate"), ke(program, "wf_extend"), ko(program, "wf_shadow"),
            ka(program, "wf_accumulate"), ks(program, shade == "scalar" ? "wf_shade" : "wf_shade8"),
            kp(program, "wf_paths8");
        KernelArgs ag(kg);
        ag.scene(ds);
        const size_t sample_arg = ag.index_of_next() + 1;
        ag.value<uint32_t>(0).value<uint32_t>(0).value<uint32_t>(n).buffer<float>(state);
        ag.buffer<uint32_t>(prim_hit).buffer<uint32_t>(flags).done();
        KernelArgs ae(ke);
        ae.scene(ds).value<uint32_t>(n).buffer<float>(state).buffer<uint32_t>(prim_hit);
        ae.buffer<uint32_t>(flags).buffer<uint32_t>(rays).done();
        KernelArgs ao(ko);
        ao.scene(ds).value<uint32_t>(n).buffer<float>(state).buffer<uint32_t>(flags);
        ao.buffer<uint32_t>(rays).done();
        KernelArgs aa(ka);
        aa.value<uint32_t>(n).buffer<float>(state).buffer<float>(image).done();
        KernelArgs as(ks);
        as.buffer<Primitive>(ds.prims).buffer<Vertex>(ds.verts).buffer<Light>(ds.lights);
        as.buffer<Material>(ds.materials_s).value<uint32_t>(host.info.num_lights);
        as.value<uint32_t>(0); // seed
        const size_t shade_sample_arg = as.index_of_next();
        as.value<uint32_t>(0).value<uint32_t>(0).value<uint32_t>(host.info.max_depth);
        as.value<uint32_t>(n).buffer<float>(state).buffer<uint32_t>(prim_hit);
        as.buffer<uint32_t>(flags).done();

        KernelArgs ap(kp);
        ap.scene(ds);
        const size_t paths_sample_arg = ap.index_of_next() + 1;
        ap.value<uint32_t>(0).value<uint32_t>(0).value<uint32_t>(n).buffer<float>(state);
        ap.buffer<uint32_t>(prim_hit).buffer<uint32_t>(flags).buffer<uint32_t>(rays);
        ap.buffer<float>(image).done();

        double best = 0, stage_best[4] = {0, 0, 0, 0};
        for (int rep = 0; rep < std::max(repeat, 1); ++rep) {
            device.queue().enqueueFillBuffer(image, 0.0f, 0, (size_t)n * 3 * sizeof(float));
            device.queue().enqueueFillBuffer(rays, 0u, 0, n * sizeof(uint32_t));
            device.queue().finish();
            double stage[4] = {0, 0, 0, 0}; // generate + accumulate, extend, shade, shadow
            auto timed = [&](int slot, auto&& launch) {
                auto t = std::chrono::steady_clock::now();
                launch();
                stage[slot] +=
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
            };
            auto t0 = std::chrono::steady_clock::now();
            for (int s = 0; s < spp; s += per_pixel) {
                if (shade == "paths8") {
                    ap.reset(paths_sample_arg, (uint32_t)s);
                    timed(2, [&] { run_kernel_1d(device, kp, n / 8); });
                    continue;
                }
                ag.reset(sample_arg, (uint32_t)s);
                as.reset(shade_sample_arg, (uint32_t)s);
                timed(0, [&] { run_kernel_1d(device, kg, n); });
                for (uint32_t b = 0; b <= host.info.max_depth; ++b) {
                    as.reset(shade_sample_arg + 1, b);
                    timed(1, [&] { run_kernel_1d(device, ke, n); });
                    timed(2, [&] { run_kernel_1d(device, ks, shade == "scalar" ? n : n / 8); });
                    timed(3, [&] { run_kernel_1d(device, ko, n); });
                }
                timed(0, [&] { run_kernel_1d(device, ka, n); });
            }
            const double sec =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            if (rep == 0 || sec < best) {
                best = sec;
                std::copy(stage, stage + 4, stage_best);
            }
        }
        std::vector<float> img((size_t)n * 3);
        std::vector<uint32_t> ray_count(n);
        device.queue().enqueueReadBuffer(image, CL_TRUE, 0, img.size() * sizeof(float), img.data());
        device.queue().enqueueReadBuffer(rays, CL_TRUE, 0, ray_count.size() * sizeof(uint32_t),
                                         ray_count.data());
        double mean[3] = {0, 0, 0}, total_rays = 0;
        for (size_t i = 0; i < n; ++i) {
            for (int c = 0; c < 3; ++c)
                mean[c] += img[3 * i + c];
            total_rays += ray_count[i];
        }
        const double paths = (double)pixels * spp;
        const char* pocl_threads = std::getenv("POCL_MAX_PTHREAD_COUNT");
        fmt::print("scene={} resolution={}x{} maxdepth={} spp={} shade={} paths_per_pixel={} "
                   "device=\"{}\" compute_units={} host_threads={} pocl_max_threads={} "
                   "paths_per_s={:.4g} rays_per_path={:.2f} seconds={:.3f} generate_s={:.3f} "
                   "extend_s={:.3f} shade_s={:.3f} shadow_s={:.3f} mean={:.6f},{:.6f},{:.6f}\n",
                   scene_path, host.info.width, host.info.height, host.info.max_depth, spp, shade,
                   per_pixel, device.description(), device.entry().compute_units,
                   std::thread::hardware_concurrency(), pocl_threads ? pocl_threads : "default",
                   paths / best, total_rays / paths, best, stage_best[0], stage_best[1],
                   stage_best[2], stage_best[3], mean[0] / paths, mean[1] / paths, mean[2] / paths);
    } catch (const std::exception& e) {
        fmt::print(stderr, "bench_wavefront: {}\n", e.what());
        return 1;
    }
    return 0;
}
