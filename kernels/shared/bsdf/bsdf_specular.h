// bsdf_specular.h: the two purely specular materials without Fresnel terms.
//
// Mirror (pbrt-v3 "mirror"): perfect reflection about the shading normal scaled by Kr,
// f = Kr delta(wi - R(wo)) / |cos theta_i|, selected with probability 1.
// Interface (pbrt "interface"): no surface at all; the ray continues unchanged, wi = -wo, with
// f = delta(wi + wo) / |cos theta_i|, so the sample weight f |cos| / pdf is exactly 1.
// Neither has a non-delta part. Entry points as bsdf.h describes them.
#ifndef MLTEDIT_BSDF_SPECULAR_H
#define MLTEDIT_BSDF_SPECULAR_H

#include "kernels/shared/bsdf/bsdf_lobes.h"
#include "kernels/shared/core/types.h"
#include "kernels/shared/core/vecmath.h"

MLT_FN float3 mirror_weight(const Material* m) {
    return load_float3_private(m->reflectance);
}

// ------------------------------------------------------------------------------------- mirror
MLT_FN int mirror_has_nondelta(const Material* m) {
    (void)m;
    return 0;
}

MLT_FN void mirror_eval_nondelta(const Material* m, float3 wo, float3 wi, float3* f, float* pdf) {
    (void)m, (void)wo, (void)wi, (void)f, (void)pdf; // no non-delta part: f and pdf stay zero
}

MLT_FN int mirror_delta_lobe(const Material* m, float3 wo, uint lobe, float lobe_eta,
                             float3* weight, float* prob, float* cos_i) {
    (void)wo, (void)lobe_eta, (void)prob, (void)cos_i;
    if (lobe != MLT_LOBE_REFLECT) return 0;
    *weight = mirror_weight(m);
    return 1;
}

MLT_FN int mirror_sample_direction(const Material* m, float3 wo, float u_lobe, float2 u_dir,
                                   float3* wi, uint* lobe) {
    (void)m, (void)u_lobe, (void)u_dir;
    *wi = specular_reflect_dir(wo);
    *lobe = MLT_LOBE_REFLECT;
    return 1;
}

// ---------------------------------------------------------------------------------- interface
MLT_FN int interface_has_nondelta(const Material* m) {
    (void)m;
    return 0;
}

MLT_FN void interface_eval_nondelta(const Material* m, float3 wo, float3 wi, float3* f,
                                    float* pdf) {
    (void)m, (void)wo, (void)wi, (void)f, (void)pdf; // no non-delta part: f and pdf stay zero
}

MLT_FN int interface_delta_lobe(const Material* m, float3 wo, uint lobe, float lobe_eta,
                                float3* weight, float* prob, float* cos_i) {
    (void)m, (void)wo, (void)lobe_eta, (void)prob, (void)cos_i;
    if (lobe != MLT_LOBE_PASS) return 0;
    *weight = make_float3(1.0f, 1.0f, 1.0f);
    return 1;
}

MLT_FN int interface_sample_direction(const Material* m, float3 wo, float u_lobe, float2 u_dir,
                                      float3* wi, uint* lobe) {
    (void)m, (void)u_lobe, (void)u_dir;
    *wi = pass_through_dir(wo);
    *lobe = MLT_LOBE_PASS;
    return 1;
}

#endif // MLTEDIT_BSDF_SPECULAR_H
