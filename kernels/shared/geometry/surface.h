// surface.h: the local geometry at a ray hit, and robust origins for rays that leave it.
//
// Normal conventions follow pbrt-v4: a triangle's geometric normal is cross(p1 - p0, p2 - p0),
// negated by MLT_PRIM_FLIP_NORMAL; when the mesh carries shading normals the geometric normal is
// then turned to the hemisphere of the interpolated shading normal (so mesh normals decide the
// orientation). A sphere's normal points outwards unless flipped.
#ifndef MLTEDIT_SURFACE_H
#define MLTEDIT_SURFACE_H

#include "kernels/shared/geometry/intersect.h"

typedef struct {
    float3 p;  // hit point
    float3 ng; // unit geometric normal
    float3 ns; // unit shading normal (ng where the mesh has none)
    float2
        uv; // interpolated vertex uv (triangles), spherical (u = phi / 2pi, v = z-angle) on spheres
} SurfacePoint;

MLT_FN SurfacePoint surface_at_triangle(const MLT_GLOBAL Primitive* prim,
                                        const MLT_GLOBAL Vertex* verts, Hit hit) {
    const MLT_GLOBAL Vertex* v0 = verts + prim->v0;
    const MLT_GLOBAL Vertex* v1 = verts + prim->v1;
    const MLT_GLOBAL Vertex* v2 = verts + prim->v2;
    float b0 = 1.0f - hit.b1 - hit.b2;
    float3 p0 = make_float3(v0->p[0], v0->p[1], v0->p[2]);
    float3 p1 = make_float3(v1->p[0], v1->p[1], v1->p[2]);
    float3 p2 = make_float3(v2->p[0], v2->p[1], v2->p[2]);
    SurfacePoint sp;
    // Interpolating the vertices keeps p on the triangle to within a few ulps; o + t d would
    // carry the error of t times |d|.
    sp.p = p0 * b0 + p1 * hit.b1 + p2 * hit.b2;
    float3 ng = normalize(cross(p1 - p0, p2 - p0));
    if (prim->flags & MLT_PRIM_FLIP_NORMAL) ng = -ng;
    sp.ns = ng;
    if (prim->flags & MLT_PRIM_HAS_NORMALS) {
        float3 ns = make_float3(v0->n[0], v0->n[1], v0->n[2]) * b0 +
                    make_float3(v1->n[0], v1->n[1], v1->n[2]) * hit.b1 +
                    make_float3(v2->n[0], v2->n[1], v2->n[2]) * hit.b2;
        float len2 = dot(ns, ns);
        if (len2 > 0.0f) {
            sp.ns = ns / sqrt(len2);
            if (dot(ng, sp.ns) < 0.0f) ng = -ng;
        }
    }
    sp.ng = ng;
    sp.uv = make_float2(v0->uv[0] * b0 + v1->uv[0] * hit.b1 + v2->uv[0] * hit.b2,
                        v0->uv[1] * b0 + v1->uv[1] * hit.b1 + v2->uv[1] * hit.b2);
    // pbrt-v4's default uv of a triangle without them: (0,0), (1,0), (1,1) at its corners.
    if (!(prim->flags & MLT_PRIM_HAS_UV)) sp.uv = make_float2(hit.b1 + hit.b2, hit.b2);
    return sp;
}

MLT_FN SurfacePoint surface_at_sphere(const MLT_GLOBAL Primitive* prim,
                                      const MLT_GLOBAL Sphere* sphere, Ray ray, Hit hit) {
    float3 c = make_float3(sphere->center[0], sphere->center[1], sphere->center[2]);
    float3 rel = ray.o + ray.d * hit.t - c;
    float len = length(rel);
    float3 n = len > 0.0f ? rel / len : make_float3(0.0f, 0.0f, 1.0f);
    SurfacePoint sp;
    // Reprojecting onto the sphere removes the error that t carries along the ray (pbrt-v4).
    sp.p = c + n * sphere->radius;
    sp.ng = (prim->flags & MLT_PRIM_FLIP_NORMAL) ? -n : n;
    sp.ns = sp.ng;
    float phi = atan2(n.y, n.x);
    if (phi < 0.0f) phi += 2.0f * MLT_PI;
    sp.uv =
        make_float2(phi * (0.5f * MLT_INV_PI), 1.0f - acos(clamp(n.z, -1.0f, 1.0f)) * MLT_INV_PI);
    return sp;
}

MLT_FN SurfacePoint surface_at(const MLT_GLOBAL Primitive* prims, const MLT_GLOBAL Vertex* verts,
                               const MLT_GLOBAL Sphere* spheres, Ray ray, Hit hit) {
    const MLT_GLOBAL Primitive* prim = prims + hit.prim;
    if (prim->kind == MLT_PRIM_TRIANGLE) return surface_at_triangle(prim, verts, hit);
    return surface_at_sphere(prim, spheres + prim->v0, ray, hit);
}

// Wächter and Binder, "A Fast and Robust Method for Avoiding Self-Intersection" (Ray Tracing
// Gems ch. 6): move each lane by a fixed number of ulps along the normal, which scales with the
// lane's magnitude as the hit point's rounding error does; near zero, where ulps vanish, use a
// small absolute step instead.
MLT_FN float offset_lane(float p, float n) {
    const float origin = 1.0f / 32.0f;
    const float float_scale = 1.0f / 65536.0f;
    const float int_scale = 256.0f;
    int of = (int)(int_scale * n);
    float moved = as_float(as_int(p) + (p < 0.0f ? -of : of));
    return fabs(p) < origin ? p + float_scale * n : moved;
}

#ifdef __OPENCL_C_VERSION__
// offset_lane in eight lanes (kernels/shared/integrator/path_lanes.h).
MLT_FN float8 offset_lane8(float8 p, float8 n) {
    const int8 of = convert_int8(256.0f * n); // truncation, as (int) does
    const int8 ip = as_int8(p);
    const float8 moved = as_float8(select(ip + of, ip - of, p < 0.0f));
    return select(moved, p + (1.0f / 65536.0f) * n, fabs(p) < 1.0f / 32.0f);
}
#endif

// p moved off the surface with geometric normal ng to the side that `dir` points into.
MLT_FN float3 offset_ray_origin(float3 p, float3 ng, float3 dir) {
    float3 n = dot(ng, dir) < 0.0f ? -ng : ng;
    return make_float3(offset_lane(p.x, n.x), offset_lane(p.y, n.y), offset_lane(p.z, n.z));
}

#endif // MLTEDIT_SURFACE_H
