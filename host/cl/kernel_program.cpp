#include "host/cl/kernel_program.h"

#include "host/cl/kernel_sources.h"

#include <fmt/format.h>

namespace mltedit {

cl::Program build_kernel_program(Device& device, ProgramBuildStats* stats) {
    std::string source = assemble_kernel_program(embedded_kernel_entry_files());
    // -cl-kernel-arg-info: KernelArgs checks each argument against the declared type names.
    return device.build_program(source, "-cl-kernel-arg-info", stats);
}

void run_kernel_1d(Device& device, cl::Kernel& kernel, size_t n) {
    size_t global = (n + 63) / 64 * 64;
    try {
        device.queue().enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(global),
                                            cl::NullRange);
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
