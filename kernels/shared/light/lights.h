// lights.h: light selection, next-event sampling and the matching pdfs for emission hits.
//
// Every pdf is a solid-angle pdf at the shading point with the light-selection probability
// included (ALGORITHM.md §2: p_A d^2 / |cos theta_k| for area lights). Point and distant lights are
// delta lights: their radiance and pdf carry one delta factor each (dual.h), so BSDF sampling can
// never realise them and their MIS weight is 1 automatically.
//
// Triangles are sampled uniformly by area, spheres by the cone they subtend (see area_light_pdf);
// the infinite light uniformly over the sphere of directions, or by its environment map's
// luminance (envmap.h). A spot light is a point light whose intensity falls off with the angle
// from its axis as pbrt-v4's SpotLight: I smoothstep(cos theta, cos_outer, cos_inner).
#ifndef MLTEDIT_LIGHTS_H
#define MLTEDIT_LIGHTS_H

#include "kernels/shared/core/dual.h"
#include "kernels/shared/geometry/bvh_traverse.h"
#include "kernels/shared/light/envmap_sampling.h"
#include "kernels/shared/core/sampling.h"
#include "kernels/shared/geometry/scene_view.h"
#include "kernels/shared/geometry/surface.h"
#include "kernels/shared/core/vecmath.h"

typedef struct {
    float3 wi;      // unit direction from the shading point towards the light
    float3 p_light; // sampled point (area, point lights)
    float3 n_light; // emitter's geometric normal at p_light (area lights), else 0
    uint finite;    // 1: shadow ray ends at p_light; 0: direction only (distant, infinite)
    DualRGB Le;     // radiance arriving along -wi (point: intensity / d^2)
    DualF pdf;      // solid-angle pdf including the selection probability
} LightSample;

// Index of the light chosen by u: the smallest i with u < cdf[i].
MLT_FN uint light_select(const MLT_GLOBAL float* cdf, uint n, float u) {
    uint lo = 0u, hi = n - 1u;
    while (lo < hi) {
        uint mid = (lo + hi) / 2u;
        if (u < cdf[mid])
            hi = mid;
        else
            lo = mid + 1u;
    }
    return lo;
}

// Radiance leaving an area light along w (unit, away from the surface) with geometric normal ng.
MLT_FN float3 area_light_radiance(const Light* light, float3 ng, float3 w) {
    if (light->twosided == 0u && dot(ng, w) <= 0.0f) return make_float3(0.0f, 0.0f, 0.0f);
    return load_float3_private(light->L);
}

// Solid-angle pdf of next-event estimation choosing the infinite light and direction w.
MLT_FN float light_pdf_infinite(const SceneView* sc, const Light* light, float3 w) {
    if (light->envmap == 0u) return light->select_prob * MLT_INV_4PI;
    float pdf;
    envmap_lookup(sc->envmap, w, &pdf);
    return light->select_prob * pdf;
}

// Radiance the infinite light sends along -w (w: the direction from the scene towards it).
MLT_FN float3 infinite_light_radiance(const SceneView* sc, const Light* light, float3 w) {
    float3 L = load_float3_private(light->L);
    if (light->envmap == 0u) return L;
    float pdf;
    return L * envmap_lookup(sc->envmap, w, &pdf);
}

// pbrt-v4's SmoothStep(x, a, b): 0 below a, 1 above b, 3t^2 - 2t^3 between.
MLT_FN float smooth_step(float x, float a, float b) {
    if (a == b) return x < a ? 0.0f : 1.0f;
    float t = clamp((x - a) / (b - a), 0.0f, 1.0f);
    return t * t * (3.0f - 2.0f * t);
}

// The fraction of a spot light's intensity emitted along unit direction w (away from the light).
MLT_FN float spot_falloff(const Light* light, float3 w) {
    float cos_t = dot(w, load_float3_private(light->axis));
    return smooth_step(cos_t, light->cos_outer, light->cos_inner);
}

