// microfacet.h: the anisotropic Trowbridge-Reitz (GGX) distribution of microfacet normals, its
// Smith masking-shadowing and the sampling of visible normals. pbrt-v4, "Roughness Using
// Microfacet Theory": TrowbridgeReitzDistribution.
//
// All vectors live in the local shading frame (z = shading normal); alpha_x scales the tangent
// (x) axis and alpha_y the bitangent (y) axis.
//
// D(wm) = 1 / (pi ax ay cos^4 theta (1 + tan^2 theta (cos^2 phi / ax^2 + sin^2 phi / ay^2))^2).
// Multiplying out cos^4 theta for a unit wm gives the form used here, which has no tangent:
//   D(wm) = 1 / (pi ax ay (x^2 / ax^2 + y^2 / ay^2 + z^2)^2).
// Smith: Lambda(w) = (sqrt(1 + alpha^2 tan^2 theta) - 1) / 2 with
// alpha^2 tan^2 theta = (ax^2 x^2 + ay^2 y^2) / z^2. Writing r(w) = sqrt(z^2 + ax^2 x^2 + ay^2
// y^2):
//   G1(w) = 1 / (1 + Lambda(w))          = 2 |z| / (|z| + r(w)),
//   G(wo, wi) = 1 / (1 + Lambda(wo) + Lambda(wi)) = 2 |zo| |zi| / (|zi| r(wo) + |zo| r(wi)),
// (height-correlated masking-shadowing), both going to 0 at grazing instead of dividing by zero.
// Distribution of normals visible from w (Heitz 2018):
//   D_w(wm) = G1(w) / |cos theta_w| D(wm) |w . wm| = 2 / (|z| + r(w)) D(wm) |w . wm|.
#ifndef MLTEDIT_MICROFACET_H
#define MLTEDIT_MICROFACET_H

#include "kernels/shared/core/compat.h"
#include "kernels/shared/core/sampling.h"
#include "kernels/shared/core/types.h"

typedef struct {
    float ax, ay;
} Ggx;

MLT_FN Ggx ggx_make(float alpha_x, float alpha_y) {
    Ggx g;
    g.ax = alpha_x;
    g.ay = alpha_y;
    return g;
}

// Below MLT_SMOOTH_ALPHA the lobe is treated as a delta (pbrt-v4's EffectivelySmooth).
MLT_FN int ggx_is_smooth(Ggx g) {
    return fmax(g.ax, g.ay) < MLT_SMOOTH_ALPHA;
}

MLT_FN float ggx_d(Ggx g, float3 wm) {
    float x = wm.x / g.ax, y = wm.y / g.ay;
    float s = x * x + y * y + wm.z * wm.z;
    return 1.0f / (MLT_PI * g.ax * g.ay * s * s);
}

// r(w) of the header comment: |w| after stretching the tangent plane by alpha.
MLT_FN float ggx_stretched_length(Ggx g, float3 w) {
    float x = g.ax * w.x, y = g.ay * w.y;
    return sqrt(x * x + y * y + w.z * w.z);
}

MLT_FN float ggx_g1(Ggx g, float3 w) {
    float z = fabs(w.z);
    float den = z + ggx_stretched_length(g, w);
    return den > 0.0f ? 2.0f * z / den : 0.0f;
}

MLT_FN float ggx_g(Ggx g, float3 wo, float3 wi) {
    float zo = fabs(wo.z), zi = fabs(wi.z);
    float den = zi * ggx_stretched_length(g, wo) + zo * ggx_stretched_length(g, wi);
    return den > 0.0f ? 2.0f * zo * zi / den : 0.0f;
}

// D_w(wm): density of the normals visible from w, in solid angle of wm. Its support is
// w . wm > 0 after flipping w to the upper hemisphere; the caller (the BSDFs) discards back-facing
// microfacets, so |w . wm| is used as pbrt-v4's PDF(w, wm) does.
MLT_FN float ggx_visible_pdf(Ggx g, float3 w, float3 wm) {
    float den = fabs(w.z) + ggx_stretched_length(g, w);
    return den > 0.0f ? 2.0f / den * ggx_d(g, wm) * fabs(dot(w, wm)) : 0.0f;
}

// Samples a microfacet normal (in the upper hemisphere) from D_w, w on either side: stretch w into
// the configuration where alpha = 1, sample the projected hemisphere seen from there (a disk
// whose far half is squashed by (1 + cos theta) / 2), lift to the hemisphere and unstretch.
MLT_FN float3 ggx_sample_wm(Ggx g, float3 w, float2 u) {
    float3 wh = normalize(make_float3(g.ax * w.x, g.ay * w.y, w.z));
    if (wh.z < 0.0f) wh = -wh;
    float3 t1 = wh.z < 0.99999f ? normalize(cross(make_float3(0.0f, 0.0f, 1.0f), wh))
                                : make_float3(1.0f, 0.0f, 0.0f);
    float3 t2 = cross(wh, t1);
    float2 p = sample_uniform_disk_polar(u);
    float h = sqrt(fmax(0.0f, 1.0f - p.x * p.x));
    float s = 0.5f * (1.0f + wh.z);
    float py = (1.0f - s) * h + s * p.y;
    float pz = sqrt(fmax(0.0f, 1.0f - p.x * p.x - py * py));
    float3 nh = t1 * p.x + t2 * py + wh * pz;
    return normalize(make_float3(g.ax * nh.x, g.ay * nh.y, fmax(1e-6f, nh.z)));
}

#endif // MLTEDIT_MICROFACET_H
