// intersect.h: ray-triangle and ray-sphere intersection, shared by the kernels and the host.
//
// Triangles use the watertight test of Woop, Benthin and Wald, "Watertight Ray/Triangle
// Intersection" (JCGT 2013): the ray is sheared so that it points along +z, and the three 2D edge
// functions decide inside/outside with consistent signs on shared edges, so a ray can never slip
// through the crack between two adjacent triangles. Spheres solve the quadratic in the stable
// form of Ray Tracing Gems ch. 7 (discriminant from the perpendicular distance, roots as q/a and
// c/q), which keeps the small root accurate for rays starting near the surface.
//
// Every test reports only hits with 0 < t < tmax, with t computed exactly as the caller sees it.
#ifndef MLTEDIT_INTERSECT_H
#define MLTEDIT_INTERSECT_H

#include "kernels/shared/core/types.h"

typedef struct {
    float3 o;
    float3 d; // need not be normalized; t is measured in units of |d|
    float tmax;
} Ray;

typedef struct {
    float t;
    uint prim;    // index into the (reordered) primitive array
    float b1, b2; // triangle barycentrics of v1 and v2 (b0 = 1 - b1 - b2); 0 for spheres
} Hit;

// Per-ray quantities computed once before a traversal.
typedef struct {
    float3 o, d;
    float3 inv_d;               // 1/d for the slab test, zero lanes replaced by a huge finite value
    float ox, oy, oz;           // origin lanes in the shear frame: o[kx], o[ky], o[kz]
    float sx, sy, sz;           // shear constants: -d[kx]/d[kz], -d[ky]/d[kz], 1/d[kz]
    int kx, ky, kz;             // kz: the dominant axis of d; (kx, ky) keeps the winding
    int near_x, near_y, near_z; // offsets in Bvh8Node of the near planes: lo_k (+0) or hi_k (+8)
} PreparedRay;

MLT_FN float float3_lane(float3 v, int k) {
    return k == 0 ? v.x : (k == 1 ? v.y : v.z);
}

// A zero direction lane gives 0 * inf = NaN in the slab test when the origin lies on a slab
// plane; a huge finite inverse keeps every slab distance a number. (A ray lying exactly in a
// box's face plane may still miss that box: a measure-zero case, as in pbrt.)
MLT_FN float safe_inverse(float x) {
    if (fabs(x) > 1e-30f) return 1.0f / x;
    return x >= 0.0f ? 1e30f : -1e30f;
}

MLT_FN PreparedRay prepare_ray(Ray ray) {
    PreparedRay r;
    r.o = ray.o;
    r.d = ray.d;
    r.inv_d = make_float3(safe_inverse(ray.d.x), safe_inverse(ray.d.y), safe_inverse(ray.d.z));
    r.near_x = r.inv_d.x >= 0.0f ? 0 : MLT_BVH_WIDTH;
    r.near_y = r.inv_d.y >= 0.0f ? 2 * MLT_BVH_WIDTH : 3 * MLT_BVH_WIDTH;
    r.near_z = r.inv_d.z >= 0.0f ? 4 * MLT_BVH_WIDTH : 5 * MLT_BVH_WIDTH;
    float3 ad = fabs(ray.d);
    int kz = ad.x > ad.y ? (ad.x > ad.z ? 0 : 2) : (ad.y > ad.z ? 1 : 2);
    int kx = kz == 2 ? 0 : kz + 1;
    int ky = kx == 2 ? 0 : kx + 1;
    float dz = float3_lane(ray.d, kz);
    if (dz < 0.0f) { // swapping x and y keeps the triangle's winding, hence the sign of det
        int k = kx;
        kx = ky;
        ky = k;
    }
    r.kx = kx;
    r.ky = ky;
    r.kz = kz;
    r.ox = float3_lane(ray.o, kx);
    r.oy = float3_lane(ray.o, ky);
    r.oz = float3_lane(ray.o, kz);
    r.sx = -float3_lane(ray.d, kx) / dz;
    r.sy = -float3_lane(ray.d, ky) / dz;
    r.sz = 1.0f / dz;
    return r;
}

// a * b - c * d by Kahan's algorithm: relative error at most 2 units in the last place (Jeannerod,
// Louvet and Muller 2013), so the sign is exact and zero means exactly zero.
MLT_FN float difference_of_products(float a, float b, float c, float d) {
    float cd = c * d;
    float err = fma(-c, d, cd); // cd - c * d, exactly
    float dop = fma(a, b, -cd);
    return dop + err;
}

