// bvh.cpp: the binned SAH builder (Wald, "On fast Construction of SAH-based Bounding Volume
// Hierarchies", 2007), iterative over an explicit task stack.
//
// Each node bins its primitives' centroids into equal intervals along every axis, sweeps the bins
// from both sides to price every plane between them, and splits at the cheapest plane of the three
// axes:  cost = traversal + (N_l A_l + N_r A_r) / A,  against  N  for a leaf. Nodes whose
// centroids coincide cannot be binned and are halved by index; nodes near the depth bound are
// split at the centroid median.
#include "host/upload/bvh.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace mltedit {

namespace {

struct Task {
    uint32_t node, begin, end;
    int depth;
};

struct Split {
    int axis = -1;
    int bin = 0; // primitives in bins [0, bin] go left
    float cost = MLT_INF;
};

struct Builder {
    const std::vector<Aabb>& bounds;
    const BvhBuildOptions& options;
    std::vector<float> centroids; // 3 per primitive
    Bvh bvh;
    std::vector<Aabb> bin_box; // scratch of best_split, one entry per bin
    std::vector<uint32_t> bin_count;
    std::vector<float> right_cost;

    float centroid(uint32_t prim, int axis) const { return centroids[3 * prim + axis]; }

    int bin_of(float c, float lo, float scale) const {
        int b = static_cast<int>((c - lo) * scale);
        return std::min(std::max(b, 0), options.bins - 1);
    }

    Split best_split(uint32_t begin, uint32_t end, const Aabb& cbox, float parent_area) {
        const int nb = options.bins;
        bin_box.assign(3 * size_t(nb), Aabb{});
        bin_count.assign(3 * size_t(nb), 0u);
        right_cost.resize(nb);
        float scale[3];
        for (int axis = 0; axis < 3; ++axis) {
            float extent = cbox.hi[axis] - cbox.lo[axis];
            scale[axis] = extent > 0.0f ? nb / extent : 0.0f;
        }
        // One pass bins every axis at once: the primitive's data is read once, not three times.
        for (uint32_t i = begin; i < end; ++i) {
            const uint32_t prim = bvh.order[i];
            const Aabb& box = bounds[prim];
            for (int axis = 0; axis < 3; ++axis) {
                int b = axis * nb + bin_of(centroid(prim, axis), cbox.lo[axis], scale[axis]);
                bin_box[b].extend(box);
                ++bin_count[b];
            }
        }
        Split best;
        for (int axis = 0; axis < 3; ++axis) {
            if (scale[axis] == 0.0f) continue; // all centroids in one plane across this axis
            const Aabb* boxes = &bin_box[axis * size_t(nb)];
            const uint32_t* counts = &bin_count[axis * size_t(nb)];
            // Sweep from the right: right_cost[b] prices bins (b, nb) as the right child.
            Aabb acc;
            uint32_t n = 0;
            for (int b = nb - 1; b > 0; --b) {
                acc.extend(boxes[b]);
                n += counts[b];
                right_cost[b - 1] = n * acc.surface_area();
            }
            acc = Aabb{};
            n = 0;
            for (int b = 0; b < nb - 1; ++b) {
                acc.extend(boxes[b]);
                n += counts[b];
                if (n == 0 || n == end - begin) continue;
                float cost = n * acc.surface_area() + right_cost[b];
                if (cost < best.cost) best = Split{axis, b, cost};
            }
        }
        if (best.axis >= 0)
            best.cost =
                options.traversal_cost + (parent_area > 0.0f ? best.cost / parent_area : 0.0f);
        return best;
    }

    // Splits at the centroid median of the widest centroid axis (by index when all coincide).
    uint32_t median_split(uint32_t begin, uint32_t end, const Aabb& cbox) {
        int axis = 0;
        for (int k = 1; k < 3; ++k)
            if (cbox.hi[k] - cbox.lo[k] > cbox.hi[axis] - cbox.lo[axis]) axis = k;
        uint32_t mid = begin + (end - begin) / 2;
        if (cbox.hi[axis] > cbox.lo[axis]) {
            std::nth_element(bvh.order.begin() + begin, bvh.order.begin() + mid,
                             bvh.order.begin() + end, [&](uint32_t a, uint32_t b) {
                                 float ca = centroid(a, axis), cb = centroid(b, axis);
                                 return ca < cb || (ca == cb && a < b);
                             });
        }
        return mid;
    }

