// bvh8.cpp: the collapse of bvh8.h.
#include "host/upload/bvh8.h"

#include <stdexcept>

namespace mltedit {

namespace {

struct Collapser {
    const std::vector<BvhNode>& bin;
    std::vector<int> height; // binary levels from each binary node down to its deepest leaf
    std::vector<Bvh8Node> out;

    static Bvh8Node empty_node() {
        Bvh8Node n{};
        for (int i = 0; i < MLT_BVH_WIDTH; ++i)
            n.count[i] = MLT_BVH8_EMPTY;
        return n;
    }

    int measure(uint32_t b) { // fills height[] below b; the builder bounds the recursion
        if (bin[b].count > 0) return height[b] = 0;
        const int l = measure(bin[b].left_first), r = measure(bin[b].left_first + 1);
        return height[b] = 1 + (l > r ? l : r);
    }

    // 8-wide levels that the fixed rule needs for the subtree of binary interior node b.
    int fixed_levels(uint32_t b) const {
        return (height[b] + MLT_BVH_LEVELS_PER_NODE - 1) / MLT_BVH_LEVELS_PER_NODE;
    }

    void set_slot(uint32_t node, int slot, const BvhNode& b) {
        Bvh8Node& n = out[node];
        n.lo_x[slot] = b.bmin[0];
        n.lo_y[slot] = b.bmin[1];
        n.lo_z[slot] = b.bmin[2];
        n.hi_x[slot] = b.bmax[0];
        n.hi_y[slot] = b.bmax[1];
        n.hi_z[slot] = b.bmax[2];
    }

    // The slots of binary interior node b: greedy by surface area, or (max_rel =
    // MLT_BVH_LEVELS_PER_NODE) only slots fewer than that many binary levels below b expanded,
    // which then expands every interior slot down to that level. Returns the slot count.
    int choose_slots(uint32_t b, int max_rel, uint32_t* slots) const {
        int rel[MLT_BVH_WIDTH] = {1, 1};
        slots[0] = bin[b].left_first;
        slots[1] = bin[b].left_first + 1;
        int num = 2;
        while (num < MLT_BVH_WIDTH) {
            int best = -1;
            float best_area = -1.0f;
            for (int i = 0; i < num; ++i) {
                const BvhNode& s = bin[slots[i]];
                if (s.count > 0 || rel[i] >= max_rel) continue;
                const float dx = s.bmax[0] - s.bmin[0], dy = s.bmax[1] - s.bmin[1],
                            dz = s.bmax[2] - s.bmin[2];
                const float area = dx * dy + dy * dz + dz * dx;   // half the surface area
                if (area > best_area) best_area = area, best = i; // ties: the first slot
            }
            if (best < 0) break;
            const uint32_t first = bin[slots[best]].left_first;
            const int depth = rel[best] + 1;
            for (int i = num; i > best + 1; --i) {
                slots[i] = slots[i - 1];
                rel[i] = rel[i - 1];
            }
            slots[best] = first;
            slots[best + 1] = first + 1;
            rel[best] = rel[best + 1] = depth;
            ++num;
        }
        return num;
    }

    // The 8-wide node for binary interior node b, at 8-wide level `level`; returns its index.
    // On entry the fixed rule could finish b's subtree within MLT_BVH8_MAX_DEPTH levels.
    uint32_t emit(uint32_t b, int level) {
        if (level >= MLT_BVH8_MAX_DEPTH)
            throw std::logic_error("collapse_bvh8: depth bound exceeded");
        uint32_t slots[MLT_BVH_WIDTH];
        const int any_depth = MLT_BVH_MAX_DEPTH + 1; // no binary subtree is deeper
        int num = choose_slots(b, any_depth, slots);
        for (int i = 0; i < num; ++i)
            if (bin[slots[i]].count == 0 &&
                level + 1 + fixed_levels(slots[i]) > MLT_BVH8_MAX_DEPTH) {
                num = choose_slots(b, MLT_BVH_LEVELS_PER_NODE, slots);
                break;
            }
        const uint32_t node = static_cast<uint32_t>(out.size());
        out.push_back(empty_node());
        for (int i = 0; i < num; ++i) {
            const BvhNode& s = bin[slots[i]];
            set_slot(node, i, s);
            if (s.count > 0) {
                out[node].child[i] = s.left_first;
                out[node].count[i] = s.count;
            } else {
                const uint32_t child = emit(slots[i], level + 1); // invalidates references
                out[node].child[i] = child;
                out[node].count[i] = 0;
            }
        }
        return node;
    }
};

} // namespace

std::vector<Bvh8Node> collapse_bvh8(const std::vector<BvhNode>& binary) {
    if (binary.empty()) throw std::invalid_argument("collapse_bvh8: no root");
    Collapser c{binary, std::vector<int>(binary.size(), 0), {}};
    c.out.reserve(binary.size() / 4 + 1);
    const BvhNode& root = binary[0];
    if (root.count > 0) { // a single leaf
        c.out.push_back(Collapser::empty_node());
        c.set_slot(0, 0, root);
        c.out[0].child[0] = root.left_first;
        c.out[0].count[0] = root.count;
    } else if (binary.size() == 1) { // the empty tree's inverted root
        c.out.push_back(Collapser::empty_node());
    } else {
        c.measure(0);
        c.emit(0, 0);
    }
    return std::move(c.out);
}

} // namespace mltedit
