// device.h: OpenCL platform and device selection, context and queue, program build with an
// on-disk binary cache.
//
// Default device: the first PoCL CPU device, else the first device of any platform. --device takes
// an index from `mltedit devices` or a case-insensitive substring of "platform / device".
#pragma once

#include <CL/opencl.hpp>

#include <stdexcept>
#include <string>
#include <vector>

namespace mltedit {

// An OpenCL failure, with the device it happened on and, for build failures, the build log.
class OpenClError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

struct DeviceEntry {
    cl::Platform platform;
    cl::Device device;
    std::string platform_name;
    std::string device_name;
    std::string device_version;
    std::string c_version; // CL_DEVICE_OPENCL_C_VERSION, e.g. "OpenCL C 1.2 pocl"
    std::string driver_version;
    bool is_cpu = false;
    unsigned compute_units = 0;
    unsigned long long global_mem = 0;
    unsigned long long max_alloc = 0; // CL_DEVICE_MAX_MEM_ALLOC_SIZE: the largest one buffer
    bool has_int64_atomics = false;
    // Mesa's llvmpipe (under rusticl or clover) silently ends every loop of a kernel invocation
    // once 65535 loop iterations have run in it, all loops together (gallivm's loop limiter,
    // LP_MAX_TGSI_LOOP_ITERATIONS): a chain launch of 256 mutations stopped after about 70, and
    // the image came out dark (issue 14). 0: no such limit. The drivers size their launches by
    // work_per_invocation.
    unsigned loop_iteration_limit = 0;
};

// At most `wanted` units of work (samples, mutations) per work-item and launch, fewer where the
// device limits loop iterations: each unit traces `traces` paths of up to max_depth + 1 segments,
// budgeted at 1024 loop iterations a segment (BVH traversal, leaves, the bounce and dimension
// loops). Never below 1.
unsigned work_per_invocation(const DeviceEntry& device, unsigned wanted, unsigned max_depth,
                             unsigned traces);

// Every device of every platform. Throws OpenClError (with install advice) if there is none.
std::vector<DeviceEntry> list_devices();

// Picks a device by spec ("" = default). Throws OpenClError listing the devices if nothing matches.
DeviceEntry select_device(const std::string& spec);

struct ProgramBuildStats {
    bool cache_hit = false;
    double seconds = 0; // wall time of load-or-build
    std::string cache_file;
};

class Device {
  public:
    explicit Device(const std::string& spec);

    const DeviceEntry& entry() const { return entry_; }
    const cl::Context& context() const { return context_; }
    cl::CommandQueue& queue() { return queue_; }
    std::string description() const; // "platform / device (N compute units)"

    // Builds `source` with "-cl-std=CL1.2" plus `options`, through the binary cache at
    // program_cache_dir() keyed by a hash of source, options, platform, device and driver.
    // A build failure throws OpenClError with the full build log.
    cl::Program build_program(const std::string& source, const std::string& options,
                              ProgramBuildStats* stats = nullptr);

  private:
    DeviceEntry entry_;
    cl::Context context_;
    cl::CommandQueue queue_;
};

// mltedit's cache folder: $MLTEDIT_CACHE_DIR, else $XDG_CACHE_HOME/mltedit, else
// $HOME/.cache/mltedit. Program binaries live in its "kernels" folder, source images in "sources".
std::string cache_root_dir();
std::string program_cache_dir();

// Human-readable name of an OpenCL error code.
const char* cl_error_name(int code);

} // namespace mltedit
