// envmap.h: the environment map of an infinite light - lookup, importance sampling by luminance
// and the matching solid-angle pdf.
//
// The map is a piecewise-constant function of (u, v) in [0,1]^2, one value per pixel (pbrt-v4's
// ImageInfiniteLight looks pixels up nearest too). Directions come from (u, v) by one of two
// parameterisations, in the light's frame:
//   equal-area (pbrt-v4): Clarberg's octahedral map, EqualAreaSquareToSphere; it preserves area,
//       so d omega = 4 pi du dv;
//   lat-long (pbrt-v3):   phi = 2 pi u, theta = pi v from +z; d omega = 2 pi^2 sin(theta) du dv.
// (u, v) is sampled with a 2D piecewise-constant distribution proportional to the pixels'
// luminance: a marginal CDF over rows, then the conditional CDF of the chosen row. The pdf of a
// pixel is taken from the same float CDFs the sampler inverts (w h times the two CDF steps), so
// sampling and pdf agree to the last bit, and p_omega = p_uv / (d omega / du dv).
//
// Buffer layout (floats, built by host/upload/envmap_distribution.cpp and uploaded in one buffer):
//   [0, 9)    world-to-light rotation, rows
//   [9, 12)   width, height, mapping (small integers, exact in float)
//   [12, 16)  zero
//   then      rgb: 3 w h, row-major from the top row (v = 0)
//   then      the marginal CDF over rows: h + 1 entries, 0 .. 1
//   then      each row's conditional CDF: h times w + 1 entries, 0 .. 1
#ifndef MLTEDIT_ENVMAP_H
#define MLTEDIT_ENVMAP_H

#include "kernels/shared/core/compat.h"
#include "kernels/shared/core/trig.h"

#define MLT_ENVMAP_HEADER 16u
#define MLT_ENVMAP_EQUAL_AREA 0u
#define MLT_ENVMAP_LATLONG 1u

// |x| with the sign of s (copysign, except that -0 counts as positive: a measure-zero edge).
MLT_FN float envmap_with_sign(float x, float s) {
    return s < 0.0f ? -fabs(x) : fabs(x);
}

// pbrt-v4's EqualAreaSquareToSphere (Clarberg, "Fast Equal-Area Mapping of the (Hemi)Sphere
// using SIMD", 2008): p in [0,1]^2 to a unit direction.
MLT_FN float3 equal_area_square_to_sphere(float2 p) {
    float u = 2.0f * p.x - 1.0f, v = 2.0f * p.y - 1.0f;
    float up = fabs(u), vp = fabs(v);
    float signed_distance = 1.0f - (up + vp);
    float d = fabs(signed_distance);
    float r = 1.0f - d;
    float phi = (r == 0.0f ? 1.0f : (vp - up) / r + 1.0f) * MLT_PI / 4.0f;
    float z = envmap_with_sign(1.0f - r * r, signed_distance);
    float cos_phi = envmap_with_sign(cos(phi), u);
    float sin_phi = envmap_with_sign(sin(phi), v);
    float s = r * sqrt(fmax(0.0f, 2.0f - r * r));
    return make_float3(cos_phi * s, sin_phi * s, z);
}

// The inverse, pbrt-v4's EqualAreaSphereToSquare, with atan evaluated by atan2 rather than by
// pbrt's polynomial (which is accurate to ~1e-6 and would shift pixel boundaries by as much).
MLT_FN float2 equal_area_sphere_to_square(float3 d) {
    float x = fabs(d.x), y = fabs(d.y), z = fabs(d.z);
    float r = sqrt(fmax(0.0f, 1.0f - z));
    float phi = atan2(fmin(x, y), fmax(x, y)) * (2.0f / MLT_PI);
    if (x < y) phi = 1.0f - phi;
    float v = phi * r;
    float u = r - v;
    if (d.z < 0.0f) {
        float t = u;
        u = 1.0f - v;
        v = 1.0f - t;
    }
    u = envmap_with_sign(u, d.x);
    v = envmap_with_sign(v, d.y);
    return make_float2(0.5f * (u + 1.0f), 0.5f * (v + 1.0f));
}

// The largest i in [0, n) with cdf[i] <= u, for a CDF of n + 1 entries from 0 to 1 and u in
// [0, 1): an interval of zero width is never returned.
MLT_FN uint envmap_cdf_find(const MLT_GLOBAL float* cdf, uint n, float u) {
    uint lo = 0u, hi = n - 1u;
    while (lo < hi) {
        uint mid = (lo + hi + 1u) / 2u;
        if (cdf[mid] <= u)
            lo = mid;
        else
            hi = mid - 1u;
    }
    return lo;
}

MLT_FN uint envmap_width(const MLT_GLOBAL float* map) {
    return (uint)map[9];
}
MLT_FN uint envmap_height(const MLT_GLOBAL float* map) {
    return (uint)map[10];
}
MLT_FN uint envmap_mapping(const MLT_GLOBAL float* map) {
    return (uint)map[11];
}
MLT_FN const MLT_GLOBAL float* envmap_marginal(const MLT_GLOBAL float* map) {
    return map + MLT_ENVMAP_HEADER + 3u * envmap_width(map) * envmap_height(map);
}
MLT_FN const MLT_GLOBAL float* envmap_conditional(const MLT_GLOBAL float* map, uint row) {
    return envmap_marginal(map) + envmap_height(map) + 1u + row * (envmap_width(map) + 1u);
}

