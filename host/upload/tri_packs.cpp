// tri_packs.cpp: the packing of tri_packs.h.
#include "host/upload/tri_packs.h"

#include <algorithm>

namespace mltedit {

namespace {

void copy_lane(TriPack& pack, int to, int from) {
    for (int corner = 0; corner < 3; ++corner)
        for (int k = 0; k < 3; ++k)
            pack.p[corner][k][to] = pack.p[corner][k][from];
    pack.prim[to] = pack.prim[from];
}

// Primitives [first, first + n) of `prims` into lanes [lane, lane + n) of `pack`.
void fill_lanes(TriPack& pack, uint32_t lane, const std::vector<Primitive>& prims,
                const std::vector<Vertex>& vertices, uint32_t first, uint32_t n) {
    for (uint32_t i = 0; i < n; ++i) {
        const uint32_t index = first + i;
        const Primitive& prim = prims[index];
        if (prim.kind != MLT_PRIM_TRIANGLE) {
            pack.prim[lane + i] = index | MLT_PACK_SPHERE; // p stays zero: never a triangle hit
            continue;
        }
        const uint32_t v[3] = {prim.v0, prim.v1, prim.v2};
        for (int corner = 0; corner < 3; ++corner)
            for (int k = 0; k < 3; ++k)
                pack.p[corner][k][lane + i] = vertices[v[corner]].p[k];
        pack.prim[lane + i] = index;
    }
}

// Lanes from `used` on, which no leaf holds: padding as types.h says.
void pad(TriPack& pack, uint32_t used) {
    int first_triangle = -1;
    for (uint32_t lane = 0; lane < used && first_triangle < 0; ++lane)
        if (!(pack.prim[lane] & MLT_PACK_SPHERE)) first_triangle = (int)lane;
    for (uint32_t lane = used; lane < 4; ++lane) {
        if (first_triangle >= 0)
            copy_lane(pack, (int)lane, first_triangle);
        else
            pack.prim[lane] = MLT_PACK_UNUSED;
    }
}

// The packs of one node's leaf slots, appended to `packs`; the slots are rewritten to index them.
// A leaf of up to 4 goes into the first of the node's packs with room for it (first fit, so
// leaves of 3 and 1 or 2 and 2 share one), a larger one into packs of its own.
void pack_node(Bvh8Node& node, const std::vector<Primitive>& prims,
               const std::vector<Vertex>& vertices, std::vector<TriPack>& packs) {
    const size_t begin = packs.size();
    std::vector<uint32_t> used; // lanes taken in packs[begin + j]
    for (int slot = 0; slot < MLT_BVH_WIDTH; ++slot) {
        const uint32_t count = node.count[slot];
        if (count == MLT_BVH8_EMPTY || count == 0) continue;
        const uint32_t first = node.child[slot];
        if (count > 4) {
            node.child[slot] = (uint32_t)packs.size();
            node.count[slot] = MLT_LEAF(count, 0u);
            for (uint32_t k = 0; k < count; k += 4) {
                packs.push_back(TriPack{});
                const uint32_t n = std::min(4u, count - k);
                fill_lanes(packs.back(), 0, prims, vertices, first + k, n);
                used.push_back(4); // closed to small leaves: the big leaf reads all its lanes
                pad(packs.back(), n);
            }
            continue;
        }
        size_t j = 0;
        while (j < used.size() && used[j] + count > 4)
            ++j;
        if (j == used.size()) {
            packs.push_back(TriPack{});
            used.push_back(0);
        }
        fill_lanes(packs[begin + j], used[j], prims, vertices, first, count);
        node.child[slot] = (uint32_t)(begin + j);
        node.count[slot] = MLT_LEAF(count, used[j]);
        used[j] += count;
    }
    for (size_t j = 0; j < used.size(); ++j)
        if (used[j] < 4) pad(packs[begin + j], used[j]);
}

} // namespace

std::vector<TriPack> pack_leaves(std::vector<Bvh8Node>& nodes, const std::vector<Primitive>& prims,
                                 const std::vector<Vertex>& vertices) {
    // Reserved for the worst case, a pack per leaf: a million-triangle mesh has some 40 MB of
    // packs, and a vector's growth would hold two copies at once (bench/run_throughput.py
    // reports the peak memory).
    size_t most = 0;
    for (const Bvh8Node& node : nodes)
        for (int slot = 0; slot < MLT_BVH_WIDTH; ++slot)
            if (node.count[slot] != MLT_BVH8_EMPTY) most += (node.count[slot] + 3) / 4;
    std::vector<TriPack> packs;
    packs.reserve(most);
    for (Bvh8Node& node : nodes)
        pack_node(node, prims, vertices, packs);
    return packs;
}

} // namespace mltedit
