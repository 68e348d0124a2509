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
#ifndef MLTEDIT_BSDF_H
#define MLTEDIT_BSDF_H

#include "bsdf_coated.h"
#include "bsdf_conductor.h"
#include "bsdf_dielectric.h"
#include "bsdf_diffuse.h"
#include "bsdf_specular.h"
#include "bsdf_thin.h"
#include "dual.h"
#include "types.h"

// Lobe identities.
// MLT_LOBE_NONE:    direction not from a delta lobe (non-delta lobe, or light sampling)
// MLT_LOBE_REFLECT: specular reflection about the shading normal: wi = (-wo.x, -wo.y, wo.z)
// MLT_LOBE_REFRACT: specular refraction; its identity includes the material's eta
// MLT_LOBE_PASS:    pass-through: wi = -wo (interface, thin dielectric)
#define MLT_LOBE_NONE 0u
#define MLT_LOBE_REFLECT 1u
#define MLT_LOBE_REFRACT 2u
#define MLT_LOBE_PASS 3u

typedef struct {
    float3 wi; // sampled direction
    uint lobe; // lobe identity (MLT_LOBE_*)
    float eta; // MLT_LOBE_REFRACT: the sampling material's eta (Material.eta); else 0
    DualRGB f; // marginal BSDF value for (wo, wi), as bsdf_eval returns it
    DualF pdf; // marginal pdf for wi, as bsdf_eval returns it
} BsdfSample;

// Does the material have a non-delta part (next-event estimation is done iff it does)?
MLT_FN int bsdf_has_nondelta(const Material* m) {
    if (m->type == MLT_MAT_DIFFUSE) return 1;
    if (m->type == MLT_MAT_CONDUCTOR) return !conductor_is_smooth(m);
    if (m->type == MLT_MAT_DIELECTRIC) return !dielectric_is_smooth(m);
    if (m->type == MLT_MAT_COATED_DIFFUSE || m->type == MLT_MAT_DIFFUSE_TRANSMISSION) return 1;
    if (m->type == MLT_MAT_COATED_CONDUCTOR) return !coat_is_smooth(m) || !coat_base_is_smooth(m);
    return 0; // mirror, interface, thin dielectric
}

// Is every lobe a delta lobe?  (== !bsdf_has_nondelta for every material type)
MLT_FN int bsdf_is_pure_delta(const Material* m) {
    return !bsdf_has_nondelta(m);
}

// The non-delta part: value and pdf for (wo, wi), zero for materials without one.
MLT_FN void bsdf_eval_nondelta(const Material* m, float3 wo, float3 wi, float3* f, float* pdf) {
    *f = make_float3(0.0f, 0.0f, 0.0f);
    *pdf = 0.0f;
    if (m->type == MLT_MAT_DIFFUSE) {
        *f = diffuse_f(m, wo, wi);
        *pdf = diffuse_pdf(wo, wi);
    } else if (m->type == MLT_MAT_CONDUCTOR && !conductor_is_smooth(m)) {
        conductor_rough_eval(m, wo, wi, f, pdf);
    } else if (m->type == MLT_MAT_DIELECTRIC && !dielectric_is_smooth(m)) {
        float fv;
        dielectric_rough_eval(m, wo, wi, &fv, pdf);
        *f = make_float3(fv, fv, fv);
    } else if (m->type == MLT_MAT_COATED_DIFFUSE) {
        coated_diffuse_eval(m, wo, wi, f, pdf);
    } else if (m->type == MLT_MAT_COATED_CONDUCTOR) {
        coated_conductor_eval(m, wo, wi, f, pdf);
    } else if (m->type == MLT_MAT_DIFFUSE_TRANSMISSION) {
        diffuse_transmission_eval(m, wo, wi, f, pdf);
    }
}

