// introspect.cl: reports the device's view of the shared structs, so a test can check that host
// and device agree on every layout (STYLE.md §1).
#include "kernels/shared/bsdf/texture.h"
#include "kernels/shared/core/types.h"

#define MLT_STRUCT_SIZE_(name, size) out[i++] = (uint)sizeof(name);

// out[i]: the size of the i-th struct of MLT_SHARED_STRUCTS (types.h).
__kernel void struct_sizes(__global uint* out) {
    if (get_global_id(0) != 0) return;
    uint i = 0u;
    MLT_SHARED_STRUCTS(MLT_STRUCT_SIZE_)
}
#undef MLT_STRUCT_SIZE_

// Evaluates texture node `root` at n uv pairs (uv[2i], uv[2i + 1]) into out[4i .. 4i + 3), so a
// test can compare the device's texture lookup (texture.h) with the host's.
__kernel void texture_probe(__global const float* texels, __global const TexImage* images,
                            __global const TexNode* nodes, uint root, uint n,
                            __global const float* uv, __global float* out) {
    uint i = get_global_id(0);
    if (i >= n) return;
    TextureView tv;
    tv.texels = texels;
    tv.images = images;
    tv.nodes = nodes;
    float3 v = texture_eval(&tv, root, (float2)(uv[2u * i], uv[2u * i + 1u]));
    out[4u * i] = v.x;
    out[4u * i + 1u] = v.y;
    out[4u * i + 2u] = v.z;
    out[4u * i + 3u] = 0.0f;
}
