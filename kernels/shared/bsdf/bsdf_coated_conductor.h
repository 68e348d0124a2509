// bsdf_coated_conductor.h: a dielectric coat (bsdf_coated.h) over a conductor (bsdf_conductor.h):
// pbrt-v4's coatedconductor, each layer rough or smooth.
//
// The base (complex IOR divided by the coat's eta, as pbrt-v4, since the metal sits in the coat's
// medium). wo refracts into the layer as wo' = (wo.x / eta, wo.y / eta, c_t), the base reflects,
// wi' refracts out. Radiance through a smooth interface (L / eta^2 conserved,
// eta^2 c_t d omega_t = c_i d omega_i) gives, for a rough conductor f_cond,
//   f_b(wo, wi) = (1 - F_o) (1 - F_i) f_cond(wo', wi') / eta^2,
// one pass through the layer; the light the coat reflects back down is dropped (slightly darker
// than pbrt-v4 for rough bases). Its albedo is (1 - F_o) times the base's albedo over the
// directions that escape, <= 1 - F_o. A smooth conductor keeps every inter-reflection in the
// mirror direction, a geometric series with ratio F_o R_c (R_c = FrComplex(c_t)): the base's
// delta weight is (1 - F_o)^2 R_c / (1 - F_o R_c) <= 1 - F_o, exact for a smooth coat.
//
// The base's weight in the lobe selection is w_b = (1 - F_o) mean(R_c). Rough base directions are
// sampled by refracting wo in, sampling the conductor's visible normals and refracting out, with
// the Jacobian d omega' / d omega = c_i / (eta^2 c_i') of the exit refraction:
//   pdf_b(wi) = pdf_cond(wo', wi') c_i / (eta^2 c_i').
// Entry points as bsdf.h describes them.
#ifndef MLTEDIT_BSDF_COATED_CONDUCTOR_H
#define MLTEDIT_BSDF_COATED_CONDUCTOR_H

#include "kernels/shared/bsdf/bsdf_coated.h"

MLT_FN int coat_base_is_smooth(const Material* m) {
    return ggx_is_smooth(ggx_make(m->base_alpha_x, m->base_alpha_y));
}

// w (upper side, outside) refracted into the coat, as the direction the base sees: (x, y) / eta
// and the transmitted cosine. 0 at total internal reflection (eta < 1 only).
MLT_FN int coat_refract_in(float3 w, float eta, float3* w_in) {
    float sin2_t = (w.x * w.x + w.y * w.y) / (eta * eta);
    if (sin2_t >= 1.0f) return 0;
    *w_in = make_float3(w.x / eta, w.y / eta, sqrt(1.0f - sin2_t));
    return 1;
}

// The inverse: w_in (inside, upper side) refracted out; 0 at total internal reflection.
MLT_FN int coat_refract_out(float3 w_in, float eta, float3* w) {
    float sin2_o = (w_in.x * w_in.x + w_in.y * w_in.y) * (eta * eta);
    if (sin2_o >= 1.0f) return 0;
    *w = make_float3(w_in.x * eta, w_in.y * eta, sqrt(1.0f - sin2_o));
    return 1;
}

MLT_FN float3 coated_conductor_eta(const Material* m) {
    return load_float3_private(m->cond_eta) / m->eta;
}

MLT_FN float3 coated_conductor_k(const Material* m) {
    return load_float3_private(m->cond_k) / m->eta;
}

// Per wo (upper side): F_o, the base's Fresnel R_c at the refracted angle (0 when no light
// enters) and the probability of choosing the coat's lobe.
MLT_FN float coated_conductor_terms(const Material* m, float3 wo, float3* R_c, float* P_c) {
    float F_o = fr_dielectric(wo.z, m->eta);
    float3 w_in;
    *R_c = make_float3(0.0f, 0.0f, 0.0f);
    if (F_o < 1.0f && coat_refract_in(wo, m->eta, &w_in))
        *R_c = fr_complex_rgb(w_in.z, coated_conductor_eta(m), coated_conductor_k(m));
    float w_b = (1.0f - F_o) * mean3(*R_c);
    *P_c = F_o + w_b > 0.0f ? F_o / (F_o + w_b) : 1.0f;
    return F_o;
}

// The smooth base's delta weight (1 - F_o)^2 R_c / (1 - F_o R_c).
MLT_FN float3 coated_conductor_base_weight(float F_o, float3 R_c) {
    if (!(F_o < 1.0f)) return make_float3(0.0f, 0.0f, 0.0f);
    float3 one = make_float3(1.0f, 1.0f, 1.0f);
    return R_c * ((1.0f - F_o) * (1.0f - F_o)) / (one - R_c * F_o);
}

MLT_FN int coated_conductor_has_nondelta(const Material* m) {
    return !coat_is_smooth(m) || !coat_base_is_smooth(m);
}

