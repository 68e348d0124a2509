// bench_pathtrace: path-tracing throughput (paths/s, rays/s), peak memory and kernel compile time
// (cold and from the binary cache) for one scene, on one OpenCL device.
//
//   build/bench_pathtrace SCENE [--resolution WxH] [--spp N] [--maxdepth N] [--device D] [--repeat
//   R] [--edit EDIT]
//
// Prints one line of key=value figures with the device and thread count, for bench/README.md's
// table (bench/run_throughput.py runs the standard cases).
#include "host/cl/device.h"
#include "host/cl/kernel_program.h"
#include "host/render/path_tracer.h"
#include "host/upload/scene_setup.h"
#include "meshio/edit.h"
#include "meshio/scene_desc.h"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sys/resource.h>
#include <thread>
#include <unistd.h>

using namespace mltedit;

int main(int argc, char** argv) {
    CLI::App app{"mltedit path-tracing throughput benchmark"};
    std::string scene_path, device_spec, resolution = "256x256";
    int spp = 16, max_depth = 5, repeat = 3;
    std::string rr = "on", lanes = "on";
    bool lenient = false;
    app.add_option("scene", scene_path, "pbrt scene")->required()->check(CLI::ExistingFile);
    app.add_option("--resolution", resolution, "WxH");
    app.add_option("--spp", spp, "samples per pixel per repetition");
    app.add_option("--maxdepth", max_depth, "maximum scattering events");
    app.add_option("--device", device_spec, "OpenCL device");
    app.add_option("--repeat", repeat, "repetitions (the best is reported)");
    app.add_option("--rr", rr, "Russian roulette (the product's default for path tracing: on)")
        ->check(CLI::IsMember({"on", "off"}));
    app.add_option("--lanes", lanes,
                   "the lane kernels where the scene allows (the product's default: on), or "
                   "render_pt always (off)")
        ->check(CLI::IsMember({"on", "off"}));
    app.add_flag("--lenient", lenient, "downgrade unsupported scene features to warnings");
    std::string edit;
    app.add_option("--edit", edit, "render the scene with this edit applied (T)")
        ->check(CLI::ExistingFile);
    CLI11_PARSE(app, argc, argv);
    try {
        SceneOverrides ov;
        if (std::sscanf(resolution.c_str(), "%dx%d", &ov.width, &ov.height) != 2)
            throw std::runtime_error("--resolution: expected WxH");
        ov.max_depth = max_depth;
        SceneDesc scene = load_scene(scene_path, LoadOptions{lenient});
        if (!edit.empty()) scene = apply_edit(scene, edit, LoadOptions{lenient});
        HostScene host = prepare_scene(scene, nullptr, ov);
        Device device(device_spec);

        // Cold compile into an empty cache folder, then the cached load.
        std::string cache = (std::filesystem::temp_directory_path() /
                             ("mltedit-bench-cache-" + std::to_string(::getpid())))
                                .string();
        ::setenv("MLTEDIT_CACHE_DIR", cache.c_str(), 1);
        ProgramBuildStats cold, warm;
        build_kernel_program(device, &cold);
        cl::Program program = build_kernel_program(device, &warm);
        std::filesystem::remove_all(cache);

        DeviceScene dscene = upload_scene(device, host);
        PathTraceOptions opt;
        opt.spp = spp;
        opt.quiet = true;
        opt.russian_roulette = rr == "on";
        opt.lanes = lane_mode_from(lanes);
        RenderedImage img; // the fastest repetition
        for (int r = 0; r < std::max(repeat, 1); ++r) {
            opt.seed = (uint32_t)r;
            RenderedImage run = render_path_traced(device, program, dscene, opt);
            if (r == 0 || run.seconds < img.seconds) img = std::move(run);
        }
        const double best = img.seconds;
        rusage ru{};
        getrusage(RUSAGE_SELF, &ru);
        const char* pocl_threads = std::getenv("POCL_MAX_PTHREAD_COUNT");
        fmt::print("scene={} resolution={}x{} maxdepth={} rr={} kernel={} spp={} "
                   "triangles+spheres={} device=\"{}\" compute_units={} host_threads={} "
                   "pocl_max_threads={} "
                   "paths_per_s={:.4g} rays_per_s={:.4g} rays_per_path={:.2f} seconds={:.3f} "
                   "peak_rss_mib={:.0f} compile_cold_s={:.2f} compile_cached_s={:.3f}\n",
                   scene_path, img.width, img.height, host.info.max_depth, rr, img.kernel, spp,
                   host.geometry.prims.size(), device.description(), device.entry().compute_units,
                   std::thread::hardware_concurrency(), pocl_threads ? pocl_threads : "default",
                   img.paths / best, img.rays / best, (double)img.rays / img.paths, best,
                   ru.ru_maxrss / 1024.0, cold.seconds, warm.seconds);
    } catch (const std::exception& e) {
        fmt::print(stderr, "bench_pathtrace: {}\n", e.what());
        return 1;
    }
    return 0;
}
