// KernelArgs (host/cl/kernel_args.h) sets a kernel's arguments in declaration order and refuses,
// naming the kernel and the parameter, an argument of the wrong type, out of order, or one too
// many or too few. A tiny program of its own keeps the test apart from the renderer's kernels.
#include "host/cl/kernel_args.h"
#include "host/cl/kernel_program.h"
#include "tests/support/render_harness.h"
#include "tests/support/run_cli.h"

#include <catch2/catch.hpp>

#include <cstdlib>

using namespace mltedit;

namespace {

// PtPass as types.h declares it, so the struct's type name is checked too.
const char* const kProbeSource = R"CL(
typedef struct { uint seed, sample_begin, samples, pad; } PtPass;
__kernel void probe(PtPass pass, __global const float* in, __global uint* out, int n) {
    if (get_global_id(0) == 0) out[0] = pass.seed + (uint)in[0] + (uint)n;
}
)CL";

struct Probe {
    Device& device = test::test_device();
    ProgramBuildStats stats;
    cl::Program program = device.build_program(kProbeSource, "-cl-kernel-arg-info", &stats);
    cl::Kernel kernel{program, "probe"};
    float two = 2.0f;
    cl::Buffer in{device.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, sizeof(float), &two};
    cl::Buffer out{device.context(), CL_MEM_WRITE_ONLY, sizeof(uint32_t)};
    PtPass pass{40u, 0u, 0u, 0u, 0u, 0u};
};

} // namespace

TEST_CASE("PoCL reports the declared type names that KernelArgs compares", "[kernel_args]") {
    Probe p;
    const char* expected[] = {"PtPass", "float*", "uint*", "int"};
    for (cl_uint i = 0; i < 4; ++i) {
        std::string name = p.kernel.getArgInfo<CL_KERNEL_ARG_TYPE_NAME>(i);
        while (!name.empty() && name.back() == '\0')
            name.pop_back();
        INFO("argument " << i << " reported as '" << name << "'");
        CHECK(name == expected[i]);
    }
}

TEST_CASE("the arguments in declaration order pass and reach the kernel", "[kernel_args]") {
    Probe p;
    KernelArgs args(p.kernel);
    args.value(p.pass).buffer<float>(p.in).buffer<uint32_t>(p.out);
    const size_t n_arg = args.index_of_next();
    args.value<int32_t>(1).done();
    args.reset<int32_t>(n_arg, 0);
    run_kernel_1d(p.device, p.kernel, 1);
    uint32_t result = 0;
    p.device.queue().enqueueReadBuffer(p.out, CL_TRUE, 0, sizeof(result), &result);
    CHECK(result == 42u);
}

TEST_CASE("an argument out of order names the kernel and the parameter", "[kernel_args]") {
    Probe p;
    KernelArgs args(p.kernel);
    CHECK_THROWS_MATCHES(args.buffer<float>(p.in), OpenClError,
                         Catch::Message("kernel probe: argument 0 (pass): declared PtPass, but the "
                                        "host passes float*"));
    Probe q;
    KernelArgs swapped(q.kernel);
    swapped.value(q.pass);
    CHECK_THROWS_MATCHES(swapped.buffer<uint32_t>(q.out), OpenClError,
                         Catch::Message("kernel probe: argument 1 (in): declared float*, but the "
                                        "host passes uint*"));
}

TEST_CASE("an argument of the wrong type names the kernel and the parameter", "[kernel_args]") {
    Probe p;
    KernelArgs args(p.kernel);
    args.value(p.pass).buffer<float>(p.in).buffer<uint32_t>(p.out);
    CHECK_THROWS_MATCHES(args.value<uint32_t>(1u), OpenClError,
                         Catch::Message("kernel probe: argument 3 (n): declared int, but the host "
                                        "passes uint"));
    CHECK_THROWS_MATCHES(args.reset<float>(1, 0.0f), OpenClError,
                         Catch::Message("kernel probe: argument 1 (in): declared float*, but the "
                                        "host passes float"));
    CHECK_THROWS_MATCHES(args.reset<int32_t>(3, 0), OpenClError,
                         Catch::Message("kernel probe: argument 3 (n): reset before it was set"));
}

TEST_CASE("too few or too many arguments name the kernel", "[kernel_args]") {
    Probe p;
    KernelArgs few(p.kernel);
    few.value(p.pass).buffer<float>(p.in);
    CHECK_THROWS_MATCHES(few.done(), OpenClError,
                         Catch::Message("kernel probe: the host sets 2 arguments, the kernel "
                                        "declares 4 (from out on)"));

    Probe q;
    KernelArgs many(q.kernel);
    many.value(q.pass).buffer<float>(q.in).buffer<uint32_t>(q.out).value<int32_t>(1);
    CHECK_THROWS_MATCHES(many.value<int32_t>(2), OpenClError,
                         Catch::Message("kernel probe: argument 4: the kernel has only 4 "
                                        "parameters, the host passes more"));
    CHECK_NOTHROW(many.done());
}

TEST_CASE("a program from the binary cache is checked as strictly", "[kernel_args]") {
    // The renderer's kernels come from the cache on every run after the first; the type names
    // must survive the binary round trip, or the check would quietly fall back to the count.
    test::TempDir cache;
    const char* outer = std::getenv("MLTEDIT_CACHE_DIR");
    const std::string saved = outer ? outer : "";
    ::setenv("MLTEDIT_CACHE_DIR", cache.str("c").c_str(), 1);
    Probe built, cached;
    if (outer)
        ::setenv("MLTEDIT_CACHE_DIR", saved.c_str(), 1);
    else
        ::unsetenv("MLTEDIT_CACHE_DIR");
    CHECK_FALSE(built.stats.cache_hit);
    REQUIRE(cached.stats.cache_hit);
    KernelArgs args(cached.kernel);
    CHECK_THROWS_MATCHES(args.buffer<float>(cached.in), OpenClError,
                         Catch::Message("kernel probe: argument 0 (pass): declared PtPass, but the "
                                        "host passes float*"));
}
