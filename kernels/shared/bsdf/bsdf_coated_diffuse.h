// bsdf_coated_diffuse.h: a dielectric coat (bsdf_coated.h) over a Lambertian base: pbrt-v4's
// coateddiffuse, and pbrt-v3's plastic and substrate as the loader maps them.
//
// The base (Kelemen and Szirmay-Kalos 2001, Weidlich and Wilkie 2007 with the exact
// internal-reflection series). Light enters with (1 - F_o), the base (albedo rho) reflects it
// diffusely inside, the coat lets 1 - R_i of diffuse light out and returns R_i to the base, with
// R_i = 1 - (1 - R_e) / eta^2 (fresnel.h). Summing the bounces, the base returns
//   A_b(wo) = (1 - F_o) rho (1 - R_i) / (1 - rho R_i),
// leaving through the coat with radiance proportional to (1 - F_i) / eta^2 (L / eta^2 is
// conserved across a refraction), so
//   f_b(wo, wi) = (1 - F_o) (1 - F_i) rho / (pi eta^2 (1 - rho R_i)),
// whose cosine integral is A_b exactly (int (1 - F_i) c_i = pi (1 - R_e) = pi eta^2 (1 - R_i)).
// Albedo: F_o + A_b <= F_o + (1 - F_o) = 1, equal to 1 for rho = 1 and a smooth coat (white
// furnace); a rough coat loses what its masking loses and what the cap removes. A rough coat is
// seen by the base as if it were smooth (its transmission uses the macro-normal Fresnel terms).
// The base's weight in the lobe selection is w_b = mean(A_b); the base is sampled with the cosine
// density. Entry points as bsdf.h describes them.
#ifndef MLTEDIT_BSDF_COATED_DIFFUSE_H
#define MLTEDIT_BSDF_COATED_DIFFUSE_H

#include "kernels/shared/bsdf/bsdf_coated.h"

// The coat's diffuse internal reflectance R_i.
MLT_FN float coated_diffuse_ri(const Material* m) {
    return 1.0f - (1.0f - m->coat_re) / (m->eta * m->eta);
}

// Probability of choosing the coat's lobe for c_o (F_o given).
MLT_FN float coated_diffuse_coat_prob(const Material* m, float F_o) {
    float3 rho = load_float3_private(m->reflectance);
    float ri = coated_diffuse_ri(m);
    float3 one = make_float3(1.0f, 1.0f, 1.0f);
    float w_b = mean3(rho * (1.0f - ri) / (one - rho * ri)) * (1.0f - F_o);
    float w_c = mean3(load_float3_private(m->tint)) * F_o;
    return w_c + w_b > 0.0f ? w_c / (w_c + w_b) : 0.0f;
}

MLT_FN int coated_diffuse_has_nondelta(const Material* m) {
    (void)m;
    return 1; // the base
}

MLT_FN void coated_diffuse_eval_nondelta(const Material* m, float3 wo, float3 wi, float3* f,
                                         float* pdf) {
    *f = make_float3(0.0f, 0.0f, 0.0f);
    *pdf = 0.0f;
    if (!same_hemisphere(wo, wi)) return;
    int flip = wo.z < 0.0f;
    wo = coat_upper(wo, flip);
    wi = coat_upper(wi, flip);
    float F_o = fr_dielectric(wo.z, m->eta), F_i = fr_dielectric(wi.z, m->eta);
    float P_c = coated_diffuse_coat_prob(m, F_o);
    float3 rho = load_float3_private(m->reflectance);
    float ri = coated_diffuse_ri(m);
    float3 one = make_float3(1.0f, 1.0f, 1.0f);
    *f = rho / (one - rho * ri) * ((1.0f - F_o) * (1.0f - F_i) * MLT_INV_PI / (m->eta * m->eta));
    *pdf = (1.0f - P_c) * cosine_hemisphere_pdf(wi.z);
    if (!coat_is_smooth(m)) {
        float pc;
        float fc = coat_rough_eval(m, wo, wi, F_o, F_i, &pc);
        *f += load_float3_private(m->tint) * fc;
        *pdf += P_c * pc;
    }
}

// The smooth coat's delta reflection: weight tint F_o, chosen with probability P_c.
MLT_FN int coated_diffuse_delta_lobe(const Material* m, float3 wo, uint lobe, float lobe_eta,
                                     float3* weight, float* prob, float* cos_i) {
    (void)lobe_eta, (void)cos_i;
    if (lobe != MLT_LOBE_REFLECT || !coat_is_smooth(m)) return 0;
    float F_o = fr_dielectric(fabs(wo.z), m->eta);
    *weight = load_float3_private(m->tint) * F_o;
    *prob = coated_diffuse_coat_prob(m, F_o);
    return *prob > 0.0f && max_component(*weight) > 0.0f;
}

// Chooses the coat (u_lobe < P_c) or the base; *delta says the direction is the coat's mirror
// direction (a delta lobe).
MLT_FN int coated_diffuse_sample(const Material* m, float3 wo, float u_lobe, float2 u, float3* wi,
                                 int* delta) {
    *delta = 0;
    int flip = wo.z < 0.0f;
    float3 wu = coat_upper(wo, flip);
    if (u_lobe < coated_diffuse_coat_prob(m, fr_dielectric(wu.z, m->eta))) {
        if (coat_is_smooth(m)) {
            *delta = 1;
            return 1;
        }
        float3 w;
        if (!coat_rough_sample(m, wu, u, &w)) return 0;
        *wi = coat_upper(w, flip);
        return 1;
    }
    float3 w = sample_cosine_hemisphere(u);
    *wi = coat_upper(w, flip);
    return 1;
}

MLT_FN int coated_diffuse_sample_direction(const Material* m, float3 wo, float u_lobe, float2 u_dir,
                                           float3* wi, uint* lobe) {
    int delta = 0;
    int ok = coated_diffuse_sample(m, wo, u_lobe, u_dir, wi, &delta);
    return coat_sampled(ok, delta, wo, wi, lobe);
}

#endif // MLTEDIT_BSDF_COATED_DIFFUSE_H