// The pdf in (u, v) of pixel (x, y): w h times the probability the two CDFs give it.
MLT_FN float envmap_pixel_pdf_uv(const MLT_GLOBAL float* map, uint x, uint y) {
    uint w = envmap_width(map), h = envmap_height(map);
    const MLT_GLOBAL float* m = envmap_marginal(map);
    const MLT_GLOBAL float* c = envmap_conditional(map, y);
    return (float)w * (float)h * (m[y + 1u] - m[y]) * (c[x + 1u] - c[x]);
}

MLT_FN float3 envmap_pixel_rgb(const MLT_GLOBAL float* map, uint x, uint y) {
    const MLT_GLOBAL float* p = map + MLT_ENVMAP_HEADER + 3u * (y * envmap_width(map) + x);
    return make_float3(p[0], p[1], p[2]);
}

MLT_FN float3 envmap_to_light(const MLT_GLOBAL float* m, float3 d) {
    return make_float3(m[0] * d.x + m[1] * d.y + m[2] * d.z, m[3] * d.x + m[4] * d.y + m[5] * d.z,
                       m[6] * d.x + m[7] * d.y + m[8] * d.z);
}

MLT_FN float3 envmap_to_world(const MLT_GLOBAL float* m, float3 d) {
    return make_float3(m[0] * d.x + m[3] * d.y + m[6] * d.z, m[1] * d.x + m[4] * d.y + m[7] * d.z,
                       m[2] * d.x + m[5] * d.y + m[8] * d.z);
}

// The map position of unit light-space direction wl, and d omega / (du dv) there.
MLT_FN float2 envmap_dir_to_uv(uint mapping, float3 wl, float* jacobian) {
    if (mapping == MLT_ENVMAP_EQUAL_AREA) {
        *jacobian = 4.0f * MLT_PI;
        return equal_area_sphere_to_square(wl);
    }
    float sin_t = sqrt(wl.x * wl.x + wl.y * wl.y);
    float theta = acos(clamp(wl.z, -1.0f, 1.0f));
    float phi = atan2(wl.y, wl.x);
    if (phi < 0.0f) phi += 2.0f * MLT_PI;
    *jacobian = 2.0f * MLT_PI * MLT_PI * sin_t;
    return make_float2(phi * (0.5f * MLT_INV_PI), theta * MLT_INV_PI);
}

// The pixel holding (u, v), nearest lookup with the edges clamped.
MLT_FN uint envmap_texel(float t, uint n) {
    int i = (int)(t * (float)n);
    return i < 0 ? 0u : ((uint)i >= n ? n - 1u : (uint)i);
}

// Radiance (before the light's multiplier L) and solid-angle pdf of world direction w.
MLT_FN float3 envmap_lookup(const MLT_GLOBAL float* map, float3 w, float* pdf) {
    float3 wl = normalize(envmap_to_light(map, w));
    float jacobian;
    float2 uv = envmap_dir_to_uv(envmap_mapping(map), wl, &jacobian);
    uint x = envmap_texel(uv.x, envmap_width(map));
    uint y = envmap_texel(uv.y, envmap_height(map));
    *pdf = jacobian > 0.0f ? envmap_pixel_pdf_uv(map, x, y) / jacobian : 0.0f;
    return envmap_pixel_rgb(map, x, y);
}

// Samples a world direction by the map's luminance. Returns 0 where no direction results (the
// lat-long poles, where the pdf would be infinite).
MLT_FN int envmap_sample(const MLT_GLOBAL float* map, float2 u, float3* w, float3* rgb,
                         float* pdf) {
    const float below_one = 0.99999994f;
    uint wd = envmap_width(map), ht = envmap_height(map);
    const MLT_GLOBAL float* m = envmap_marginal(map);
    float uy = fmin(u.y, below_one), ux = fmin(u.x, below_one);
    uint y = envmap_cdf_find(m, ht, uy);
    const MLT_GLOBAL float* c = envmap_conditional(map, y);
    uint x = envmap_cdf_find(c, wd, ux);
    // The position within the pixel, uniform: the remainder of u in the chosen interval.
    float dy = fmin((uy - m[y]) / (m[y + 1u] - m[y]), below_one);
    float dx = fmin((ux - c[x]) / (c[x + 1u] - c[x]), below_one);
    float2 uv = make_float2(((float)x + dx) / (float)wd, ((float)y + dy) / (float)ht);
    float3 wl;
    float jacobian;
    if (envmap_mapping(map) == MLT_ENVMAP_EQUAL_AREA) {
        wl = equal_area_square_to_sphere(uv);
        jacobian = 4.0f * MLT_PI;
    } else {
        // theta = pi v, phi = 2 pi u (trig.h: no general argument reduction)
        float2 sc_t = sincos_2pi(0.5f * uv.y), sc_p = sincos_2pi(uv.x);
        float sin_t = sc_t.x;
        wl = make_float3(sin_t * sc_p.y, sin_t * sc_p.x, sc_t.y);
        jacobian = 2.0f * MLT_PI * MLT_PI * sin_t;
    }
    if (!(jacobian > 0.0f)) return 0;
    *w = normalize(envmap_to_world(map, wl));
    *rgb = envmap_pixel_rgb(map, x, y);
    *pdf = envmap_pixel_pdf_uv(map, x, y) / jacobian;
    return *pdf > 0.0f;
}

#endif // MLTEDIT_ENVMAP_H
