// bsdf_diffuse.h: the Lambertian BRDF, two-sided, and Lambertian reflection plus transmission.
// pbrt-v4, "Diffuse Reflection": DiffuseBxDF, and DiffuseTransmissionBxDF.
//
// Diffuse: f(wo, wi) = R / pi when wo and wi lie on the same side of the surface, else 0, so the
// albedo integral of f |cos theta_i| over the hemisphere is R exactly. Directions are sampled
// with the cosine density on wo's side, which makes the sample weight f |cos| / pdf = R.
//
// Diffuse transmission (pbrt-v4 "diffusetransmission"): f = R / pi on wo's side and T / pi on the
// other (Material.reflectance and Material.tint, scale applied), albedo R + T (at most 1 only when
// the scene keeps R + T <= 1; pbrt-v4 clamps each to [0, 1] separately, and so does mltedit).
// The side is chosen as pbrt-v4 does, reflection with probability p_r = max(R) / (max(R) +
// max(T)), then a cosine direction on that side: pdf = p_r cos / pi or (1 - p_r) cos / pi.
// Neither has a delta lobe. Entry points as bsdf.h describes them.
#ifndef MLTEDIT_BSDF_DIFFUSE_H
#define MLTEDIT_BSDF_DIFFUSE_H

#include "kernels/shared/bsdf/bsdf_lobes.h"
#include "kernels/shared/core/sampling.h"
#include "kernels/shared/core/types.h"
#include "kernels/shared/core/vecmath.h"

MLT_FN float3 diffuse_f(const Material* m, float3 wo, float3 wi) {
    if (!same_hemisphere(wo, wi)) return make_float3(0.0f, 0.0f, 0.0f);
    return load_float3_private(m->reflectance) * MLT_INV_PI;
}

MLT_FN float diffuse_pdf(float3 wo, float3 wi) {
    return same_hemisphere(wo, wi) ? cosine_hemisphere_pdf(fabs(wi.z)) : 0.0f;
}

// Cosine-distributed direction on wo's side; 0 when wo lies in the surface plane.
MLT_FN int diffuse_sample(float3 wo, float2 u, float3* wi) {
    if (wo.z == 0.0f) return 0;
    float3 w = sample_cosine_hemisphere(u);
    if (wo.z < 0.0f) w.z = -w.z;
    *wi = w;
    return 1;
}

MLT_FN int diffuse_has_nondelta(const Material* m) {
    (void)m;
    return 1;
}

MLT_FN void diffuse_eval_nondelta(const Material* m, float3 wo, float3 wi, float3* f, float* pdf) {
    *f = diffuse_f(m, wo, wi);
    *pdf = diffuse_pdf(wo, wi);
}

MLT_FN int diffuse_delta_lobe(const Material* m, float3 wo, uint lobe, float lobe_eta,
                              float3* weight, float* prob, float* cos_i) {
    (void)m, (void)wo, (void)lobe, (void)lobe_eta, (void)weight, (void)prob, (void)cos_i;
    return 0;
}

MLT_FN int diffuse_sample_direction(const Material* m, float3 wo, float u_lobe, float2 u_dir,
                                    float3* wi, uint* lobe) {
    (void)m, (void)u_lobe, (void)lobe;
    return diffuse_sample(wo, u_dir, wi);
}

// ------------------------------------------------------------------------ diffuse transmission
// Probability of sampling the reflection side; negative when R = T = 0 (nothing scatters).
MLT_FN float diffuse_transmission_reflect_prob(const Material* m) {
    float r = max_component(load_float3_private(m->reflectance));
    float t = max_component(load_float3_private(m->tint));
    return r + t > 0.0f ? r / (r + t) : -1.0f;
}

MLT_FN int diffuse_transmission_has_nondelta(const Material* m) {
    (void)m;
    return 1;
}

MLT_FN void diffuse_transmission_eval_nondelta(const Material* m, float3 wo, float3 wi, float3* f,
                                               float* pdf) {
    *f = make_float3(0.0f, 0.0f, 0.0f);
    *pdf = 0.0f;
    float p_r = diffuse_transmission_reflect_prob(m);
    if (p_r < 0.0f || wo.z == 0.0f || wi.z == 0.0f) return;
    if (same_hemisphere(wo, wi)) {
        *f = load_float3_private(m->reflectance) * MLT_INV_PI;
        *pdf = p_r * cosine_hemisphere_pdf(fabs(wi.z));
    } else {
        *f = load_float3_private(m->tint) * MLT_INV_PI;
        *pdf = (1.0f - p_r) * cosine_hemisphere_pdf(fabs(wi.z));
    }
}

MLT_FN int diffuse_transmission_delta_lobe(const Material* m, float3 wo, uint lobe, float lobe_eta,
                                           float3* weight, float* prob, float* cos_i) {
    (void)m, (void)wo, (void)lobe, (void)lobe_eta, (void)weight, (void)prob, (void)cos_i;
    return 0;
}

// u_lobe < p_r reflects (cosine direction on wo's side), else transmits (the other side).
MLT_FN int diffuse_transmission_sample_direction(const Material* m, float3 wo, float u_lobe,
                                                 float2 u, float3* wi, uint* lobe) {
    (void)lobe;
    float p_r = diffuse_transmission_reflect_prob(m);
    if (p_r < 0.0f || wo.z == 0.0f) return 0;
    float3 w = sample_cosine_hemisphere(u);
    int reflect = u_lobe < p_r;
    if ((wo.z < 0.0f) == reflect) w.z = -w.z;
    *wi = w;
    return 1;
}

#endif // MLTEDIT_BSDF_DIFFUSE_H