    static void make_leaf(BvhNode& node, const Task& task) {
        node.left_first = task.begin;
        node.count = task.end - task.begin;
    }

    void build() {
        const uint32_t n = static_cast<uint32_t>(bounds.size());
        bvh.order.resize(n);
        centroids.resize(3 * size_t(n));
        for (uint32_t i = 0; i < n; ++i) {
            bvh.order[i] = i;
            for (int k = 0; k < 3; ++k) {
                const Aabb& b = bounds[i];
                if (!std::isfinite(b.lo[k]) || !std::isfinite(b.hi[k]) || b.lo[k] > b.hi[k])
                    throw std::invalid_argument("build_bvh: primitive " + std::to_string(i) +
                                                " has non-finite or inverted bounds");
                centroids[3 * i + k] = 0.5f * b.lo[k] + 0.5f * b.hi[k];
            }
        }
        bvh.nodes.reserve(n > 0 ? 2 * size_t(n) - 1 : 1);
        bvh.nodes.push_back(BvhNode{});
        if (n == 0) { // inverted box: the traversal's empty-scene test
            BvhNode& root = bvh.nodes[0];
            for (int k = 0; k < 3; ++k) {
                root.bmin[k] = 1.0f;
                root.bmax[k] = -1.0f;
            }
            return;
        }
        std::vector<Task> tasks{Task{0, 0, n, 0}};
        while (!tasks.empty()) {
            Task task = tasks.back();
            tasks.pop_back();
            process(task, tasks);
        }
    }

    void process(const Task& task, std::vector<Task>& tasks) {
        Aabb box, cbox;
        for (uint32_t i = task.begin; i < task.end; ++i) {
            uint32_t prim = bvh.order[i];
            box.extend(bounds[prim]);
            cbox.extend(&centroids[3 * prim]);
        }
        BvhNode& node = bvh.nodes[task.node];
        for (int k = 0; k < 3; ++k) {
            node.bmin[k] = box.lo[k];
            node.bmax[k] = box.hi[k];
        }
        bvh.depth = std::max(bvh.depth, task.depth);
        const uint32_t count = task.end - task.begin;
        const uint32_t max_leaf = static_cast<uint32_t>(std::max(options.max_leaf_size, 1));
        if (count == 1) {
            make_leaf(node, task);
            return;
        }

        // Median splits from here on still reach leaves within the depth bound.
        int median_levels = 0;
        while ((uint64_t(max_leaf) << median_levels) < count)
            ++median_levels;
        bool near_depth_bound = task.depth + median_levels >= MLT_BVH_MAX_DEPTH - 1;

        uint32_t mid = task.begin;
        Split split;
        if (!near_depth_bound) split = best_split(task.begin, task.end, cbox, box.surface_area());
        if (split.axis >= 0) {
            if (count <= max_leaf && static_cast<float>(count) <= split.cost) {
                make_leaf(node, task); // testing them all is cheaper than splitting
                return;
            }
            const int axis = split.axis;
            const float lo = cbox.lo[axis];
            const float scale = options.bins / (cbox.hi[axis] - lo);
            auto left_end = std::partition(
                bvh.order.begin() + task.begin, bvh.order.begin() + task.end,
                [&](uint32_t p) { return bin_of(centroid(p, axis), lo, scale) <= split.bin; });
            mid = static_cast<uint32_t>(left_end - bvh.order.begin());
        } else {
            if (count <= max_leaf) {
                make_leaf(node, task);
                return;
            }
            mid = median_split(task.begin, task.end, cbox);
        }
        if (task.depth + 1 > MLT_BVH_MAX_DEPTH)
            throw std::logic_error("build_bvh: depth bound exceeded");

        const uint32_t left = static_cast<uint32_t>(bvh.nodes.size());
        node.left_first = left;
        node.count = 0;
        bvh.nodes.push_back(BvhNode{}); // invalidates `node`
        bvh.nodes.push_back(BvhNode{});
        tasks.push_back(Task{left + 1, mid, task.end, task.depth + 1});
        tasks.push_back(Task{left, task.begin, mid, task.depth + 1});
    }
};

} // namespace

Bvh build_bvh(const std::vector<Aabb>& prim_bounds, const BvhBuildOptions& options) {
    if (options.bins < 2) throw std::invalid_argument("build_bvh: need at least 2 bins");
    Builder builder{prim_bounds, options, {}, {}, {}, {}, {}};
    builder.build();
    return std::move(builder.bvh);
}

} // namespace mltedit