// Triangle (p0, p1, p2), each a pointer to three floats. On a hit with 0 < t < tmax writes t and
// the barycentrics of p1 and p2.
MLT_FN int intersect_triangle(const PreparedRay* r, const MLT_GLOBAL float* p0,
                              const MLT_GLOBAL float* p1, const MLT_GLOBAL float* p2, float tmax,
                              float* t_out, float* b1_out, float* b2_out) {
#ifdef __OPENCL_C_VERSION__
    // Watertightness needs every edge function rounded the same way on both triangles of an
    // edge; a fused multiply-add would round one product and not the other.
#pragma OPENCL FP_CONTRACT OFF
#endif
    float az = p0[r->kz] - r->oz;
    float bz = p1[r->kz] - r->oz;
    float cz = p2[r->kz] - r->oz;
    float ax = p0[r->kx] - r->ox + r->sx * az;
    float ay = p0[r->ky] - r->oy + r->sy * az;
    float bx = p1[r->kx] - r->ox + r->sx * bz;
    float by = p1[r->ky] - r->oy + r->sy * bz;
    float cx = p2[r->kx] - r->ox + r->sx * cz;
    float cy = p2[r->ky] - r->oy + r->sy * cz;

    // Scaled barycentrics: each edge function is opposite the vertex it weights.
    float u = cx * by - cy * bx;
    float v = ax * cy - ay * cx;
    float w = bx * ay - by * ax;
    // Rounding preserves the order of the two products, so a wrong sign can only show as an
    // exact zero; there, and only there, the sign matters for more than a hair's width (a ray
    // along a sliver would otherwise "hit" a vertex). Woop et al. recompute in double; Kahan's
    // difference of products gets the sign exactly without fp64, which OpenCL 1.2 lacks.
    if (u == 0.0f || v == 0.0f || w == 0.0f) {
        u = difference_of_products(cx, by, cy, bx);
        v = difference_of_products(ax, cy, ay, cx);
        w = difference_of_products(bx, ay, by, ax);
    }
    if ((u < 0.0f || v < 0.0f || w < 0.0f) && (u > 0.0f || v > 0.0f || w > 0.0f)) return 0;
    float det = u + v + w;
    if (det == 0.0f) return 0; // the ray lies in the triangle's plane, or a zero-area triangle

    float t_scaled = (u * az + v * bz + w * cz) * r->sz;
    if (det > 0.0f ? t_scaled <= 0.0f : t_scaled >= 0.0f) return 0; // behind the origin
    float inv_det = 1.0f / det;
    float t = t_scaled * inv_det;
    if (!(t > 0.0f && t < tmax)) return 0;
    *t_out = t;
    *b1_out = v * inv_det;
    *b2_out = w * inv_det;
    return 1;
}

// difference_of_products lane by lane.
MLT_FN float4 difference_of_products4(float4 a, float4 b, float4 c, float4 d) {
    float4 cd = c * d;
    float4 err = fma(-c, d, cd);
    float4 dop = fma(a, b, -cd);
    return dop + err;
}

// Sphere hit with 0 < t < tmax: the nearer root if it qualifies, else the farther one (so a ray
// starting inside finds the surface ahead of it).
MLT_FN int intersect_sphere(const PreparedRay* r, const MLT_GLOBAL Sphere* s, float tmax,
                            float* t_out) {
    float3 f = r->o - make_float3(s->center[0], s->center[1], s->center[2]);
    float radius = s->radius;
    float a = dot(r->d, r->d);
    float b_half = dot(f, r->d);
    float c = dot(f, f) - radius * radius;
    // b^2/4 - ac = a (r^2 - |l|^2), l the perpendicular from the centre to the ray: no
    // cancellation between b^2 and 4ac (Ray Tracing Gems ch. 7, eq. 10).
    float3 l = f - r->d * (b_half / a);
    float len_l = length(l);
    float disc = a * (radius - len_l) * (radius + len_l);
    if (!(disc >= 0.0f)) return 0;
    float root = sqrt(disc);
    float q = b_half >= 0.0f ? -(b_half + root) : -(b_half - root);
    if (q == 0.0f) return 0; // a tangent ray from a point on the surface
    float t0 = q / a;
    float t1 = c / q;
    if (t0 > t1) {
        float tmp = t0;
        t0 = t1;
        t1 = tmp;
    }
    if (t0 > 0.0f && t0 < tmax) {
        *t_out = t0;
        return 1;
    }
    if (t1 > 0.0f && t1 < tmax) {
        *t_out = t1;
        return 1;
    }
    return 0;
}

// Primitive `index`; on a hit closer than tmax fills *hit and returns 1.
MLT_FN int intersect_primitive(const MLT_GLOBAL Primitive* prims, const MLT_GLOBAL Vertex* verts,
                               const MLT_GLOBAL Sphere* spheres, const PreparedRay* r, uint index,
                               float tmax, Hit* hit) {
    const MLT_GLOBAL Primitive* p = prims + index;
    float t, b1 = 0.0f, b2 = 0.0f;
    int found;
    if (p->kind == MLT_PRIM_TRIANGLE)
        found = intersect_triangle(r, verts[p->v0].p, verts[p->v1].p, verts[p->v2].p, tmax, &t, &b1,
                                   &b2);
    else
        found = intersect_sphere(r, spheres + p->v0, tmax, &t);
    if (!found) return 0;
    hit->t = t;
    hit->prim = index;
    hit->b1 = b1;
    hit->b2 = b2;
    return 1;
}