// Spheres seen from outside are sampled uniformly within the cone they subtend (pbrt-v4's
// Sphere::Sample): far less variance than area sampling for small, bright spheres. From inside,
// and for triangles, points are uniform by area. One pdf function serves next-event estimation and
// emitter hits, so both techniques of a path agree on it exactly.
MLT_FN int sphere_cone_visible(Sphere s, float3 ref, float* sin2_max, float3* wc, float* dc) {
    float3 d = load_float3_private(s.center) - ref;
    float dc2 = dot(d, d);
    float r2 = s.radius * s.radius;
    if (dc2 <= r2 * 1.0001f) return 0;
    *dc = sqrt(dc2);
    *wc = d / *dc;
    *sin2_max = r2 / dc2;
    return 1;
}

// 1 - cos(theta_max), accurate for tiny cones (Taylor expansion below ~1.5 degrees).
MLT_FN float cone_one_minus_cos(float sin2_max) {
    return sin2_max < 0.00068523f ? 0.5f * sin2_max : 1.0f - safe_sqrt(1.0f - sin2_max);
}

// Solid-angle pdf at `ref` of the light point p_light with geometric normal n_light.
MLT_FN float area_light_pdf(const SceneView* sc, const Light* light, float3 ref, float3 p_light,
                            float3 n_light) {
    if (light->shape == MLT_AREA_SPHERE) {
        float sin2_max, dc;
        float3 wc;
        if (sphere_cone_visible(sc->spheres[sc->prims[light->prim].v0], ref, &sin2_max, &wc, &dc))
            return light->select_prob / (2.0f * MLT_PI * cone_one_minus_cos(sin2_max));
    }
    float3 d = p_light - ref;
    float dist2 = dot(d, d);
    float cos_l = fabs(dot(n_light, d)) / sqrt(dist2);
    if (!(cos_l > 0.0f) || light->area <= 0.0f) return 0.0f;
    return light->select_prob / light->area * dist2 / cos_l;
}

// A light point for next-event estimation from `ref`, with its geometric normal oriented as
// surface_at orients it (so that emission sidedness agrees between sampling and hitting).
MLT_FN void sample_area_light_point(const SceneView* sc, const Light* light, float3 ref, float2 u,
                                    float3* p, float3* n) {
    if (light->shape == MLT_AREA_TRIANGLE) {
        float2 b = sample_uniform_triangle(u);
        *p = load_float3_private(light->pos_dir) + load_float3_private(light->edge1) * b.x +
             load_float3_private(light->edge2) * b.y;
        *n = load_float3_private(light->axis);
        return;
    }
    if (light->shape == MLT_AREA_SPHERE) {
        Primitive prim = sc->prims[light->prim];
        Sphere sph = sc->spheres[prim.v0];
        float3 c = load_float3_private(sph.center);
        float sin2_max, dc;
        float3 wc, dir;
        if (sphere_cone_visible(sph, ref, &sin2_max, &wc, &dc)) {
            // Direction within the cone, then the point where it meets the sphere, expressed by
            // its angle alpha from the centre as seen from the sphere (pbrt-v4, Sphere::Sample).
            float one_minus_cos = cone_one_minus_cos(sin2_max);
            float cos_t = 1.0f - u.x * one_minus_cos;
            float sin2_t = sin2_max < 0.00068523f ? sin2_max * u.x : 1.0f - cos_t * cos_t;
            if (sin2_max < 0.00068523f) cos_t = safe_sqrt(1.0f - sin2_t);
            float cos_a = sin2_t / sqrt(sin2_max) + cos_t * safe_sqrt(1.0f - sin2_t / sin2_max);
            float sin_a = safe_sqrt(1.0f - cos_a * cos_a);
            float2 sc = sincos_2pi(u.y); // phi = 2 pi u1
            Frame f = frame_from_normal(-wc);
            dir = frame_to_world(f, make_float3(sin_a * sc.y, sin_a * sc.x, cos_a));
        } else {
            dir = sample_uniform_sphere(u);
        }
        dir = normalize(dir);
        *p = c + dir * sph.radius;
        *n = (prim.flags & MLT_PRIM_FLIP_NORMAL) ? -dir : dir;
        return;
    }
    float2 b = sample_uniform_triangle(u);
    Hit hit;
    hit.t = 0.0f;
    hit.prim = light->prim;
    hit.b1 = b.x;
    hit.b2 = b.y;
    SurfacePoint sp = surface_at_triangle(sc->prims + light->prim, sc->verts, hit);
    *p = sp.p;
    *n = sp.ng;
}

