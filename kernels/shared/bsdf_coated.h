// bsdf_coated.h: a dielectric coat over a Lambertian base (coateddiffuse; pbrt-v3 plastic and
// substrate) or over a conductor (coatedconductor), as deterministic analytic layer models.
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
// Coated diffuse base (Kelemen and Szirmay-Kalos 2001, Weidlich and Wilkie 2007 with the exact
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
//
// Coated conductor base (complex IOR divided by the coat's eta, as pbrt-v4, since the metal sits
// in the coat's medium). wo refracts into the layer as wo' = (wo.x / eta, wo.y / eta, c_t), the
// base reflects, wi' refracts out. Radiance through a smooth interface (L / eta^2 conserved,
// eta^2 c_t d omega_t = c_i d omega_i) gives, for a rough conductor f_cond,
//   f_b(wo, wi) = (1 - F_o) (1 - F_i) f_cond(wo', wi') / eta^2,
// one pass through the layer; the light the coat reflects back down is dropped (slightly darker
// than pbrt-v4 for rough bases). Its albedo is (1 - F_o) times the base's albedo over the
// directions that escape, <= 1 - F_o. A smooth conductor keeps every inter-reflection in the
// mirror direction, a geometric series with ratio F_o R_c (R_c = FrComplex(c_t)): the base's
// delta weight is (1 - F_o)^2 R_c / (1 - F_o R_c) <= 1 - F_o, exact for a smooth coat.
//
// Lobe selection: the coat with probability P_c = w_c / (w_c + w_b), w_c = F_o (times the mean
// tint), w_b the mean over channels of A_b (coated diffuse) or (1 - F_o) R_c (coated conductor).
// The pdf is the exact marginal P_c pdf_c + (1 - P_c) pdf_b of the two lobes; a delta lobe adds
// (1, probability) by identity (MLT_LOBE_REFLECT, bsdf.h). Rough base directions are sampled by
// refracting wo in, sampling the conductor's visible normals and refracting out, with the
// Jacobian d omega' / d omega = c_i / (eta^2 c_i') of the exit refraction:
//   pdf_b(wi) = pdf_cond(wo', wi') c_i / (eta^2 c_i').
#ifndef MLTEDIT_BSDF_COATED_H
#define MLTEDIT_BSDF_COATED_H

#include "bsdf_conductor.h"
#include "fresnel.h"
#include "microfacet.h"
#include "sampling.h"
#include "types.h"
#include "vecmath.h"

MLT_FN float mean3(float3 v) {
    return (v.x + v.y + v.z) * (1.0f / 3.0f);
}

MLT_FN int coat_is_smooth(const Material* m) {
    return ggx_is_smooth(ggx_make(m->alpha_x, m->alpha_y));
}

MLT_FN int coat_base_is_smooth(const Material* m) {
    return ggx_is_smooth(ggx_make(m->base_alpha_x, m->base_alpha_y));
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

// ------------------------------------------------------------------------------ coated diffuse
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

MLT_FN void coated_diffuse_eval(const Material* m, float3 wo, float3 wi, float3* f, float* pdf) {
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
MLT_FN int coated_diffuse_delta(const Material* m, float3 wo, float3* weight, float* prob) {
    if (!coat_is_smooth(m)) return 0;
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

// ---------------------------------------------------------------------------- coated conductor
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

MLT_FN void coated_conductor_eval(const Material* m, float3 wo, float3 wi, float3* f, float* pdf) {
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
MLT_FN int coated_conductor_delta(const Material* m, float3 wo, float3* weight, float* prob) {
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

#endif // MLTEDIT_BSDF_COATED_H
