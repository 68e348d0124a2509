// bsdf_dielectric.h: an interface between two dielectrics, rough (GGX) or smooth. pbrt-v4,
// "Dielectric BSDF" and "Rough Dielectric BSDF": DielectricBxDF, in radiance
// transport mode.
//
// Material.eta is the interior IOR over the exterior one; wo.z < 0 means wo is inside, where the
// relative IOR is 1 / eta. etap names the relative IOR that applies for wo's side.
//
// Smooth (delta lobes): reflection with weight R = FrDielectric(cos theta_o, eta) chosen with
// probability R, refraction with weight T / etap^2 (T = 1 - R) chosen with probability T.
// Radiance is not conserved across a refraction but L / eta^2 is, so radiance arriving from the
// other side is scaled by (eta_o / eta_i)^2 = 1 / etap^2 (pbrt-v4, "Non-Symmetric Scattering and
// Refraction").
//
// Rough (Walter et al. 2007): the generalized half vector wm = normalize(etap wi + wo), flipped to
// +z, covers reflection (etap = 1) and transmission. With F = FrDielectric(wo . wm, eta):
//   reflection:   f = D(wm) G(wo, wi) F / |4 cos theta_i cos theta_o|,
//                 pdf = D_wo(wm) / (4 |wo . wm|) * F,
//   transmission: f = D(wm) G(wo, wi) (1 - F) |(wi . wm)(wo . wm)| /
//                     (|cos theta_i cos theta_o| (wi . wm + wo . wm / etap)^2) / etap^2,
//                 pdf = D_wo(wm) |wi . wm| / (wi . wm + wo . wm / etap)^2 * (1 - F),
// the last factor of each pdf being the probability of choosing R or T at the sampled normal and
// |wi . wm| / (...)^2 the Jacobian d wm / d wi of refraction. Microfacets that face away from wo
// or wi are discarded. R and T lie in opposite hemispheres, so each is also the marginal pdf.
// Entry points as bsdf.h describes them.
#ifndef MLTEDIT_BSDF_DIELECTRIC_H
#define MLTEDIT_BSDF_DIELECTRIC_H

#include "kernels/shared/bsdf/bsdf_lobes.h"
#include "kernels/shared/bsdf/fresnel.h"
#include "kernels/shared/bsdf/microfacet.h"
#include "kernels/shared/core/sampling.h"
#include "kernels/shared/core/types.h"

// eta == 1 is no interface at all: every microfacet transmits straight through, a delta lobe.
MLT_FN int dielectric_is_smooth(const Material* m) {
    return m->eta == 1.0f || ggx_is_smooth(ggx_make(m->alpha_x, m->alpha_y));
}

// Value (the same for every channel) and marginal pdf of the rough BSDF; zero outside its support.
MLT_FN void dielectric_rough_eval(const Material* m, float3 wo, float3 wi, float* f, float* pdf) {
    *f = 0.0f;
    *pdf = 0.0f;
    float cos_o = wo.z, cos_i = wi.z;
    if (cos_o == 0.0f || cos_i == 0.0f) return;
    int is_reflection = cos_o * cos_i > 0.0f;
    float etap = is_reflection ? 1.0f : (cos_o > 0.0f ? m->eta : 1.0f / m->eta);
    float3 h = wi * etap + wo;
    if (dot(h, h) == 0.0f) return;
    float3 wm = normalize(h);
    if (wm.z < 0.0f) wm = -wm;
    float dot_om = dot(wo, wm), dot_im = dot(wi, wm);
    if (dot_om * cos_o <= 0.0f || dot_im * cos_i <= 0.0f) return; // back-facing microfacet
    Ggx g = ggx_make(m->alpha_x, m->alpha_y);
    float R = fr_dielectric(dot_om, m->eta);
    float dg = ggx_d(g, wm) * ggx_g(g, wo, wi);
    float visible = ggx_visible_pdf(g, wo, wm);
    if (is_reflection) {
        *f = dg * R / fabs(4.0f * cos_i * cos_o);
        *pdf = visible / (4.0f * fabs(dot_om)) * R;
    } else {
        float T = 1.0f - R;
        float s = dot_im + dot_om / etap;
        float denom = s * s;
        *f = dg * T * fabs(dot_im * dot_om / (cos_i * cos_o * denom)) / (etap * etap);
        *pdf = visible * fabs(dot_im) / denom * T;
    }
}

