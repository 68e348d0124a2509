// bsdf.h: the BSDF of a Material, dispatched on Material.type: evaluation, sampling and the delta
// lobe identities that let two scenes' BSDFs be compared at one vertex (ALGORITHM.md §2).
//
// All directions are unit vectors in the local shading frame (z = shading normal), pointing away
// from the surface; every BSDF is two-sided, so wo.z may be negative. Radiance transport mode.
//
// Values and pdfs are (n, v) pairs (dual.h). Non-delta lobes give n = 0. A delta lobe gives
// f = (1, weight / |cos theta_i|) and pdf = (1, probability of choosing it), so f |cos| / pdf is
// the usual sample weight. The pdf is the marginal over the lobes: choice probability times lobe
// pdf, summed. A delta lobe only ever matches by identity (REFLECT, REFRACT with the same eta,
// PASS), never by comparing directions with a tolerance; its direction and weight are functions
// of wo alone, so a delta direction sampled in S and evaluated in T (or back) gives identical
// numbers.
//
// bsdf_sample computes only the direction and the lobe itself; its f and pdf come from bsdf_eval,
// so the invariant "bsdf_eval(m, wo, s.wi, s.lobe, s.eta) reproduces s.f and s.pdf" holds to the
// bit, and the pdf the path sampler divides by is the one the other scene's MIS weight uses.
//
// A material may mix delta and non-delta lobes (a smooth coat over a diffuse base, a rough coat
// over a smooth conductor): bsdf_has_nondelta is then true, NEE sees the non-delta part only,
// and a sampled delta lobe gives f = (1, ...) and pdf = (1, its choice probability), the
// non-delta part adding nothing at n = 0 (dual.h). MLT_MAT_MIX never reaches these functions:
// the path sampler resolves it first (bsdf_mix.h).
//
// The entry points. Every material type `name` of MLT_MATERIAL_TYPES (types.h) has, in its
// bsdf_*.h header, the four functions the dispatchers below switch to:
//   int  name_has_nondelta(m)        does m have a non-delta part (NEE is done iff it does)?
//   void name_eval_nondelta(m, wo, wi, &f, &pdf)
//                                    value and pdf of that part; f and pdf arrive zeroed
//   int  name_delta_lobe(m, wo, lobe, lobe_eta, &weight, &prob, &cos_i)
//                                    the delta lobe that lobe (and lobe_eta) names, as
//                                    bsdf_delta_lobe; prob and cos_i arrive as 1 and |wo.z|
//   int  name_sample_direction(m, wo, u_lobe, u_dir, &wi, &lobe)
//                                    a direction and its lobe identity; lobe arrives as
//                                    MLT_LOBE_NONE, and wo.z != 0
// A type without one of them does not compile.
#ifndef MLTEDIT_BSDF_H
#define MLTEDIT_BSDF_H

#include "kernels/shared/bsdf/bsdf_coated_conductor.h"
#include "kernels/shared/bsdf/bsdf_coated_diffuse.h"
#include "kernels/shared/bsdf/bsdf_conductor.h"
#include "kernels/shared/bsdf/bsdf_dielectric.h"
#include "kernels/shared/bsdf/bsdf_diffuse.h"
#include "kernels/shared/bsdf/bsdf_lobes.h"
#include "kernels/shared/bsdf/bsdf_mix.h"
#include "kernels/shared/bsdf/bsdf_specular.h"
#include "kernels/shared/bsdf/bsdf_thin.h"
#include "kernels/shared/core/dual.h"
#include "kernels/shared/core/types.h"

typedef struct {
    float3 wi; // sampled direction
    uint lobe; // lobe identity (MLT_LOBE_*)
    float eta; // MLT_LOBE_REFRACT: the sampling material's eta (Material.eta); else 0
    DualRGB f; // marginal BSDF value for (wo, wi), as bsdf_eval returns it
    DualF pdf; // marginal pdf for wi, as bsdf_eval returns it
} BsdfSample;

// One case of each dispatcher per line of MLT_MATERIAL_TYPES.
#define MLT_BSDF_HAS_NONDELTA_(NAME, name, value)                                                  \
    case MLT_MAT_##NAME:                                                                           \
        return name##_has_nondelta(m);
#define MLT_BSDF_EVAL_NONDELTA_(NAME, name, value)                                                 \
    case MLT_MAT_##NAME:                                                                           \
        name##_eval_nondelta(m, wo, wi, f, pdf);                                                   \
        break;
#define MLT_BSDF_DELTA_LOBE_(NAME, name, value)                                                    \
    case MLT_MAT_##NAME:                                                                           \
        return name##_delta_lobe(m, wo, lobe, lobe_eta, weight, prob, cos_i);
#define MLT_BSDF_SAMPLE_DIRECTION_(NAME, name, value)                                              \
    case MLT_MAT_##NAME:                                                                           \
        return name##_sample_direction(m, wo, u_lobe, u_dir, wi, lobe);

// Does the material have a non-delta part (next-event estimation is done iff it does)?
MLT_FN int bsdf_has_nondelta(const Material* m) {
    switch (m->type) { MLT_MATERIAL_TYPES(MLT_BSDF_HAS_NONDELTA_) }
    return 0; // not a material type
}

// Is every lobe a delta lobe?  (== !bsdf_has_nondelta for every material type)
MLT_FN int bsdf_is_pure_delta(const Material* m) {
    return !bsdf_has_nondelta(m);
}

