// layout.h: the host's sizes of the structs shared with the kernels, in the order
// kernels/introspect.cl reports them, and compile-time checks of those sizes (STYLE.md §1).
#pragma once

#include "kernels/shared/types.h"

#include <cstdint>
#include <string>
#include <vector>

static_assert(sizeof(BvhNode) == 32, "BvhNode layout");
static_assert(sizeof(Vertex) == 32, "Vertex layout");
static_assert(sizeof(Primitive) == 32, "Primitive layout");
static_assert(sizeof(Sphere) == 16, "Sphere layout");
static_assert(sizeof(Material) == 128, "Material layout");
static_assert(sizeof(TexNode) == 64, "TexNode layout");
static_assert(sizeof(TexImage) == 16, "TexImage layout");
static_assert(sizeof(Light) == 80, "Light layout");
static_assert(sizeof(SceneInfo) == 128, "SceneInfo layout");
static_assert(sizeof(PtPass) == 16, "PtPass layout");
static_assert(sizeof(MltParams) == 64, "MltParams layout");
static_assert(sizeof(ChainState) == 48, "ChainState layout");
static_assert(sizeof(NlmParams) == 32, "NlmParams layout");

namespace mltedit {

struct StructSize {
    std::string name;
    uint32_t size;
};

inline std::vector<StructSize> host_struct_sizes() {
    return {{"BvhNode", sizeof(BvhNode)},     {"Vertex", sizeof(Vertex)},
            {"Primitive", sizeof(Primitive)}, {"Sphere", sizeof(Sphere)},
            {"Material", sizeof(Material)},   {"Light", sizeof(Light)},
            {"SceneInfo", sizeof(SceneInfo)}, {"PtPass", sizeof(PtPass)},
            {"MltParams", sizeof(MltParams)}, {"ChainState", sizeof(ChainState)},
            {"NlmParams", sizeof(NlmParams)}, {"TexNode", sizeof(TexNode)},
            {"TexImage", sizeof(TexImage)}};
}

} // namespace mltedit
