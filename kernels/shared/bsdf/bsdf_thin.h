// bsdf_thin.h: a thin dielectric slab (pbrt-v4 "thindielectric": ThinDielectricBxDF), smooth
// only, two-sided.
//
// Light inside a thin slab bounces between its two parallel interfaces; every exit leaves either
// in the mirror direction (back out of the entry side) or straight on (the two refractions undo
// each other, wi = -wo, with no net radiance scaling). With R = FrDielectric(|cos theta_o|, eta)
// and T = 1 - R at each interface, the series over the bounces gives
//   R' = R + T^2 R (1 + R^2 + R^4 + ...) = R + T^2 R / (1 - R^2) = 2 R / (1 + R),
//   T' = T^2 (1 + R^2 + ...) = T^2 / (1 - R^2) = (1 - R) / (1 + R) = 1 - R'
// (pbrt-v4, "Thin Dielectric BSDF"). Two delta lobes: reflection (MLT_LOBE_REFLECT) with weight
// and probability R', pass-through (MLT_LOBE_PASS, as an interface) with weight and probability
// T'. At total internal reflection (eta < 1) R = 1 and everything reflects. No non-delta part.
// Entry points as bsdf.h describes them.
#ifndef MLTEDIT_BSDF_THIN_H
#define MLTEDIT_BSDF_THIN_H

#include "kernels/shared/bsdf/bsdf_lobes.h"
#include "kernels/shared/bsdf/fresnel.h"
#include "kernels/shared/core/types.h"

// R' for wo.
MLT_FN float thin_dielectric_reflectance(const Material* m, float3 wo) {
    float R = fr_dielectric(fabs(wo.z), m->eta);
    return R < 1.0f ? 2.0f * R / (1.0f + R) : 1.0f;
}

MLT_FN int thin_dielectric_has_nondelta(const Material* m) {
    (void)m;
    return 0;
}

MLT_FN void thin_dielectric_eval_nondelta(const Material* m, float3 wo, float3 wi, float3* f,
                                          float* pdf) {
    (void)m, (void)wo, (void)wi, (void)f, (void)pdf; // no non-delta part: f and pdf stay zero
}

// Reflection with weight and probability R', pass-through with T' = 1 - R'.
MLT_FN int thin_dielectric_delta_lobe(const Material* m, float3 wo, uint lobe, float lobe_eta,
                                      float3* weight, float* prob, float* cos_i) {
    (void)lobe_eta, (void)cos_i;
    if (lobe == MLT_LOBE_REFLECT) {
        float R = thin_dielectric_reflectance(m, wo);
        *weight = make_float3(R, R, R);
        *prob = R;
        return R > 0.0f;
    }
    if (lobe != MLT_LOBE_PASS) return 0;
    float T = 1.0f - thin_dielectric_reflectance(m, wo);
    *weight = make_float3(T, T, T);
    *prob = T;
    return T > 0.0f;
}

// u_lobe < R' reflects, else passes through.
MLT_FN int thin_dielectric_sample_direction(const Material* m, float3 wo, float u_lobe,
                                            float2 u_dir, float3* wi, uint* lobe) {
    (void)u_dir;
    int reflect = u_lobe < thin_dielectric_reflectance(m, wo);
    *wi = reflect ? specular_reflect_dir(wo) : pass_through_dir(wo);
    *lobe = reflect ? MLT_LOBE_REFLECT : MLT_LOBE_PASS;
    return 1;
}

#endif // MLTEDIT_BSDF_THIN_H
