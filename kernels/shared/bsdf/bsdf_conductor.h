// bsdf_conductor.h: a metal with complex IOR eta + i k per channel, rough (GGX) or smooth.
// pbrt-v4, "Conductor BRDF" and "Roughness Using Microfacet Theory": ConductorBxDF.
//
// Rough (Torrance-Sparrow): with the half vector wm = normalize(wo + wi) on the +z side,
//   f(wo, wi) = D(wm) F(|wo . wm|) G(wo, wi) / (4 |cos theta_o| |cos theta_i|),
// for wo, wi on the same side (two-sided: the formulas only use |cos|). Sampling draws wm from the
// visible normals D_wo and reflects wo about it; the Jacobian d wm / d wi = 1 / (4 |wo . wm|) of
// reflection turns the density into
//   pdf(wi) = D_wo(wm) / (4 |wo . wm|).
// Smooth: a delta lobe in the mirror direction with weight F(|cos theta_o|); its value is
// F / |cos theta_i| (bsdf.h adds the delta count). Entry points as bsdf.h describes them.
#ifndef MLTEDIT_BSDF_CONDUCTOR_H
#define MLTEDIT_BSDF_CONDUCTOR_H

#include "kernels/shared/bsdf/bsdf_lobes.h"
#include "kernels/shared/bsdf/fresnel.h"
#include "kernels/shared/bsdf/microfacet.h"
#include "kernels/shared/core/sampling.h"
#include "kernels/shared/core/types.h"
#include "kernels/shared/core/vecmath.h"

MLT_FN Ggx material_ggx(const Material* m) {
    return ggx_make(m->alpha_x, m->alpha_y);
}

MLT_FN int conductor_is_smooth(const Material* m) {
    return ggx_is_smooth(material_ggx(m));
}

MLT_FN float3 conductor_fresnel(const Material* m, float cos_theta_i) {
    return fr_complex_rgb(cos_theta_i, load_float3_private(m->cond_eta),
                          load_float3_private(m->cond_k));
}

// Value and pdf of a rough conductor lobe with distribution g and complex IOR eta + i k; both
// zero outside its support. Also the base of the coated conductor (bsdf_coated_conductor.h).
MLT_FN void conductor_lobe_eval(Ggx g, float3 eta, float3 k, float3 wo, float3 wi, float3* f,
                                float* pdf) {
    *f = make_float3(0.0f, 0.0f, 0.0f);
    *pdf = 0.0f;
    if (!same_hemisphere(wo, wi)) return;
    float cos_o = fabs(wo.z), cos_i = fabs(wi.z);
    float3 h = wo + wi;
    if (dot(h, h) == 0.0f) return;
    float3 wm = normalize(h);
    if (wm.z < 0.0f) wm = -wm;
    float cos_om = fabs(dot(wo, wm));
    if (cos_om == 0.0f) return;
    *f =
        fr_complex_rgb(cos_om, eta, k) * (ggx_d(g, wm) * ggx_g(g, wo, wi) / (4.0f * cos_o * cos_i));
    *pdf = ggx_visible_pdf(g, wo, wm) / (4.0f * cos_om);
}

// Samples wi of a rough lobe with distribution g; 0 when the reflected direction leaves wo's
// hemisphere.
MLT_FN int conductor_lobe_sample(Ggx g, float3 wo, float2 u, float3* wi) {
    if (wo.z == 0.0f) return 0;
    float3 wm = ggx_sample_wm(g, wo, u);
    float3 w = reflect_about(wo, wm);
    if (!same_hemisphere(wo, w)) return 0;
    *wi = w;
    return 1;
}

MLT_FN void conductor_rough_eval(const Material* m, float3 wo, float3 wi, float3* f, float* pdf) {
    conductor_lobe_eval(material_ggx(m), load_float3_private(m->cond_eta),
                        load_float3_private(m->cond_k), wo, wi, f, pdf);
}

MLT_FN int conductor_rough_sample(const Material* m, float3 wo, float2 u, float3* wi) {
    return conductor_lobe_sample(material_ggx(m), wo, u, wi);
}

// Weight of the smooth (delta) lobe for wo: the Fresnel reflectance.
MLT_FN float3 conductor_smooth_weight(const Material* m, float3 wo) {
    return conductor_fresnel(m, fabs(wo.z));
}

MLT_FN int conductor_has_nondelta(const Material* m) {
    return !conductor_is_smooth(m);
}

MLT_FN void conductor_eval_nondelta(const Material* m, float3 wo, float3 wi, float3* f,
                                    float* pdf) {
    if (!conductor_is_smooth(m)) conductor_rough_eval(m, wo, wi, f, pdf);
}

// Smooth only: the mirror direction with weight F(|cos theta_o|).
MLT_FN int conductor_delta_lobe(const Material* m, float3 wo, uint lobe, float lobe_eta,
                                float3* weight, float* prob, float* cos_i) {
    (void)lobe_eta, (void)prob, (void)cos_i;
    if (lobe != MLT_LOBE_REFLECT || !conductor_is_smooth(m)) return 0;
    *weight = conductor_smooth_weight(m, wo);
    return 1;
}

MLT_FN int conductor_sample_direction(const Material* m, float3 wo, float u_lobe, float2 u_dir,
                                      float3* wi, uint* lobe) {
    (void)u_lobe;
    if (!conductor_is_smooth(m)) return conductor_rough_sample(m, wo, u_dir, wi);
    *wi = specular_reflect_dir(wo);
    *lobe = MLT_LOBE_REFLECT;
    return 1;
}

#endif // MLTEDIT_BSDF_CONDUCTOR_H
