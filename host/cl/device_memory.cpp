#include "host/cl/device_memory.h"

#include <fmt/format.h>

namespace mltedit {

std::string format_bytes(unsigned long long bytes) {
    const double b = (double)bytes;
    if (b >= 1024.0 * 1024.0 * 1024.0) return fmt::format("{:.1f} GiB", b / (1024.0 * 1024.0 * 1024.0));
    if (b >= 1024.0 * 1024.0) return fmt::format("{:.1f} MiB", b / (1024.0 * 1024.0));
    return fmt::format("{} bytes", bytes);
}

void check_device_memory(const Device& device, const std::string& purpose,
                         const std::vector<BufferNeed>& buffers, const std::string& remedy) {
    unsigned long long total = 0;
    const BufferNeed* largest = nullptr;
    for (const BufferNeed& b : buffers) {
        total += b.bytes;
        if (!largest || b.bytes > largest->bytes) largest = &b;
    }
    if (!largest) return;
    const DeviceEntry& e = device.entry();
    if (largest->bytes <= e.max_alloc && total <= e.global_mem) return;
    throw OpenClError(fmt::format(
        "{} needs {} of device memory ({} for {}, the largest buffer); {} allows {} per buffer "
        "and {} in all: use {} or a device with more memory",
        purpose, format_bytes(total), format_bytes(largest->bytes), largest->what,
        device.description(), format_bytes(e.max_alloc), format_bytes(e.global_mem), remedy));
}

} // namespace mltedit
