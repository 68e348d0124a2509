// tri_packs.h: the BVH leaves' primitives, packed four to a TriPack (types.h) for the kernels'
// float4 triangle test (kernels/shared/geometry/intersect.h, intersect_pack).
//
// Why: a leaf's triangles were tested one at a time, each through its Primitive and three
// Vertex reads; packed, one contiguous 160-byte read and one float4 test price four (issue 12).
// pack_leaves rewrites every leaf slot of the 8-wide nodes to index its packs (Bvh8Node in
// types.h) and leaves the primitive array, which shading and the light table index, as it is.
// A node's leaves of up to four share its packs where they fit (first fit in slot order; each
// leaf's lanes are masked), which keeps a million-triangle mesh at about 0.56 packs per leaf;
// larger leaves get packs of their own. Packs are laid out in node order, so a near-first descent
// reads forward.
// Deterministic: the same nodes and primitives give the same packs, byte for byte.
#pragma once

#include "kernels/shared/core/types.h"

#include <vector>

namespace mltedit {

// nodes: as collapse_bvh8 (bvh8.h) builds them, leaves indexing `prims`; on return, leaves index
// the returned packs.
std::vector<TriPack> pack_leaves(std::vector<Bvh8Node>& nodes, const std::vector<Primitive>& prims,
                                 const std::vector<Vertex>& vertices);

} // namespace mltedit
