// kernel_program.h: the OpenCL programs of kernels/*.cl, built per command from the files it runs
// (issue 14): a feature one kernel needs no longer blocks the others.
#pragma once

#include "host/cl/device.h"

#include <string>
#include <vector>

namespace mltedit {

// How the chains' 64-bit fixed-point films are accumulated (mlt_chain.h, mlt_atomic_add64).
enum class FilmAtomics {
    Int64,   // cl_khr_int64_base_atomics
    Split32, // two 32-bit atomic adds and a carry: the same bits, on any OpenCL 1.2 device
};

// MLTEDIT_ATOMICS=auto (or unset): Int64 where the device has the extension, else Split32;
// "int64" or "split32" forces one. Throws OpenClError for an unknown value, or for "int64" on a
// device without the extension ("the device lacks ..., needed by ...").
FilmAtomics film_atomics(const Device& device);
const char* film_atomics_name(FilmAtomics a); // "int64", "split32"

// Builds (or loads from the binary cache) the program of the given kernels/*.cl files, e.g.
// {"path_tracer.cl"}; empty = every embedded .cl file (tests and benchmarks). Checks first that
// the device has what they need (OpenCL C 1.2), naming what it lacks and which file needs it.
cl::Program build_kernel_program(Device& device, const std::vector<std::string>& files,
                                 ProgramBuildStats* stats = nullptr);
inline cl::Program build_kernel_program(Device& device, ProgramBuildStats* stats = nullptr) {
    return build_kernel_program(device, {}, stats);
}

// Runs a 1D kernel over `n` work-items, rounding the global size up to a multiple of 64 (kernels
// check their bounds), and waits. Failures name the kernel and the device.
void run_kernel_1d(Device& device, cl::Kernel& kernel, size_t n);

} // namespace mltedit