// The closest hit with 0 < t < tmax among lanes [lane_first, lane_end) of a TriPack (types.h),
// or with any_hit != 0 the first found; fills *hit and returns 1. The four triangles are tested at
// once, each lane by intersect_triangle's arithmetic in the same order, so a lane's t and
// barycentrics are the bits intersect_triangle gives for its triangle (tests/test_bvh.cpp compares
// them). Ties go to the lowest lane, as a loop over the leaf's primitives in order gives them; a
// sphere lane is tested after the triangles, so a sphere and a triangle at exactly the same t
// resolve to the triangle.
MLT_FN int intersect_pack(const MLT_GLOBAL TriPack* pk, const MLT_GLOBAL Primitive* prims,
                          const MLT_GLOBAL Sphere* spheres, const PreparedRay* r, uint lane_first,
                          uint lane_end, float tmax, int any_hit, Hit* hit) {
#ifdef __OPENCL_C_VERSION__
#pragma OPENCL FP_CONTRACT OFF // as in intersect_triangle: watertightness
#endif
    const float4 zero = MLT_SPLAT4(0.0f);
    float4 az = vload4(0, pk->p[0][r->kz]) - r->oz;
    float4 bz = vload4(0, pk->p[1][r->kz]) - r->oz;
    float4 cz = vload4(0, pk->p[2][r->kz]) - r->oz;
    float4 ax = vload4(0, pk->p[0][r->kx]) - r->ox + r->sx * az;
    float4 ay = vload4(0, pk->p[0][r->ky]) - r->oy + r->sy * az;
    float4 bx = vload4(0, pk->p[1][r->kx]) - r->ox + r->sx * bz;
    float4 by = vload4(0, pk->p[1][r->ky]) - r->oy + r->sy * bz;
    float4 cx = vload4(0, pk->p[2][r->kx]) - r->ox + r->sx * cz;
    float4 cy = vload4(0, pk->p[2][r->ky]) - r->oy + r->sy * cz;

    float4 u = cx * by - cy * bx;
    float4 v = ax * cy - ay * cx;
    float4 w = bx * ay - by * ax;
    int4 exact = isequal(u, zero) | isequal(v, zero) | isequal(w, zero);
    if (any(exact)) { // sphere lanes (all zero) come here too; their det stays 0
        u = select(u, difference_of_products4(cx, by, cy, bx), exact);
        v = select(v, difference_of_products4(ax, cy, ay, cx), exact);
        w = select(w, difference_of_products4(bx, ay, by, ax), exact);
    }
    int4 outside = (isless(u, zero) | isless(v, zero) | isless(w, zero)) &
                   (isgreater(u, zero) | isgreater(v, zero) | isgreater(w, zero));
    float4 det = u + v + w;
    float4 t_scaled = (u * az + v * bz + w * cz) * r->sz;
    int4 det_pos = isgreater(det, zero);
    int4 behind =
        (det_pos & islessequal(t_scaled, zero)) | (~det_pos & isgreaterequal(t_scaled, zero));
    float4 inv_det = 1.0f / det;
    float4 t = t_scaled * inv_det;
    // The leaf's lanes: the others belong to other leaves of the node, or pad the pack.
    const float4 lane = MLT_LANES4;
    int4 mine = isgreaterequal(lane, MLT_SPLAT4((float)lane_first)) &
                isless(lane, MLT_SPLAT4((float)lane_end));
    int4 hits = mine & ~outside & ~isequal(det, zero) & ~behind & isgreater(t, zero) &
                isless(t, MLT_SPLAT4(tmax));
    int found = 0;
    if (any(hits)) {
        if (any_hit) return 1;
        float t_lane[4], b1_lane[4], b2_lane[4];
        vstore4(select(MLT_SPLAT4(MLT_INF), t, hits), 0, t_lane);
        vstore4(v * inv_det, 0, b1_lane);
        vstore4(w * inv_det, 0, b2_lane);
        for (int i = 0; i < 4; ++i) {
            if (!(t_lane[i] < tmax)) continue;
            tmax = t_lane[i];
            hit->t = t_lane[i];
            hit->prim = pk->prim[i];
            hit->b1 = b1_lane[i];
            hit->b2 = b2_lane[i];
            found = 1;
        }
    }
    // A lane's top bit marks a sphere (or a pack without triangles): rare, so one test skips it.
    if (any(vload4(0, (const MLT_GLOBAL int*)pk->prim))) {
        for (uint i = lane_first; i < lane_end; ++i) {
            uint index = pk->prim[i];
            if (!(index & MLT_PACK_SPHERE)) continue; // a leaf's lanes hold no padding
            index &= ~MLT_PACK_SPHERE;
            float ts;
            if (!intersect_sphere(r, spheres + prims[index].v0, tmax, &ts)) continue;
            if (any_hit) return 1;
            tmax = ts;
            hit->t = ts;
            hit->prim = index;
            hit->b1 = 0.0f;
            hit->b2 = 0.0f;
            found = 1;
        }
    }
    return found;
}

#endif // MLTEDIT_INTERSECT_H
