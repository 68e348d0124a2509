// bvh_traverse.h: closest-hit and any-hit queries over the 8-wide BVH of types.h (Bvh8Node).
//
// One traversal serves both queries (the any_hit flag is a constant at each call site; PoCL does
// not inline it, so there it is a run-time branch: bench/results/throughput-issue12.md, where an
// any-hit path without the sort measured no consistent gain). At an interior node one float8
// slab test gives the entry and exit distances of all eight children; the children hit are
// sorted by entry distance, the nearest is visited next and the others are pushed, farthest
// first, on a fixed-size private stack with their entry distance, so a deferred child is skipped
// once a closer hit is known. No recursion.
//
// Why wide: on PoCL each work-item runs its own divergent loop, which PoCL does not vectorise
// across work-items (bench/README.md, "where the time goes"), so the box tests were scalar and
// the traversal was half of path tracing's time; eight boxes per AVX instruction (two SSE ones)
// and a third of the binary tree's depth is the SIMD that one ray's work can use. Eight measured
// faster than four (bench/results/throughput-issue12.md, 2026-12-25). On a GPU the float8 is
// eight scalar lanes of one thread, no worse than the binary tree's two box tests per level.
//
// Infinite ray.tmax is allowed; the kernels must then not be built with -cl-finite-math-only.
#ifndef MLTEDIT_BVH_TRAVERSE_H
#define MLTEDIT_BVH_TRAVERSE_H

#include "kernels/shared/geometry/intersect.h"
#include "kernels/shared/geometry/surface.h" // so one include gives the whole geometry API

// The binary builder's depth bound (host/upload/bvh.h). The collapse (host/upload/bvh8.h) keeps
// the 8-wide tree at most MLT_BVH8_MAX_DEPTH levels deep: what three binary levels per 8-wide
// level give. Each level defers at most 7 children, so the stack never holds more than
// MLT_BVH8_STACK_SIZE entries.
#define MLT_BVH_MAX_DEPTH 63
#define MLT_BVH_LEVELS_PER_NODE 3 // log2(MLT_BVH_WIDTH)
#define MLT_BVH8_MAX_DEPTH ((MLT_BVH_MAX_DEPTH + MLT_BVH_LEVELS_PER_NODE) / MLT_BVH_LEVELS_PER_NODE)
#define MLT_BVH8_STACK_SIZE ((MLT_BVH_WIDTH - 1) * MLT_BVH8_MAX_DEPTH)

// Widening of the slab interval that covers the rounding of the six slab distances (pbrt-v4's
// 1 + 2 gamma(3)), so a box never rejects a hit its primitives would report.
#define MLT_BOX_SLACK 1.0000004f

// Entry and exit distances of the ray into the eight children's boxes, clipped to [0, tmax]; a
// child is hit iff t_near[i] <= t_far[i]. Lane by lane the arithmetic of a scalar slab test.
MLT_FN void bvh8_box_entries(const MLT_GLOBAL Bvh8Node* n, const PreparedRay* r, float tmax,
                             float* t_near, float* t_far) {
    // The near and far planes of each axis by the sign of the ray's inverse direction: the
    // values fmin and fmax of both would pick for a box with lo <= hi (every used slot).
    const MLT_GLOBAL float* b = n->lo_x;
    float8 tx0 = (vload8(0, b + r->near_x) - r->o.x) * r->inv_d.x;
    float8 tx1 = (vload8(0, b + (r->near_x ^ 8)) - r->o.x) * r->inv_d.x;
    float8 ty0 = (vload8(0, b + r->near_y) - r->o.y) * r->inv_d.y;
    float8 ty1 = (vload8(0, b + (r->near_y ^ 8)) - r->o.y) * r->inv_d.y;
    float8 tz0 = (vload8(0, b + r->near_z) - r->o.z) * r->inv_d.z;
    float8 tz1 = (vload8(0, b + (r->near_z ^ 8)) - r->o.z) * r->inv_d.z;
    float8 tn = fmax(fmax(tx0, ty0), fmax(tz0, 0.0f));
    float8 tf = fmin(fmin(tx1, ty1), fmin(tz1, tmax)) * MLT_BOX_SLACK;
    vstore8(tn, 0, t_near);
    vstore8(tf, 0, t_far);
}

