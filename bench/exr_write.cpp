// bench_exr_write: time to write an image as mltedit writes its EXR output (write_exr: float or
// half channels, ZIP), on one thread and on OpenEXR's pool of --threads (default: one per
// hardware thread). The pixels come from an existing EXR, say a rerender's output with its nine
// layers, because how well they compress decides the work: noise compresses worse than a
// smooth image.
//
//   build/bench_exr_write FILE.exr [--threads N] [--repeat R] [--half]
//
// Prints one line of key=value figures: the best of R writes at each thread count.
#include "meshio/image_io.h"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <thread>

using namespace mltedit;

namespace {

double best_write_seconds(const Image& img, const std::string& path, int threads, int repeat) {
    set_exr_threads(threads);
    double best = 1e30;
    for (int r = 0; r < repeat; ++r) {
        auto t0 = std::chrono::steady_clock::now();
        write_exr(path, img);
        best = std::min(
            best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return best;
}

} // namespace

int main(int argc, char** argv) {
    CLI::App app{"mltedit EXR output benchmark"};
    std::string file;
    int threads = (int)std::max(1u, std::thread::hardware_concurrency()), repeat = 5;
    bool half = false;
    app.add_option("file", file, "EXR whose layers are written")
        ->required()
        ->check(CLI::ExistingFile);
    app.add_option("--threads", threads, "OpenEXR pool threads of the second figure")
        ->check(CLI::Range(1, 256));
    app.add_option("--repeat", repeat, "writes per thread count (the best is reported)")
        ->check(CLI::Range(1, 1000));
    app.add_flag("--half", half, "16-bit half channels, as mltedit --half writes");
    CLI11_PARSE(app, argc, argv);
    try {
        Image img = read_exr(file);
        img.half = half;
        namespace fs = std::filesystem;
        const fs::path dir =
            fs::temp_directory_path() /
            fmt::format("mltedit-bench-exr-{}",
                        std::chrono::steady_clock::now().time_since_epoch().count());
        fs::create_directories(dir);
        const std::string out = (dir / "out.exr").string();
        const double one = best_write_seconds(img, out, 1, repeat);
        const double many = best_write_seconds(img, out, threads, repeat);
        const auto bytes = fs::file_size(out);
        fs::remove_all(dir);
        const double raw = (double)img.layers.size() * 3 * img.width * img.height * (half ? 2 : 4);
        fmt::print("file={} resolution={}x{} channels={} half={} raw_mib={:.2f} file_mib={:.2f} "
                   "host_threads={} seconds_1_thread={:.4f} threads={} seconds={:.4f} "
                   "speedup={:.2f}\n",
                   file, img.width, img.height, 3 * img.layers.size(), half ? 1 : 0,
                   raw / (1 << 20), bytes / double(1 << 20), std::thread::hardware_concurrency(),
                   one, threads, many, one / many);
    } catch (const std::exception& e) {
        fmt::print(stderr, "bench_exr_write: {}\n", e.what());
        return 1;
    }
    return 0;
}
