// bvh8.h: the binary BVH of bvh.h collapsed into the 8-wide nodes (Bvh8Node, types.h) that the
// kernels traverse (kernels/shared/geometry/bvh_traverse.h).
//
// Each 8-wide node stands for a binary interior node b. Its slots start as b's two children;
// then, as Embree collapses a binary tree, the interior slot of largest surface area is replaced
// by its two children until the node has 8 slots or every slot is a leaf. A large box is the one
// a ray most likely enters, so its children are the ones worth testing in the same float8 test.
// That greedy choice may take a slot only one binary level below b, so on its own it gives no
// depth bound better than the binary tree's, and the kernels' stack is sized for
// MLT_BVH8_MAX_DEPTH 8-wide levels (three binary levels each). So a node whose greedy slots could
// not all be finished within that bound falls back to the fixed rule: every interior slot is
// expanded down to three binary levels below b (up to 8 slots). The fallback alone keeps the
// bound, so the greedy nodes above it cannot break it. Scenes of this project never need it (the
// SAH tree of a million triangles is about 40 levels deep); a degenerate input would.
//
// A binary root that is a leaf becomes the root's only slot; an empty tree a root with no slots.
// Nodes are laid out depth first, a node before its children, so a near-first descent reads
// forward in memory. Deterministic: the same binary tree gives the same nodes, byte for byte
// (unused slots are zero-filled).
#pragma once

#include "host/upload/bvh.h"

#include <vector>

namespace mltedit {

std::vector<Bvh8Node> collapse_bvh8(const std::vector<BvhNode>& binary);

} // namespace mltedit