// Closest hit (any_hit == 0) or the first hit found (any_hit != 0) with 0 < t < ray.tmax.
MLT_FN int bvh_traverse(const MLT_GLOBAL Bvh8Node* nodes, const MLT_GLOBAL TriPack* packs,
                        const MLT_GLOBAL Primitive* prims, const MLT_GLOBAL Sphere* spheres,
                        Ray ray, int any_hit, Hit* hit) {
    PreparedRay r = prepare_ray(ray);
    uint stack_child[MLT_BVH8_STACK_SIZE];
    uint stack_count[MLT_BVH8_STACK_SIZE];
    float stack_t[MLT_BVH8_STACK_SIZE];
    int sp = 0;
    uint child = 0u, count = 0u; // the current item: the root node (an empty scene has no slots)
    float tmax = ray.tmax;
    int found = 0;
    for (;;) {
        if (count == 0u) {
            const MLT_GLOBAL Bvh8Node* n = nodes + child;
            float t_near[MLT_BVH_WIDTH], t_far[MLT_BVH_WIDTH];
            bvh8_box_entries(n, &r, tmax, t_near, t_far);
            // The children hit, by entry distance (insertion sort; ties keep slot order).
            uint hit_child[MLT_BVH_WIDTH], hit_count[MLT_BVH_WIDTH];
            float hit_t[MLT_BVH_WIDTH];
            int nh = 0;
            for (int i = 0; i < MLT_BVH_WIDTH; ++i) {
                uint c = n->count[i];
                if (c == MLT_BVH8_EMPTY || !(t_near[i] <= t_far[i])) continue;
                int j = nh++;
                while (j > 0 && hit_t[j - 1] > t_near[i]) {
                    hit_t[j] = hit_t[j - 1];
                    hit_child[j] = hit_child[j - 1];
                    hit_count[j] = hit_count[j - 1];
                    --j;
                }
                hit_t[j] = t_near[i];
                hit_child[j] = n->child[i];
                hit_count[j] = c;
            }
            if (nh > 0) {
                for (int j = nh - 1; j >= 1; --j) {
                    MLT_ASSERT(sp < MLT_BVH8_STACK_SIZE);
                    stack_child[sp] = hit_child[j];
                    stack_count[sp] = hit_count[j];
                    stack_t[sp] = hit_t[j];
                    ++sp;
                }
                child = hit_child[0];
                count = hit_count[0];
                continue;
            }
        } else {
            // A leaf: its primitives in the packs from `child` on (types.h, Bvh8Node).
            uint n = MLT_LEAF_COUNT(count), lane = MLT_LEAF_LANE(count);
            for (uint k = 0u; k < n; k += 4u) {
                uint end = lane + n - k < 4u ? lane + n - k : 4u;
                if (intersect_pack(packs + child + k / 4u, prims, spheres, &r, lane, end, tmax,
                                   any_hit, hit)) {
                    if (any_hit) return 1;
                    tmax = hit->t;
                    found = 1;
                }
            }
        }
        // Pop the nearest deferred child that can still hold a closer hit.
        int popped = 0;
        while (sp > 0) {
            --sp;
            if (stack_t[sp] <= tmax * MLT_BOX_SLACK) {
                child = stack_child[sp];
                count = stack_count[sp];
                popped = 1;
                break;
            }
        }
        if (!popped) return found;
    }
}

MLT_FN int scene_intersect(const MLT_GLOBAL Bvh8Node* nodes, const MLT_GLOBAL TriPack* packs,
                           const MLT_GLOBAL Primitive* prims, const MLT_GLOBAL Sphere* spheres,
                           Ray ray, Hit* hit) {
    return bvh_traverse(nodes, packs, prims, spheres, ray, 0, hit);
}

MLT_FN int scene_occluded(const MLT_GLOBAL Bvh8Node* nodes, const MLT_GLOBAL TriPack* packs,
                          const MLT_GLOBAL Primitive* prims, const MLT_GLOBAL Sphere* spheres,
                          Ray ray) {
    Hit hit;
    return bvh_traverse(nodes, packs, prims, spheres, ray, 1, &hit);
}

#endif // MLTEDIT_BVH_TRAVERSE_H
