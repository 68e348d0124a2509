// device_memory.h: a memory estimate before the big device allocations, so that a job too large
// for the device fails at once with "needs X GiB, the device allows Y" (issue 13), instead of a
// bare CL_INVALID_BUFFER_SIZE or CL_MEM_OBJECT_ALLOCATION_FAILURE half-way, or, on a CPU device
// that overcommits, a process killed for memory.
#pragma once

#include "host/cl/device.h"

#include <string>
#include <vector>

namespace mltedit {

struct BufferNeed {
    std::string what; // "the mean film"
    size_t bytes = 0;
};

// Throws OpenClError when one buffer exceeds the device's CL_DEVICE_MAX_MEM_ALLOC_SIZE or all of
// them together its CL_DEVICE_GLOBAL_MEM_SIZE; the message names `purpose` ("path tracing a
// 4096x4096 image"), the total, the largest buffer, and the device's two limits. Buffers already
// allocated (the scene) are not counted: the driver reports those when it runs out. `remedy`
// ends the message: "use <remedy> or a device with more memory".
void check_device_memory(const Device& device, const std::string& purpose,
                         const std::vector<BufferNeed>& buffers,
                         const std::string& remedy = "a smaller --resolution");

// "1.5 GiB", "12.0 MiB", "512 bytes".
std::string format_bytes(unsigned long long bytes);

} // namespace mltedit
