// The kernels build on the default OpenCL device (PoCL in CI) without warnings, agree with the
// host on every shared struct's size, come from the binary cache on a second build, and a broken
// kernel fails with its build log.
#include "host/cl/device.h"
#include "host/cl/kernel_args.h"
#include "host/cl/kernel_program.h"
#include "host/cl/kernel_sources.h"
#include "host/upload/layout.h"
#include "tests/support/run_cli.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cctype>
#include <cstdlib>

using namespace mltedit;

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
}

} // namespace

TEST_CASE("kernel sources assemble with includes expanded once and #line markers", "[kernels]") {
    std::vector<std::string> entries = embedded_kernel_entry_files();
    REQUIRE(std::find(entries.begin(), entries.end(), "path_tracer.cl") != entries.end());
    std::string src = assemble_kernel_program(entries);
    CHECK(src.find("#line 1 \"shared/core/types.h\"") != std::string::npos);
    // Each header is inlined once, however many files include it.
    size_t first = src.find("#line 1 \"shared/core/compat.h\"");
    REQUIRE(first != std::string::npos);
    CHECK(src.find("#line 1 \"shared/core/compat.h\"", first + 1) == std::string::npos);
    CHECK(src.find("#include \"") == std::string::npos);
    CHECK_THROWS_WITH(assemble_kernel_program({"no_such_file.cl"}),
                      Catch::Contains("no_such_file.cl"));
}

TEST_CASE("every kernel builds on the default device without warnings", "[kernels]") {
    test::TempDir cache;
    ::setenv("MLTEDIT_CACHE_DIR", cache.str("c").c_str(), 1);
    Device device("");
    ProgramBuildStats first, second;
    cl::Program program = build_kernel_program(device, &first);
    CHECK_FALSE(first.cache_hit);
    std::string log = program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(device.entry().device);
    INFO("build log: " << log);
    CHECK(lower(log).find("warning") == std::string::npos);
    CHECK(lower(log).find("error") == std::string::npos);

    // The second build of the same source on the same device comes from the cache.
    cl::Program again = build_kernel_program(device, &second);
    CHECK(second.cache_hit);
    CHECK(second.cache_file == first.cache_file);
    // And it works: the cached binary runs the struct-size kernel below just as well.
    for (cl::Program* p : {&program, &again}) {
        cl::Buffer out(device.context(), CL_MEM_WRITE_ONLY, 64 * sizeof(uint32_t));
        cl::Kernel k(*p, "struct_sizes");
        KernelArgs(k).buffer<uint32_t>(out).done();
        run_kernel_1d(device, k, 1);
        std::vector<uint32_t> sizes(64);
        device.queue().enqueueReadBuffer(out, CL_TRUE, 0, 64 * sizeof(uint32_t), sizes.data());
        std::vector<StructSize> host = host_struct_sizes();
        for (size_t i = 0; i < host.size(); ++i) {
            INFO(host[i].name);
            CHECK(sizes[i] == host[i].size);
        }
    }
    ::unsetenv("MLTEDIT_CACHE_DIR");
}

TEST_CASE("a kernel that does not compile fails with its build log", "[kernels]") {
    test::TempDir cache;
    ::setenv("MLTEDIT_CACHE_DIR", cache.str("c").c_str(), 1);
    Device device("");
    std::string src = "#line 1 \"broken.cl\"\n__kernel void k(__global float* x) { x[0] = y; }\n";
    try {
        device.build_program(src, "");
        FAIL("the broken kernel built");
    } catch (const OpenClError& e) {
        std::string msg = e.what();
        CHECK_THAT(msg, Catch::Contains("build failed"));
        CHECK_THAT(msg, Catch::Contains("broken.cl"));
        CHECK_THAT(msg, Catch::Contains("y"));
    }
    ::unsetenv("MLTEDIT_CACHE_DIR");
}

TEST_CASE("device selection: default, by index, by name, and a clear error", "[device]") {
    std::vector<DeviceEntry> all = list_devices();
    REQUIRE_FALSE(all.empty());
    CHECK(select_device("0").device.get() == all[0].device.get());
    CHECK(select_device(all[0].device_name.substr(0, 4)).device.get() != nullptr);
    CHECK_THROWS_WITH(select_device("no-such-device-xyz"), Catch::Contains("[0]"));
    CHECK_THROWS_WITH(select_device("999"), Catch::Contains("no such OpenCL device"));
}
