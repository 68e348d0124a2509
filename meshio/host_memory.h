// host_memory.h: how much memory a scene may take on this machine, for the estimates that refuse
// a scene before it is built (issue 13: 10^8 instanced triangles grew at 400 MB/s to a bare
// std::bad_alloc).
#pragma once

#include <string>

namespace mltedit {

// Bytes of host memory one triangle costs from parse to upload: its SceneDesc copy (positions,
// normals, uvs, indices), the primitive table, the BVH build and its 8-wide collapse, and the
// CPU device's copy of the buffers. Measured: a 999 698-triangle PLY (bench/gen_mesh.py) peaks
// at 274 MB resident, about 210 bytes per triangle over the empty scene's; rounded up.
constexpr unsigned long long kHostBytesPerTriangle = 256;

// The machine's physical memory (sysconf), or 0 when unknown.
unsigned long long physical_memory_bytes();

// "1.5 GiB" (one decimal).
std::string format_gib(unsigned long long bytes);

} // namespace mltedit
