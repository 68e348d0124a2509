// bvh4.h: the binary BVH of bvh.h collapsed into the 4-wide nodes (Bvh4Node, types.h) that the
// kernels traverse (kernels/shared/geometry/bvh_traverse.h).
//
// Each 4-wide node stands for a binary interior node and takes its grandchildren as slots (a
// child that is a leaf stays a slot itself), so it has 2 to 4 slots and every 4-wide level
// consumes two binary levels: the depth is at most MLT_BVH4_MAX_DEPTH, the bound of the
// traversal stack. A binary root that is a leaf becomes the root's only slot; an empty tree a
// root with no slots. Nodes are laid out depth first, a node before its children, so a
// near-first descent reads forward in memory. Deterministic: the same binary tree gives the same
// nodes, byte for byte (unused slots are zero-filled).
#pragma once

#include "host/upload/bvh.h"

#include <vector>

namespace mltedit {

std::vector<Bvh4Node> collapse_bvh4(const std::vector<BvhNode>& binary);

} // namespace mltedit