// The non-delta part: value and pdf for (wo, wi), zero for materials without one.
MLT_FN void bsdf_eval_nondelta(const Material* m, float3 wo, float3 wi, float3* f, float* pdf) {
    *f = make_float3(0.0f, 0.0f, 0.0f);
    *pdf = 0.0f;
    switch (m->type) { MLT_MATERIAL_TYPES(MLT_BSDF_EVAL_NONDELTA_) }
}

// The delta lobe of m that `lobe` (and lobe_eta) names, seen from wo: its weight (Fresnel term or
// Kr, radiance scaling included), the probability of choosing it and |cos theta_i| of its
// direction. Returns 0 when m has no such lobe or the lobe is empty for this wo.
MLT_FN int bsdf_delta_lobe(const Material* m, float3 wo, uint lobe, float lobe_eta, float3* weight,
                           float* prob, float* cos_i) {
    if (wo.z == 0.0f) return 0;
    *cos_i = fabs(wo.z);
    *prob = 1.0f;
    switch (m->type) { MLT_MATERIAL_TYPES(MLT_BSDF_DELTA_LOBE_) }
    return 0;
}

// Marginal value and pdf for a given direction. Non-delta lobes are evaluated for (wo, wi) with
// n = 0. Delta lobes contribute (n = 1, value) only when `lobe` names a delta lobe this material
// has: REFLECT matches any specular reflection lobe (mirror, smooth conductor, smooth dielectric's
// reflection, thin dielectric's reflection, the smooth coat or smooth coated base); REFRACT
// matches smooth dielectric refraction only if lobe_eta == m->eta exactly (lobe identity, never a
// float tolerance on directions); PASS matches interface and thin dielectric's pass-through. Sums
// follow dual.h (larger n wins).
MLT_FN void bsdf_eval(const Material* m, float3 wo, float3 wi, uint lobe, float lobe_eta,
                      DualRGB* f, DualF* pdf) {
    float3 fv;
    float pv;
    bsdf_eval_nondelta(m, wo, wi, &fv, &pv);
    DualRGB fd = dual_rgb(0, fv);
    DualF pd = dual_f(0, pv);
    float3 weight = make_float3(0.0f, 0.0f, 0.0f);
    float prob = 0.0f, cos_i = 1.0f;
    if (lobe != MLT_LOBE_NONE && bsdf_delta_lobe(m, wo, lobe, lobe_eta, &weight, &prob, &cos_i)) {
        fd = dual_rgb_add(fd, dual_rgb(1, weight / cos_i));
        pd = dual_add(pd, dual_f(1, prob));
    }
    *f = fd;
    *pdf = pd;
}

// Chooses the direction and the lobe; f and pdf are left to bsdf_eval (see the header comment).
MLT_FN int bsdf_sample_direction(const Material* m, float3 wo, float u_lobe, float2 u_dir,
                                 float3* wi, uint* lobe) {
    *lobe = MLT_LOBE_NONE;
    if (wo.z == 0.0f) return 0;
    switch (m->type) { MLT_MATERIAL_TYPES(MLT_BSDF_SAMPLE_DIRECTION_) }
    return 0;
}

#undef MLT_BSDF_HAS_NONDELTA_
#undef MLT_BSDF_EVAL_NONDELTA_
#undef MLT_BSDF_DELTA_LOBE_
#undef MLT_BSDF_SAMPLE_DIRECTION_

// Samples a direction: u_lobe chooses the lobe (and R vs T for dielectrics), u_dir the direction.
// Returns 0 (and leaves *out with pdf zero) when no direction results (e.g. below the surface).
MLT_FN int bsdf_sample(const Material* m, float3 wo, float u_lobe, float2 u_dir, BsdfSample* out) {
    float3 wi = make_float3(0.0f, 0.0f, 0.0f);
    uint lobe;
    int ok = bsdf_sample_direction(m, wo, u_lobe, u_dir, &wi, &lobe);
    out->wi = wi;
    out->lobe = lobe;
    out->eta = lobe == MLT_LOBE_REFRACT ? m->eta : 0.0f;
    if (ok) bsdf_eval(m, wo, wi, lobe, out->eta, &out->f, &out->pdf);
    if (!ok || !(out->pdf.v > 0.0f)) {
        out->wi = make_float3(0.0f, 0.0f, 0.0f);
        out->lobe = MLT_LOBE_NONE;
        out->eta = 0.0f;
        out->f = dual_rgb(0, make_float3(0.0f, 0.0f, 0.0f));
        out->pdf = dual_f(0, 0.0f);
        return 0;
    }
    return 1;
}

// etap^2 of a sampled direction wi that refracts through a dielectric interface (wo and wi on
// opposite sides, etap = eta when wo is outside, 1 / eta inside), else 1. The BSDF value of such a
// refraction carries 1 / etap^2 (radiance is not conserved across the interface, L / eta^2 is:
// bsdf_dielectric.h), so a path's throughput inside glass is about eta^2 = 2.25 times lower
// than the light it carries once it leaves. Russian roulette multiplies the throughput by the
// product of these factors (pbrt-v4's etaScale), so that it does not end the paths inside a
// dielectric, which carry caustics, for a scaling their exit undoes.
MLT_FN float bsdf_eta_scale(const Material* m, float3 wo, float3 wi) {
    if (m->type != MLT_MAT_DIELECTRIC || m->eta == 1.0f || !(wo.z * wi.z < 0.0f)) return 1.0f;
    const float etap = wo.z > 0.0f ? m->eta : 1.0f / m->eta;
    return etap * etap;
}

#endif // MLTEDIT_BSDF_H
