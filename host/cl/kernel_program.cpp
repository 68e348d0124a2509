#include "host/cl/kernel_program.h"

#include "host/cl/kernel_sources.h"

#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>

namespace mltedit {

FilmAtomics film_atomics(const Device& device) {
    const char* env = std::getenv("MLTEDIT_ATOMICS");
    const std::string mode = env && *env ? env : "auto";
    const bool has = device.entry().has_int64_atomics;
    if (mode == "auto") return has ? FilmAtomics::Int64 : FilmAtomics::Split32;
    if (mode == "split32") return FilmAtomics::Split32;
    if (mode == "int64") {
        if (!has)
            throw OpenClError(fmt::format(
                "{}: the device lacks cl_khr_int64_base_atomics, needed by pssmlt.cl with "
                "MLTEDIT_ATOMICS=int64 (unset it: the two-32-bit-add fallback gives the same "
                "image)",
                device.description()));
        return FilmAtomics::Int64;
    }
    throw OpenClError(
        fmt::format("MLTEDIT_ATOMICS={}: expected auto, int64 or split32", mode));
}

const char* film_atomics_name(FilmAtomics a) {
    return a == FilmAtomics::Int64 ? "int64" : "split32";
}

cl::Program build_kernel_program(Device& device, const std::vector<std::string>& files,
                                 ProgramBuildStats* stats) {
    const std::vector<std::string> entries = files.empty() ? embedded_kernel_entry_files() : files;
    // Every kernel is OpenCL C 1.2 (-cl-std=CL1.2); an OpenCL 1.1 device cannot build any.
    const std::string c_version = device.entry().c_version; // "OpenCL C 1.2 ..."
    int major = 0, minor = 0;
    if (std::sscanf(c_version.c_str(), "OpenCL C %d.%d", &major, &minor) != 2 ||
        major * 10 + minor < 12)
        throw OpenClError(fmt::format("{}: the device lacks OpenCL C 1.2 (it has '{}'), needed by "
                                      "{}",
                                      device.description(), c_version, fmt::join(entries, ", ")));
    std::string source = assemble_kernel_program(entries);
    // -cl-kernel-arg-info: KernelArgs checks each argument against the declared type names.
    std::string options = "-cl-kernel-arg-info";
    if (film_atomics(device) == FilmAtomics::Split32) options += " -DMLT_SPLIT_ATOMICS=1";
    return device.build_program(source, options, stats);
}

void run_kernel_1d(Device& device, cl::Kernel& kernel, size_t n) {
    size_t global = (n + 63) / 64 * 64;
    try {
        // A fixed work-group size of 64 where the kernel allows it. Left to the implementation,
        // PoCL picks one from the global size's divisors and compiles the kernel anew, 0.5-5 s,
        // for each new choice: a bootstrap of another size, or a time budget's first launch,
        // would pay for a compile. Every kernel's work-items are independent, so the size does
        // not change a bit of the result.
        const size_t wg =
            kernel.getWorkGroupInfo<CL_KERNEL_WORK_GROUP_SIZE>(device.entry().device);
        const cl::NDRange local = wg >= 64 ? cl::NDRange(64) : cl::NullRange;
        device.queue().enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(global), local);
        device.queue().finish();
    } catch (const cl::Error& e) {
        std::string name = "?";
        try {
            name = kernel.getInfo<CL_KERNEL_FUNCTION_NAME>();
        } catch (const cl::Error&) {
        }
        throw OpenClError(fmt::format("kernel {} failed on {}: {} ({})", name, device.description(),
                                      e.what(), cl_error_name(e.err())));
    }
}

} // namespace mltedit
