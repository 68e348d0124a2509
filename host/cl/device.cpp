#include "host/cl/device.h"

#include "host/util/hash.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace mltedit {
namespace {

const char* kInstallAdvice =
    "no OpenCL device found. mltedit runs on PoCL's CPU device by default: install it with\n"
    "  sudo apt-get install pocl-opencl-icd ocl-icd-opencl-dev clinfo\n"
    "(or install your GPU vendor's OpenCL driver), then check with `clinfo -l`.";

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
}

std::string trim(std::string s) {
    while (!s.empty() && (s.back() == '\0' || std::isspace((unsigned char)s.back())))
        s.pop_back();
    return s;
}

} // namespace

const char* cl_error_name(int code) {
    switch (code) {
    case CL_DEVICE_NOT_FOUND:
        return "CL_DEVICE_NOT_FOUND";
    case CL_DEVICE_NOT_AVAILABLE:
        return "CL_DEVICE_NOT_AVAILABLE";
    case CL_COMPILER_NOT_AVAILABLE:
        return "CL_COMPILER_NOT_AVAILABLE";
    case CL_MEM_OBJECT_ALLOCATION_FAILURE:
        return "CL_MEM_OBJECT_ALLOCATION_FAILURE";
    case CL_OUT_OF_RESOURCES:
        return "CL_OUT_OF_RESOURCES";
    case CL_OUT_OF_HOST_MEMORY:
        return "CL_OUT_OF_HOST_MEMORY";
    case CL_BUILD_PROGRAM_FAILURE:
        return "CL_BUILD_PROGRAM_FAILURE";
    case CL_INVALID_VALUE:
        return "CL_INVALID_VALUE";
    case CL_INVALID_BINARY:
        return "CL_INVALID_BINARY";
    case CL_INVALID_BUILD_OPTIONS:
        return "CL_INVALID_BUILD_OPTIONS";
    case CL_INVALID_KERNEL_NAME:
        return "CL_INVALID_KERNEL_NAME";
    case CL_INVALID_KERNEL_ARGS:
        return "CL_INVALID_KERNEL_ARGS";
    case CL_INVALID_ARG_SIZE:
        return "CL_INVALID_ARG_SIZE";
    case CL_INVALID_WORK_GROUP_SIZE:
        return "CL_INVALID_WORK_GROUP_SIZE";
    case CL_INVALID_BUFFER_SIZE:
        return "CL_INVALID_BUFFER_SIZE";
    case -1001:
        return "CL_PLATFORM_NOT_FOUND_KHR";
    default:
        return "OpenCL error";
    }
}

std::vector<DeviceEntry> list_devices() {
    std::vector<cl::Platform> platforms;
    try {
        cl::Platform::get(&platforms);
    } catch (const cl::Error&) {
        throw OpenClError(kInstallAdvice);
    }
    std::vector<DeviceEntry> out;
    for (cl::Platform& p : platforms) {
        std::vector<cl::Device> devices;
        try {
            p.getDevices(CL_DEVICE_TYPE_ALL, &devices);
        } catch (const cl::Error&) {
            continue; // a platform without devices
        }
        for (cl::Device& d : devices) {
            DeviceEntry e;
            e.platform = p;
            e.device = d;
            e.platform_name = trim(p.getInfo<CL_PLATFORM_NAME>());
            e.device_name = trim(d.getInfo<CL_DEVICE_NAME>());
            e.device_version = trim(d.getInfo<CL_DEVICE_VERSION>());
            e.driver_version = trim(d.getInfo<CL_DRIVER_VERSION>());
            e.is_cpu = (d.getInfo<CL_DEVICE_TYPE>() & CL_DEVICE_TYPE_CPU) != 0;
            e.compute_units = d.getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>();
            e.global_mem = d.getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>();
            std::string ext = d.getInfo<CL_DEVICE_EXTENSIONS>();
            e.has_int64_atomics = ext.find("cl_khr_int64_base_atomics") != std::string::npos;
            out.push_back(e);
        }
    }
    if (out.empty()) throw OpenClError(kInstallAdvice);
    return out;
}

