// kernel_program.h: the one OpenCL program holding every kernel of kernels/*.cl.
#pragma once

#include "host/cl/device.h"

namespace mltedit {

// Builds (or loads from the binary cache) the program of all embedded .cl files.
cl::Program build_kernel_program(Device& device, ProgramBuildStats* stats = nullptr);

// Runs a 1D kernel over `n` work-items, rounding the global size up to a multiple of 64 (kernels
// check their bounds), and waits. Failures name the kernel and the device.
void run_kernel_1d(Device& device, cl::Kernel& kernel, size_t n);

} // namespace mltedit
