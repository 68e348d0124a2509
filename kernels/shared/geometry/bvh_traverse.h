// bvh_traverse.h: closest-hit and any-hit queries over the flattened BVH of types.h.
//
// One traversal serves both queries (the any_hit flag is a constant at each call site, so the
// compiler folds it away). Near child first, with the entry distance of the deferred child kept on
// a fixed-size private stack so it is skipped once a closer hit is known. No recursion.
//
// Infinite ray.tmax is allowed; the kernels must then not be built with -cl-finite-math-only.
#ifndef MLTEDIT_BVH_TRAVERSE_H
#define MLTEDIT_BVH_TRAVERSE_H

#include "kernels/shared/geometry/intersect.h"
#include "kernels/shared/geometry/surface.h" // so one include gives the whole geometry API

// Deferred children pushed at most once per level: the builder keeps depth below this.
#define MLT_BVH_STACK_SIZE 64
#define MLT_BVH_MAX_DEPTH (MLT_BVH_STACK_SIZE - 1)

// Widening of the slab interval that covers the rounding of the six slab distances (pbrt-v4's
// 1 + 2 gamma(3)), so a box never rejects a hit its primitives would report.
#define MLT_BOX_SLACK 1.0000004f

// Entry distance of the ray into the node's box, or -1 when it misses [0, tmax].
MLT_FN float bvh_box_entry(const MLT_GLOBAL BvhNode* node, const PreparedRay* r, float tmax) {
    float3 bmin = make_float3(node->bmin[0], node->bmin[1], node->bmin[2]);
    float3 bmax = make_float3(node->bmax[0], node->bmax[1], node->bmax[2]);
    float3 t0 = (bmin - r->o) * r->inv_d;
    float3 t1 = (bmax - r->o) * r->inv_d;
    float3 tn = fmin(t0, t1);
    float3 tf = fmax(t0, t1);
    float t_near = fmax(fmax(tn.x, tn.y), fmax(tn.z, 0.0f));
    float t_far = fmin(fmin(tf.x, tf.y), fmin(tf.z, tmax)) * MLT_BOX_SLACK;
    return t_near <= t_far ? t_near : -1.0f;
}

// Closest hit (any_hit == 0) or the first hit found (any_hit != 0) with 0 < t < ray.tmax.
MLT_FN int bvh_traverse(const MLT_GLOBAL BvhNode* nodes, const MLT_GLOBAL Primitive* prims,
                        const MLT_GLOBAL Vertex* verts, const MLT_GLOBAL Sphere* spheres, Ray ray,
                        int any_hit, Hit* hit) {
    // An empty scene has a single node with an inverted box (see host/upload/bvh.h).
    if (!(nodes[0].bmin[0] <= nodes[0].bmax[0])) return 0;
    PreparedRay r = prepare_ray(ray);
    uint stack_node[MLT_BVH_STACK_SIZE];
    float stack_t[MLT_BVH_STACK_SIZE];
    int sp = 0;
    uint node = 0;
    float tmax = ray.tmax;
    int found = 0;
    for (;;) {
        const MLT_GLOBAL BvhNode* n = nodes + node;
        uint first = n->left_first;
        uint count = n->count;
        if (count > 0) {
            for (uint i = first; i < first + count; ++i) {
                if (intersect_primitive(prims, verts, spheres, &r, i, tmax, hit)) {
                    if (any_hit) return 1;
                    tmax = hit->t;
                    found = 1;
                }
            }
        } else {
            float t_left = bvh_box_entry(nodes + first, &r, tmax);
            float t_right = bvh_box_entry(nodes + first + 1, &r, tmax);
            int hit_left = t_left >= 0.0f;
            int hit_right = t_right >= 0.0f;
            if (hit_left && hit_right) {
                int right_first = t_right < t_left;
                MLT_ASSERT(sp < MLT_BVH_STACK_SIZE);
                stack_node[sp] = right_first ? first : first + 1;
                stack_t[sp] = right_first ? t_left : t_right;
                ++sp;
                node = right_first ? first + 1 : first;
                continue;
            }
            if (hit_left || hit_right) {
                node = hit_left ? first : first + 1;
                continue;
            }
        }
        // Pop the nearest deferred child that can still hold a closer hit.
        int popped = 0;
        while (sp > 0) {
            --sp;
            if (stack_t[sp] <= tmax * MLT_BOX_SLACK) {
                node = stack_node[sp];
                popped = 1;
                break;
            }
        }
        if (!popped) return found;
    }
}

MLT_FN int scene_intersect(const MLT_GLOBAL BvhNode* nodes, const MLT_GLOBAL Primitive* prims,
                           const MLT_GLOBAL Vertex* verts, const MLT_GLOBAL Sphere* spheres,
                           Ray ray, Hit* hit) {
    return bvh_traverse(nodes, prims, verts, spheres, ray, 0, hit);
}

MLT_FN int scene_occluded(const MLT_GLOBAL BvhNode* nodes, const MLT_GLOBAL Primitive* prims,
                          const MLT_GLOBAL Vertex* verts, const MLT_GLOBAL Sphere* spheres,
                          Ray ray) {
    Hit hit;
    return bvh_traverse(nodes, prims, verts, spheres, ray, 1, &hit);
}

#endif // MLTEDIT_BVH_TRAVERSE_H