MLT_FN void coated_conductor_eval_nondelta(const Material* m, float3 wo, float3 wi, float3* f,
                                           float* pdf) {
    *f = make_float3(0.0f, 0.0f, 0.0f);
    *pdf = 0.0f;
    if (!same_hemisphere(wo, wi)) return;
    int flip = wo.z < 0.0f;
    wo = coat_upper(wo, flip);
    wi = coat_upper(wi, flip);
    float3 R_c;
    float P_c;
    float F_o = coated_conductor_terms(m, wo, &R_c, &P_c);
    float F_i = fr_dielectric(wi.z, m->eta);
    if (!coat_is_smooth(m)) {
        float pc;
        float fc = coat_rough_eval(m, wo, wi, F_o, F_i, &pc);
        *f = make_float3(fc, fc, fc);
        *pdf = P_c * pc;
    }
    float3 wo_in, wi_in;
    if (!coat_base_is_smooth(m) && F_o < 1.0f && coat_refract_in(wo, m->eta, &wo_in) &&
        coat_refract_in(wi, m->eta, &wi_in)) {
        float3 fb;
        float pb;
        conductor_lobe_eval(ggx_make(m->base_alpha_x, m->base_alpha_y), coated_conductor_eta(m),
                            coated_conductor_k(m), wo_in, wi_in, &fb, &pb);
        float inv_eta2 = 1.0f / (m->eta * m->eta);
        *f += fb * ((1.0f - F_o) * (1.0f - F_i) * inv_eta2);
        *pdf += (1.0f - P_c) * pb * (wi.z * inv_eta2 / wi_in.z);
    }
}

// The delta lobe in the mirror direction: the smooth coat (F_o, probability P_c), the smooth base
// (its series, probability 1 - P_c), or both in one lobe (probability 1).
MLT_FN int coated_conductor_delta_lobe(const Material* m, float3 wo, uint lobe, float lobe_eta,
                                       float3* weight, float* prob, float* cos_i) {
    (void)lobe_eta, (void)cos_i;
    if (lobe != MLT_LOBE_REFLECT) return 0;
    int coat = coat_is_smooth(m), base = coat_base_is_smooth(m);
    if (!coat && !base) return 0;
    float3 R_c;
    float P_c;
    float F_o = coated_conductor_terms(m, coat_upper(wo, wo.z < 0.0f), &R_c, &P_c);
    float3 wb = coated_conductor_base_weight(F_o, R_c);
    if (coat && base) {
        *weight = wb + make_float3(F_o, F_o, F_o);
        *prob = 1.0f;
    } else if (coat) {
        *weight = make_float3(F_o, F_o, F_o);
        *prob = P_c;
    } else {
        *weight = wb;
        *prob = 1.0f - P_c;
    }
    return *prob > 0.0f && max_component(*weight) > 0.0f;
}

// Chooses the coat (u_lobe < P_c) or the base; *delta says the direction is the mirror direction
// of a smooth layer (a delta lobe).
MLT_FN int coated_conductor_sample(const Material* m, float3 wo, float u_lobe, float2 u, float3* wi,
                                   int* delta) {
    *delta = 0;
    int flip = wo.z < 0.0f;
    float3 wu = coat_upper(wo, flip);
    int coat_smooth = coat_is_smooth(m), base_smooth = coat_base_is_smooth(m);
    if (coat_smooth && base_smooth) {
        *delta = 1;
        return 1;
    }
    float3 R_c;
    float P_c;
    float F_o = coated_conductor_terms(m, wu, &R_c, &P_c);
    float3 w;
    if (u_lobe < P_c) {
        if (coat_smooth) {
            *delta = 1;
            return 1;
        }
        if (!coat_rough_sample(m, wu, u, &w)) return 0;
    } else {
        if (base_smooth) {
            *delta = 1;
            return 1;
        }
        float3 wo_in, wi_in;
        if (!(F_o < 1.0f) || !coat_refract_in(wu, m->eta, &wo_in)) return 0;
        if (!conductor_lobe_sample(ggx_make(m->base_alpha_x, m->base_alpha_y), wo_in, u, &wi_in))
            return 0;
        if (!coat_refract_out(wi_in, m->eta, &w)) return 0; // trapped by the coat
    }
    *wi = coat_upper(w, flip);
    return 1;
}

MLT_FN int coated_conductor_sample_direction(const Material* m, float3 wo, float u_lobe,
                                             float2 u_dir, float3* wi, uint* lobe) {
    int delta = 0;
    int ok = coated_conductor_sample(m, wo, u_lobe, u_dir, wi, &delta);
    return coat_sampled(ok, delta, wo, wi, lobe);
}

#endif // MLTEDIT_BSDF_COATED_CONDUCTOR_H