// Samples a light for next-event estimation from point p. Returns 0 when the sample carries
// nothing (back face of a one-sided emitter, zero pdf).
MLT_FN int sample_light(const SceneView* sc, float3 p, float u_select, float2 u, LightSample* out) {
    uint index = light_select(sc->light_cdf, sc->info.num_lights, u_select);
    Light light = sc->lights[index];
    if (light.select_prob <= 0.0f) return 0;
    float3 L = load_float3_private(light.L);
    out->n_light = make_float3(0.0f, 0.0f, 0.0f);
    if (light.type == MLT_LIGHT_AREA) {
        float3 pl, nl;
        sample_area_light_point(sc, &light, p, u, &pl, &nl);
        float3 d = pl - p;
        float dist = length(d);
        if (!(dist > 0.0f)) return 0;
        out->wi = d / dist;
        out->p_light = pl;
        out->n_light = nl;
        out->finite = 1u;
        float3 Le = area_light_radiance(&light, nl, -out->wi);
        float pdf = area_light_pdf(sc, &light, p, pl, nl);
        if (max_component(Le) <= 0.0f || !(pdf > 0.0f) || isinf(pdf)) return 0;
        out->Le = dual_rgb(0, Le);
        out->pdf = dual_f(0, pdf);
        return 1;
    }
    if (light.type == MLT_LIGHT_POINT || light.type == MLT_LIGHT_SPOT) {
        float3 pl = load_float3_private(light.pos_dir);
        float3 d = pl - p;
        float dist2 = dot(d, d);
        if (!(dist2 > 0.0f)) return 0;
        out->wi = d / sqrt(dist2);
        if (light.type == MLT_LIGHT_SPOT) {
            float falloff = spot_falloff(&light, -out->wi);
            if (!(falloff > 0.0f)) return 0;
            L *= falloff;
        }
        out->p_light = pl;
        out->finite = 1u;
        out->Le = dual_rgb(1, L / dist2);
        out->pdf = dual_f(1, light.select_prob);
        return 1;
    }
    if (light.type == MLT_LIGHT_DISTANT) {
        out->wi = load_float3_private(light.pos_dir);
        out->p_light = p;
        out->finite = 0u;
        out->Le = dual_rgb(1, L);
        out->pdf = dual_f(1, light.select_prob);
        return 1;
    }
    // MLT_LIGHT_INFINITE
    out->p_light = p;
    out->finite = 0u;
    if (light.envmap != 0u) {
        float3 rgb;
        float pdf;
        if (!envmap_sample(sc->envmap, u, &out->wi, &rgb, &pdf)) return 0;
        out->Le = dual_rgb(0, L * rgb);
        out->pdf = dual_f(0, light.select_prob * pdf);
        return max_component(L * rgb) > 0.0f;
    }
    out->wi = sample_uniform_sphere(u);
    out->Le = dual_rgb(0, L);
    out->pdf = dual_f(0, light.select_prob * MLT_INV_4PI);
    return 1;
}

// Is the segment from the shading point to the light sample blocked?
MLT_FN int light_sample_occluded(const SceneView* sc, SurfacePoint sp, const LightSample* ls) {
    Ray ray;
    ray.o = offset_ray_origin(sp.p, sp.ng, ls->wi);
    if (ls->finite) {
        // End the segment just off the emitter too, so that it does not hit the light itself.
        float3 target = ls->p_light;
        if (dot(ls->n_light, ls->n_light) > 0.0f)
            target = offset_ray_origin(ls->p_light, ls->n_light, -ls->wi);
        float3 d = target - ray.o;
        float dist = length(d);
        if (!(dist > 0.0f)) return 1;
        ray.d = d / dist;
        ray.tmax = dist;
    } else {
        ray.d = ls->wi;
        ray.tmax = MLT_INF;
    }
    return scene_occluded(sc->nodes, sc->packs, sc->prims, sc->spheres, ray);
}

#endif // MLTEDIT_LIGHTS_H
