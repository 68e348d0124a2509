// kernel_sources.h: the OpenCL C sources compiled into the binary, and their assembly into one
// program text.
//
// CMake embeds every kernels/*.cl and kernels/shared/**/*.h (cmake/embed_kernels.cmake). A program
// is assembled from entry files by expanding `#include "..."` of embedded files in place, each file
// at most once, with #line directives so that build logs name the original file and line. Setting
// MLTEDIT_KERNEL_DIR to a kernels/ folder reads the files from there instead, to iterate on kernels
// without rebuilding.
#pragma once

#include <string>
#include <vector>

namespace mltedit {

struct EmbeddedKernelFile {
    const char* name; // relative to kernels/, e.g. "shared/core/types.h"
    const char* text;
};

// Generated at build time.
const std::vector<EmbeddedKernelFile>& embedded_kernel_files();

// The program text for the given entry files (e.g. {"path_tracer.cl"}). Throws std::runtime_error
// naming the file that includes a missing one.
std::string assemble_kernel_program(const std::vector<std::string>& entry_files);

// Every embedded .cl file name, sorted.
std::vector<std::string> embedded_kernel_entry_files();

} // namespace mltedit
