// bvh.h: binned-SAH bounding volume hierarchy over primitive bounding boxes.
//
// The tree is flattened into the BvhNode array below: node 0 is the root,
// an interior node's children are adjacent (left_first, left_first + 1), and a leaf covers
// [left_first, left_first + count) of the primitive array reordered into leaf order. An empty
// input gives a single node with an inverted box (and count 0), which the collapse to 8-wide
// nodes (bvh8.h) turns into a root without children.
//
// The build is sequential and deterministic (same boxes, same tree). Depth stays at most
// MLT_BVH_MAX_DEPTH, the traversal stack's bound: where the SAH would go deeper the builder falls
// back to median splits, which halve the count at each level.
#pragma once

#include "kernels/shared/geometry/bvh_traverse.h"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace mltedit {

// A binary BVH node, 32 bytes: the builder's output, which host/upload/bvh8.h collapses into the
// 8-wide tree the kernels walk. Interior nodes (count == 0) have children left_first and
// left_first + 1; leaves hold primitives [left_first, left_first + count) of the reordered array.
struct BvhNode {
    float bmin[3];
    uint left_first;
    float bmax[3];
    uint count;
};

struct Aabb {
    float lo[3] = {MLT_INF, MLT_INF, MLT_INF};
    float hi[3] = {-MLT_INF, -MLT_INF, -MLT_INF};

    // std::min / std::max rather than fmin / fmax: build_bvh refuses NaN bounds up front, and
    // these compile to single instructions instead of library calls (the builder's inner loop).
    void extend(const Aabb& b) {
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], b.lo[k]);
            hi[k] = std::max(hi[k], b.hi[k]);
        }
    }
    void extend(const float p[3]) {
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], p[k]);
            hi[k] = std::max(hi[k], p[k]);
        }
    }
    float surface_area() const { // 0 for an empty box
        float e0 = hi[0] - lo[0], e1 = hi[1] - lo[1], e2 = hi[2] - lo[2];
        if (e0 < 0.0f || e1 < 0.0f || e2 < 0.0f) return 0.0f;
        return 2.0f * (e0 * e1 + e1 * e2 + e2 * e0);
    }
};

struct BvhBuildOptions {
    int bins = 16;               // SAH candidate planes per axis: bins - 1
    int max_leaf_size = 4;       // leaves never hold more
    float traversal_cost = 1.0f; // relative to one primitive test
};

struct Bvh {
    std::vector<BvhNode> nodes;
    std::vector<uint32_t> order; // order[i]: input index of the primitive at leaf position i
    int depth = 0;               // interior levels on the longest root-to-leaf path
};

// Throws std::invalid_argument for a box with non-finite or inverted bounds.
Bvh build_bvh(const std::vector<Aabb>& prim_bounds, const BvhBuildOptions& options = {});

} // namespace mltedit
