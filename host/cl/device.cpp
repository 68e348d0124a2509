#include "host/cl/device.h"

#include "host/util/hash.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstring>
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
            e.c_version = trim(d.getInfo<CL_DEVICE_OPENCL_C_VERSION>());
            e.driver_version = trim(d.getInfo<CL_DRIVER_VERSION>());
            e.is_cpu = (d.getInfo<CL_DEVICE_TYPE>() & CL_DEVICE_TYPE_CPU) != 0;
            e.compute_units = d.getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>();
            e.global_mem = d.getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>();
            e.max_alloc = d.getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>();
            std::string ext = d.getInfo<CL_DEVICE_EXTENSIONS>();
            e.has_int64_atomics = ext.find("cl_khr_int64_base_atomics") != std::string::npos;
            if (e.device_name.find("llvmpipe") != std::string::npos) e.loop_iteration_limit = 65535;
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

namespace {

// A kernel-cache entry is a 32-byte header and the driver's binary: the magic "MLTEDITK", a
// format version, the payload's length and its FNV-1a 64 checksum. The header is checked before
// the driver sees a byte, because drivers trust what they are given: PoCL crashes on a truncated
// binary (SIGSEGV, or an assertion in pocl_binary_deserialize) and so would every later run.
constexpr char kCacheMagic[8] = {'M', 'L', 'T', 'E', 'D', 'I', 'T', 'K'};
constexpr uint32_t kCacheVersion = 1;
struct CacheHeader {
    char magic[8];
    uint32_t version;
    uint32_t reserved;
    uint64_t length;
    uint64_t checksum;
};
static_assert(sizeof(CacheHeader) == 32, "the cache header is 32 bytes");

uint64_t checksum(const unsigned char* data, size_t size) {
    return Fnv1a64().add(data, size).value();
}

// The payload of a cache entry; an empty vector, with the reason in *why, when it is unusable.
std::vector<unsigned char> read_cache_entry(const std::string& file, std::string* why) {
    std::ifstream in{file, std::ios::binary};
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), {});
    CacheHeader h{};
    if (bytes.size() < sizeof h) {
        *why = fmt::format("{} bytes, shorter than its header", bytes.size());
        return {};
    }
    std::memcpy(&h, bytes.data(), sizeof h);
    const uint64_t payload = bytes.size() - sizeof h;
    if (std::memcmp(h.magic, kCacheMagic, sizeof h.magic) != 0 || h.version != kCacheVersion)
        *why = "written by another version of mltedit, or not a kernel-cache entry";
    else if (h.length != payload)
        *why = fmt::format("truncated or padded: {} bytes of binary, the header says {}", payload,
                           h.length);
    else if (h.checksum != checksum(bytes.data() + sizeof h, payload))
        *why = "checksum mismatch";
    else
        return std::vector<unsigned char>(bytes.begin() + sizeof h, bytes.end());
    return {};
}

// Writes the entry atomically (a temporary file renamed into place); a failure is not an error,
// only a slower next start.
void write_cache_entry(const std::string& dir, const std::string& file,
                       const std::vector<unsigned char>& binary) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    CacheHeader h{};
    std::memcpy(h.magic, kCacheMagic, sizeof h.magic);
    h.version = kCacheVersion;
    h.length = binary.size();
    h.checksum = checksum(binary.data(), binary.size());
    std::string tmp = fmt::format("{}.tmp-{}", file, ::getpid());
    std::ofstream out(tmp, std::ios::binary);
    out.write(reinterpret_cast<const char*>(&h), sizeof h);
    out.write(reinterpret_cast<const char*>(binary.data()), (std::streamsize)binary.size());
    out.close();
    if (out) std::filesystem::rename(tmp, file, ec);
    if (!out || ec) std::filesystem::remove(tmp, ec);
}

} // namespace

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
    if (std::filesystem::exists(file)) {
        std::string why;
        std::vector<unsigned char> bin = read_cache_entry(file, &why);
        if (bin.empty()) {
            fmt::print(stderr, "mltedit: warning: kernel cache entry {} is unusable ({}); "
                               "rebuilding it\n", file, why);
        } else {
            try {
                cl::Program::Binaries bins{bin};
                program = cl::Program(context_, devs, bins);
                program.build(devs, opts.c_str());
                built = true;
                local.cache_hit = true;
            } catch (const cl::Error&) {
                built = false; // a binary the driver refuses (another driver): rebuild below
            }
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
        // Store the binary (replacing a damaged entry).
        try {
            std::vector<std::vector<unsigned char>> bins = program.getInfo<CL_PROGRAM_BINARIES>();
            if (!bins.empty() && !bins[0].empty()) write_cache_entry(dir, file, bins[0]);
        } catch (const cl::Error&) {
        }
    }
    local.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (stats) *stats = local;
    return program;
}

unsigned work_per_invocation(const DeviceEntry& device, unsigned wanted, unsigned max_depth,
                             unsigned traces) {
    if (device.loop_iteration_limit == 0) return wanted;
    const unsigned long long per_unit =
        1024ull * (unsigned long long)(max_depth + 1) * std::max(1u, traces) + 256;
    const unsigned long long cap = device.loop_iteration_limit / per_unit;
    return (unsigned)std::max<unsigned long long>(1, std::min<unsigned long long>(wanted, cap));
}

} // namespace mltedit
