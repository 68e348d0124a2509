// tri_packs.cpp: the packing of tri_packs.h.
#include "host/upload/tri_packs.h"

#include <algorithm>

namespace mltedit {

namespace {

void set_triangle_lane(TriPack& pack, int lane, const Primitive& prim, uint32_t index,
                       const std::vector<Vertex>& vertices) {
    const uint32_t v[3] = {prim.v0, prim.v1, prim.v2};
    for (int corner = 0; corner < 3; ++corner)
        for (int k = 0; k < 3; ++k)
            pack.p[corner][k][lane] = vertices[v[corner]].p[k];
    pack.prim[lane] = index;
}

// Primitives [first, first + n) of `prims`, n <= 4, as one pack (padding as types.h says).
TriPack make_pack(const std::vector<Primitive>& prims, const std::vector<Vertex>& vertices,
                  uint32_t first, uint32_t n) {
    TriPack pack{};
    int first_triangle = -1;
    for (uint32_t lane = 0; lane < n; ++lane) {
        const uint32_t index = first + lane;
        const Primitive& prim = prims[index];
        if (prim.kind == MLT_PRIM_TRIANGLE) {
            set_triangle_lane(pack, (int)lane, prim, index, vertices);
            if (first_triangle < 0) first_triangle = (int)lane;
        } else {
            pack.prim[lane] = index | MLT_PACK_SPHERE; // p stays zero: never a triangle hit
        }
    }
    for (uint32_t lane = n; lane < 4; ++lane) {
        if (first_triangle < 0) {
            pack.prim[lane] = MLT_PACK_UNUSED;
            continue;
        }
        for (int corner = 0; corner < 3; ++corner)
            for (int k = 0; k < 3; ++k)
                pack.p[corner][k][lane] = pack.p[corner][k][first_triangle];
        pack.prim[lane] = pack.prim[first_triangle];
    }
    return pack;
}

} // namespace

std::vector<TriPack> pack_leaves(std::vector<Bvh4Node>& nodes, const std::vector<Primitive>& prims,
                                 const std::vector<Vertex>& vertices) {
    std::vector<TriPack> packs;
    packs.reserve(prims.size() / 2 + 1);
    for (Bvh4Node& node : nodes) {
        for (int slot = 0; slot < 4; ++slot) {
            const uint32_t count = node.count[slot];
            if (count == MLT_BVH4_EMPTY || count == 0) continue;
            const uint32_t first = node.child[slot];
            node.child[slot] = (uint32_t)packs.size();
            for (uint32_t k = 0; k < count; k += 4)
                packs.push_back(make_pack(prims, vertices, first + k, std::min(4u, count - k)));
        }
    }
    return packs;
}

} // namespace mltedit