// The delta lobe of m that `lobe` (and lobe_eta) names, seen from wo: its weight (Fresnel term or
// Kr, radiance scaling included), the probability of choosing it and |cos theta_i| of its
// direction. Returns 0 when m has no such lobe or the lobe is empty for this wo.
MLT_FN int bsdf_delta_lobe(const Material* m, float3 wo, uint lobe, float lobe_eta, float3* weight,
                           float* prob, float* cos_i) {
    if (wo.z == 0.0f) return 0;
    *cos_i = fabs(wo.z);
    *prob = 1.0f;
    if (lobe == MLT_LOBE_REFLECT) {
        if (m->type == MLT_MAT_MIRROR) {
            *weight = mirror_weight(m);
            return 1;
        }
        if (m->type == MLT_MAT_CONDUCTOR && conductor_is_smooth(m)) {
            *weight = conductor_smooth_weight(m, wo);
            return 1;
        }
        if (m->type == MLT_MAT_DIELECTRIC && dielectric_is_smooth(m)) {
            float R = dielectric_smooth_reflectance(m, wo);
            *weight = make_float3(R, R, R);
            *prob = R;
            return R > 0.0f;
        }
        if (m->type == MLT_MAT_THIN_DIELECTRIC) {
            float R = thin_dielectric_reflectance(m, wo);
            *weight = make_float3(R, R, R);
            *prob = R;
            return R > 0.0f;
        }
        if (m->type == MLT_MAT_COATED_DIFFUSE) return coated_diffuse_delta(m, wo, weight, prob);
        if (m->type == MLT_MAT_COATED_CONDUCTOR) return coated_conductor_delta(m, wo, weight, prob);
        return 0;
    }
    if (lobe == MLT_LOBE_REFRACT) {
        if (m->type != MLT_MAT_DIELECTRIC || !dielectric_is_smooth(m) || lobe_eta != m->eta)
            return 0;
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
    if (lobe == MLT_LOBE_PASS && m->type == MLT_MAT_INTERFACE) {
        *weight = make_float3(1.0f, 1.0f, 1.0f);
        return 1;
    }
    if (lobe == MLT_LOBE_PASS && m->type == MLT_MAT_THIN_DIELECTRIC) {
        float T = 1.0f - thin_dielectric_reflectance(m, wo);
        *weight = make_float3(T, T, T);
        *prob = T;
        return T > 0.0f;
    }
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
    if (m->type == MLT_MAT_DIFFUSE) return diffuse_sample(wo, u_dir, wi);
    if (m->type == MLT_MAT_CONDUCTOR) {
        if (!conductor_is_smooth(m)) return conductor_rough_sample(m, wo, u_dir, wi);
        *wi = specular_reflect_dir(wo);
        *lobe = MLT_LOBE_REFLECT;
        return 1;
    }
    if (m->type == MLT_MAT_DIELECTRIC) {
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
    if (m->type == MLT_MAT_MIRROR) {
        *wi = specular_reflect_dir(wo);
        *lobe = MLT_LOBE_REFLECT;
        return 1;
    }
    if (m->type == MLT_MAT_INTERFACE) {
        *wi = pass_through_dir(wo);
        *lobe = MLT_LOBE_PASS;
        return 1;
    }
    if (m->type == MLT_MAT_THIN_DIELECTRIC) {
        int reflect = u_lobe < thin_dielectric_reflectance(m, wo);
        *wi = reflect ? specular_reflect_dir(wo) : pass_through_dir(wo);
        *lobe = reflect ? MLT_LOBE_REFLECT : MLT_LOBE_PASS;
        return 1;
    }
    if (m->type == MLT_MAT_DIFFUSE_TRANSMISSION)
        return diffuse_transmission_sample(m, wo, u_lobe, u_dir, wi);
    if (m->type == MLT_MAT_COATED_DIFFUSE || m->type == MLT_MAT_COATED_CONDUCTOR) {
        int delta = 0;
        int ok = m->type == MLT_MAT_COATED_DIFFUSE
                     ? coated_diffuse_sample(m, wo, u_lobe, u_dir, wi, &delta)
                     : coated_conductor_sample(m, wo, u_lobe, u_dir, wi, &delta);
        if (ok && delta) {
            *wi = specular_reflect_dir(wo);
            *lobe = MLT_LOBE_REFLECT;
        }
        return ok;
    }
    return 0;
}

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

#endif // MLTEDIT_BSDF_H