DeviceEntry select_device(const std::string& spec) {
    std::vector<DeviceEntry> all = list_devices();
    if (spec.empty()) {
        for (const DeviceEntry& e : all)
            if (e.is_cpu && lower(e.platform_name).find("portable") != std::string::npos) return e;
        return all.front();
    }
    bool numeric = std::all_of(spec.begin(), spec.end(), [](char c) { return std::isdigit(c); });
    if (numeric) {
        size_t index = std::stoul(spec);
        if (index < all.size()) return all[index];
    } else {
        for (const DeviceEntry& e : all)
            if (lower(e.platform_name + " / " + e.device_name).find(lower(spec)) !=
                std::string::npos)
                return e;
    }
    std::string msg = fmt::format("--device {}: no such OpenCL device. Devices:\n", spec);
    for (size_t i = 0; i < all.size(); ++i)
        msg += fmt::format("  [{}] {} / {}\n", i, all[i].platform_name, all[i].device_name);
    throw OpenClError(msg);
}

std::string cache_root_dir() {
    if (const char* d = std::getenv("MLTEDIT_CACHE_DIR"); d && *d) return d;
    if (const char* d = std::getenv("XDG_CACHE_HOME"); d && *d) return std::string(d) + "/mltedit";
    if (const char* d = std::getenv("HOME"); d && *d) return std::string(d) + "/.cache/mltedit";
    return (std::filesystem::temp_directory_path() / "mltedit-cache").string();
}

std::string program_cache_dir() {
    return cache_root_dir() + "/kernels";
}

Device::Device(const std::string& spec) : entry_(select_device(spec)) {
    try {
        context_ = cl::Context(entry_.device);
        queue_ = cl::CommandQueue(context_, entry_.device);
    } catch (const cl::Error& e) {
        throw OpenClError(fmt::format("{}: cannot create a context: {} ({})", description(),
                                      e.what(), cl_error_name(e.err())));
    }
}

std::string Device::description() const {
    return fmt::format("{} / {} ({} compute units)", entry_.platform_name, entry_.device_name,
                       entry_.compute_units);
}

cl::Program Device::build_program(const std::string& source, const std::string& options,
                                  ProgramBuildStats* stats) {
    auto t0 = std::chrono::steady_clock::now();
    std::string opts = "-cl-std=CL1.2 " + options;
    Fnv1a64 h;
    h.add(source).add(opts).add(entry_.platform_name).add(entry_.device_name);
    h.add(entry_.device_version).add(entry_.driver_version);
    std::string dir = program_cache_dir();
    std::string file = fmt::format("{}/{:016x}.bin", dir, h.value());
    std::vector<cl::Device> devs{entry_.device};
    ProgramBuildStats local;
    local.cache_file = file;

    cl::Program program;
    bool built = false;
    if (std::ifstream in{file, std::ios::binary}) {
        std::vector<unsigned char> bin((std::istreambuf_iterator<char>(in)), {});
        try {
            cl::Program::Binaries bins{bin};
            program = cl::Program(context_, devs, bins);
            program.build(devs, opts.c_str());
            built = true;
            local.cache_hit = true;
        } catch (const cl::Error&) {
            built = false; // stale or corrupt cache entry: rebuild from source below
        }
    }
    if (!built) {
        program = cl::Program(context_, source);
        try {
            program.build(devs, opts.c_str());
        } catch (const cl::Error& e) {
            std::string log;
            try {
                log = program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(entry_.device);
            } catch (const cl::Error&) {
            }
            throw OpenClError(fmt::format("OpenCL program build failed on {} ({}):\n{}",
                                          description(), cl_error_name(e.err()), log));
        }
        // Store the binary; a failure to cache is not an error, only a slower next start.
        try {
            std::vector<std::vector<unsigned char>> bins = program.getInfo<CL_PROGRAM_BINARIES>();
            if (!bins.empty() && !bins[0].empty()) {
                std::error_code ec;
                std::filesystem::create_directories(dir, ec);
                std::string tmp = fmt::format("{}.tmp-{}", file, ::getpid());
                std::ofstream out(tmp, std::ios::binary);
                out.write(reinterpret_cast<const char*>(bins[0].data()), bins[0].size());
                out.close();
                if (out) std::filesystem::rename(tmp, file, ec);
                if (!out || ec) std::filesystem::remove(tmp, ec);
            }
        } catch (const cl::Error&) {
        }
    }
    local.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (stats) *stats = local;
    return program;
}

} // namespace mltedit
