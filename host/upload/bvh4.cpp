// bvh4.cpp: the collapse of bvh4.h.
#include "host/upload/bvh4.h"

#include <stdexcept>

namespace mltedit {

namespace {

struct Collapser {
    const std::vector<BvhNode>& bin;
    std::vector<Bvh4Node> out;

    static Bvh4Node empty_node() {
        Bvh4Node n{};
        for (int i = 0; i < 4; ++i)
            n.count[i] = MLT_BVH4_EMPTY;
        return n;
    }

    void set_slot(uint32_t node, int slot, const BvhNode& b) {
        Bvh4Node& n = out[node];
        n.lo_x[slot] = b.bmin[0];
        n.lo_y[slot] = b.bmin[1];
        n.lo_z[slot] = b.bmin[2];
        n.hi_x[slot] = b.bmax[0];
        n.hi_y[slot] = b.bmax[1];
        n.hi_z[slot] = b.bmax[2];
    }

    // The 4-wide node for binary interior node b, at 4-wide level `level`; returns its index.
    uint32_t emit(uint32_t b, int level) {
        if (level >= MLT_BVH4_MAX_DEPTH)
            throw std::logic_error("collapse_bvh4: depth bound exceeded");
        uint32_t slots[4];
        int num = 0;
        for (uint32_t c = bin[b].left_first; c <= bin[b].left_first + 1; ++c) {
            if (bin[c].count > 0) {
                slots[num++] = c;
            } else {
                slots[num++] = bin[c].left_first;
                slots[num++] = bin[c].left_first + 1;
            }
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

std::vector<Bvh4Node> collapse_bvh4(const std::vector<BvhNode>& binary) {
    if (binary.empty()) throw std::invalid_argument("collapse_bvh4: no root");
    Collapser c{binary, {}};
    c.out.reserve(binary.size() / 2 + 1);
    const BvhNode& root = binary[0];
    if (root.count > 0) { // a single leaf
        c.out.push_back(Collapser::empty_node());
        c.set_slot(0, 0, root);
        c.out[0].child[0] = root.left_first;
        c.out[0].count[0] = root.count;
    } else if (binary.size() == 1) { // the empty tree's inverted root
        c.out.push_back(Collapser::empty_node());
    } else {
        c.emit(0, 0);
    }
    return std::move(c.out);
}

} // namespace mltedit
