// test_kernel_cache.cpp: the program-binary cache (host/cl/device.cpp) never hands a damaged entry
// to the driver. Before its header existed, a truncated .bin crashed PoCL (SIGSEGV, or an
// assertion in pocl_binary_deserialize) on this run and every later one (issue 13). Each damaged
// entry must be noticed, rebuilt from source, replaced by a good one, and the program must work.
#include "host/cl/device.h"
#include "tests/support/render_harness.h"
#include "tests/support/run_cli.h"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

using namespace mltedit;

namespace {

const char* const kSource = "__kernel void seven(__global int* out) { out[get_global_id(0)] = 7; }";

std::vector<char> read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::vector<char>((std::istreambuf_iterator<char>(in)), {});
}

void write_file(const std::string& path, const std::vector<char>& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), (std::streamsize)bytes.size());
}

// Builds kSource through the cache and runs it: every element must be 7.
ProgramBuildStats build_and_run() {
    Device& device = test::test_device();
    ProgramBuildStats stats;
    cl::Program program = device.build_program(kSource, "", &stats);
    cl::Kernel k(program, "seven");
    cl::Buffer out(device.context(), CL_MEM_READ_WRITE, 16 * sizeof(cl_int));
    k.setArg(0, out);
    device.queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(16));
    std::vector<cl_int> host(16, 0);
    device.queue().enqueueReadBuffer(out, CL_TRUE, 0, 16 * sizeof(cl_int), host.data());
    for (cl_int v : host)
        REQUIRE(v == 7);
    return stats;
}

// MLTEDIT_CACHE_DIR pointed at a scratch folder for the test's lifetime.
struct ScratchCache {
    test::TempDir dir;
    std::string saved;
    bool had = false;
    ScratchCache() {
        if (const char* outer = std::getenv("MLTEDIT_CACHE_DIR")) had = true, saved = outer;
        ::setenv("MLTEDIT_CACHE_DIR", dir.str("cache").c_str(), 1);
    }
    ~ScratchCache() {
        if (had)
            ::setenv("MLTEDIT_CACHE_DIR", saved.c_str(), 1);
        else
            ::unsetenv("MLTEDIT_CACHE_DIR");
    }
};

} // namespace

TEST_CASE("a damaged kernel-cache entry is rebuilt and replaced, never handed to the driver",
          "[kernel_cache]") {
    ScratchCache scratch;
    ProgramBuildStats first = build_and_run();
    REQUIRE_FALSE(first.cache_hit);
    REQUIRE(std::filesystem::exists(first.cache_file));
    const std::vector<char> good = read_file(first.cache_file);
    REQUIRE(good.size() > 64);
    CHECK(build_and_run().cache_hit); // a good entry is used

    std::mt19937 rng(13);
    struct Damage {
        std::string name;
        std::vector<char> bytes;
    };
    std::vector<Damage> damages;
    for (size_t n : {size_t(0), size_t(16), size_t(31), size_t(32), size_t(100), good.size() / 2,
                     good.size() - 1})
        damages.push_back({"truncated to " + std::to_string(n) + " bytes",
                           std::vector<char>(good.begin(), good.begin() + (long)n)});
    std::vector<char> garbage(good.size());
    for (char& c : garbage)
        c = (char)(rng() & 0xff);
    damages.push_back({"random bytes of the right size", garbage});
    std::vector<char> flipped = good;
    flipped[good.size() / 2] ^= 0x10;
    damages.push_back({"one bit flipped in the binary", flipped});
    std::vector<char> longer = good;
    longer.push_back('x');
    damages.push_back({"one byte appended", longer});
    std::vector<char> headerless(good.begin() + 32, good.end()); // a binary of the old format
    damages.push_back({"the binary without its header", headerless});

    for (const Damage& d : damages) {
        INFO(d.name);
        write_file(first.cache_file, d.bytes);
        ProgramBuildStats rebuilt = build_and_run(); // no crash, and the program works
        CHECK_FALSE(rebuilt.cache_hit);
        CHECK(build_and_run().cache_hit); // and the entry was replaced by a good one
    }
}
