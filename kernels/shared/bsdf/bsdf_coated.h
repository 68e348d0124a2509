// bsdf_coated.h: the dielectric coat shared by the two layered materials, coated diffuse
// (bsdf_coated_diffuse.h) and coated conductor (bsdf_coated_conductor.h), deterministic analytic
// layer models.
//
// pbrt-v4's LayeredBxDF estimates the layer stochastically (a random walk between the two
// interfaces, whose f and pdf are themselves Monte Carlo estimates). The path sampler needs exact
// values and marginal pdfs (MIS, the four-technique weights of ALGORITHM.md §2, lobe identities),
// so mltedit evaluates closed forms instead. Both materials are two-sided (pbrt-v4: twoSided =
// true): for wo.z < 0 both directions are mirrored to the upper side. The coat has no thickness
// and no medium: pbrt-v4's thickness (its exp(-thickness / |cos|) attenuation per crossing,
// about 1-3% at the default 0.01), albedo and g are accepted but not simulated.
//
// Notation: eta is the coat's IOR, c_o = |cos theta_o|, F(c) = FrDielectric(c, eta), F_o = F(c_o).
//
// The coat's reflection. Smooth (alpha < MLT_SMOOTH_ALPHA): a delta lobe in the mirror direction
// with weight F_o (times the tint, coated diffuse only). Rough: Torrance-Sparrow with GGX as the
// rough conductor (bsdf_conductor.h), but with the Fresnel factor capped by the macro-surface's,
//   f_c = D(wm) G(wo, wi) min(F(wo . wm), F_o, F_i) / (4 c_o c_i),
// which is reciprocal and keeps the coat's albedo at or below F_o (G <= G1(wo) and the visible
// normals integrate to 1), so that the light entering the layer, (1 - F_o), bounds what the base
// may return. Without the cap a rough coat near normal incidence reflects slightly more than F_o
// (tilted microfacets see larger Fresnel angles) and the sum could exceed 1. The cap only bites
// where the half-vector angle exceeds both macro angles; it lowers those highlights a little
// (e.g. theta_o = 40, theta_i = 85 degrees: F(wo . wm) <= 0.13 becomes F_o = 0.042).
//
// Lobe selection: the coat with probability P_c = w_c / (w_c + w_b), w_c = F_o (times the mean
// tint), w_b the base's mean weight over channels (each material's header). The pdf is the exact
// marginal P_c pdf_c + (1 - P_c) pdf_b of the two lobes; a delta lobe adds (1, probability) by
// identity (MLT_LOBE_REFLECT, bsdf.h).
#ifndef MLTEDIT_BSDF_COATED_H
#define MLTEDIT_BSDF_COATED_H

#include "kernels/shared/bsdf/bsdf_conductor.h"
#include "kernels/shared/bsdf/bsdf_lobes.h"
#include "kernels/shared/bsdf/fresnel.h"
#include "kernels/shared/bsdf/microfacet.h"
#include "kernels/shared/core/sampling.h"
#include "kernels/shared/core/types.h"
#include "kernels/shared/core/vecmath.h"

MLT_FN float mean3(float3 v) {
    return (v.x + v.y + v.z) * (1.0f / 3.0f);
}

MLT_FN int coat_is_smooth(const Material* m) {
    return ggx_is_smooth(ggx_make(m->alpha_x, m->alpha_y));
}

// w mirrored to the upper side when `flip` (the two-sided convention).
MLT_FN float3 coat_upper(float3 w, int flip) {
    return flip ? make_float3(w.x, w.y, -w.z) : w;
}

// The rough coat's reflection (without tint) and its own lobe pdf, wo and wi on the upper side.
MLT_FN float coat_rough_eval(const Material* m, float3 wo, float3 wi, float F_o, float F_i,
                             float* pdf) {
    *pdf = 0.0f;
    if (wo.z <= 0.0f || wi.z <= 0.0f) return 0.0f;
    float3 wm = normalize(wo + wi);
    float cos_om = dot(wo, wm);
    if (!(cos_om > 0.0f)) return 0.0f;
    Ggx g = ggx_make(m->alpha_x, m->alpha_y);
    float F = fmin(fr_dielectric(cos_om, m->eta), fmin(F_o, F_i));
    *pdf = ggx_visible_pdf(g, wo, wm) / (4.0f * cos_om);
    return ggx_d(g, wm) * ggx_g(g, wo, wi) * F / (4.0f * wo.z * wi.z);
}

// Samples the rough coat's reflection for wo on the upper side; 0 below the horizon.
MLT_FN int coat_rough_sample(const Material* m, float3 wo, float2 u, float3* wi) {
    return conductor_lobe_sample(ggx_make(m->alpha_x, m->alpha_y), wo, u, wi);
}

// A layered sample (ok, and *delta when its lobe is a delta lobe in the mirror direction) as a
// sampled direction and lobe identity.
MLT_FN int coat_sampled(int ok, int delta, float3 wo, float3* wi, uint* lobe) {
    if (ok && delta) {
        *wi = specular_reflect_dir(wo);
        *lobe = MLT_LOBE_REFLECT;
    }
    return ok;
}

#endif // MLTEDIT_BSDF_COATED_H