// Samples wi of the rough BSDF: a visible normal from u, then reflection if u_lobe < F at that
// normal, else refraction. 0 when the direction ends on the wrong side.
MLT_FN int dielectric_rough_sample(const Material* m, float3 wo, float u_lobe, float2 u,
                                   float3* wi) {
    if (wo.z == 0.0f) return 0;
    float3 wm = ggx_sample_wm(ggx_make(m->alpha_x, m->alpha_y), wo, u);
    float R = fr_dielectric(dot(wo, wm), m->eta);
    float3 w;
    if (u_lobe < R) {
        w = reflect_about(wo, wm);
        if (!same_hemisphere(wo, w)) return 0;
    } else {
        float etap;
        if (!refract_about(wo, wm, m->eta, &w, &etap)) return 0;
        if (same_hemisphere(wo, w) || w.z == 0.0f) return 0;
    }
    *wi = w;
    return 1;
}

// Smooth: reflectance R for wo (1 at total internal reflection).
MLT_FN float dielectric_smooth_reflectance(const Material* m, float3 wo) {
    return fr_dielectric(wo.z, m->eta);
}

// Smooth: the refracted direction of wo about +z and etap; 0 at total internal reflection.
MLT_FN int dielectric_smooth_refract(const Material* m, float3 wo, float3* wi, float* etap) {
    return refract_about(wo, make_float3(0.0f, 0.0f, 1.0f), m->eta, wi, etap);
}

MLT_FN int dielectric_has_nondelta(const Material* m) {
    return !dielectric_is_smooth(m);
}

MLT_FN void dielectric_eval_nondelta(const Material* m, float3 wo, float3 wi, float3* f,
                                     float* pdf) {
    if (dielectric_is_smooth(m)) return;
    float fv;
    dielectric_rough_eval(m, wo, wi, &fv, pdf);
    *f = make_float3(fv, fv, fv);
}

// Smooth only: reflection (weight and probability R) or the refraction whose eta is lobe_eta
// (weight T / etap^2, probability T); none at total internal reflection.
MLT_FN int dielectric_delta_lobe(const Material* m, float3 wo, uint lobe, float lobe_eta,
                                 float3* weight, float* prob, float* cos_i) {
    if (!dielectric_is_smooth(m)) return 0;
    if (lobe == MLT_LOBE_REFLECT) {
        float R = dielectric_smooth_reflectance(m, wo);
        *weight = make_float3(R, R, R);
        *prob = R;
        return R > 0.0f;
    }
    if (lobe != MLT_LOBE_REFRACT || lobe_eta != m->eta) return 0;
    float3 wt;
    float etap;
    if (!dielectric_smooth_refract(m, wo, &wt, &etap)) return 0; // total internal reflection
    float T = 1.0f - dielectric_smooth_reflectance(m, wo);
    float w = T / (etap * etap);
    *weight = make_float3(w, w, w);
    *prob = T;
    *cos_i = fabs(wt.z);
    return T > 0.0f && *cos_i > 0.0f;
}

// Smooth: u_lobe < R reflects, else refracts; rough: dielectric_rough_sample.
MLT_FN int dielectric_sample_direction(const Material* m, float3 wo, float u_lobe, float2 u_dir,
                                       float3* wi, uint* lobe) {
    if (!dielectric_is_smooth(m)) return dielectric_rough_sample(m, wo, u_lobe, u_dir, wi);
    if (u_lobe < dielectric_smooth_reflectance(m, wo)) {
        *wi = specular_reflect_dir(wo);
        *lobe = MLT_LOBE_REFLECT;
        return 1;
    }
    float etap;
    *lobe = MLT_LOBE_REFRACT;
    return dielectric_smooth_refract(m, wo, wi, &etap);
}

#endif // MLTEDIT_BSDF_DIELECTRIC_H
