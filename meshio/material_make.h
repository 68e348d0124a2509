// material_make.h: the one set of Material constructors, used by the scene loader (materials.cpp)
// and by the tests (tests/support/bsdf_cases.h).
//
// Each takes its type's resolved parameters (pbrt's names and defaults: materials.h) and sets the
// Material fields that types.h documents for that type, on a zeroed struct: pad lanes and unused
// fields stay 0, so equal definitions compare equal bytewise (the edit logic relies on that).
// Fields the kernels derive from the parameters (coat_re) are computed here and nowhere else.
// Roughness arrives as GGX alpha (remapped already) and colours as linear RGB.
#pragma once

#include "kernels/shared/bsdf/fresnel.h"
#include "kernels/shared/core/types.h"

namespace mltedit {

// A zeroed Material of the given type (MLT_MAT_*).
inline Material blank_material(uint type) {
    Material m = {};
    m.type = type;
    return m;
}

// The rgb lanes of a Material colour field (its pad lane stays 0).
inline void store_rgb(float* dst, float3 c) {
    dst[0] = c.x;
    dst[1] = c.y;
    dst[2] = c.z;
}

inline Material diffuse_material(float3 reflectance) {
    Material m = blank_material(MLT_MAT_DIFFUSE);
    store_rgb(m.reflectance, reflectance);
    return m;
}

// A conductor with GGX alphas and complex IOR eta + i k (smooth below MLT_SMOOTH_ALPHA).
inline Material conductor_material(float alpha_x, float alpha_y, float3 eta, float3 k) {
    Material m = blank_material(MLT_MAT_CONDUCTOR);
    m.alpha_x = alpha_x;
    m.alpha_y = alpha_y;
    store_rgb(m.cond_eta, eta);
    store_rgb(m.cond_k, k);
    return m;
}

inline Material dielectric_material(float eta, float alpha_x, float alpha_y) {
    Material m = blank_material(MLT_MAT_DIELECTRIC);
    m.eta = eta;
    m.alpha_x = alpha_x;
    m.alpha_y = alpha_y;
    return m;
}

inline Material mirror_material(float3 kr) {
    Material m = blank_material(MLT_MAT_MIRROR);
    store_rgb(m.reflectance, kr);
    return m;
}

inline Material interface_material() {
    return blank_material(MLT_MAT_INTERFACE);
}

// A Lambertian base under a coat of IOR eta and GGX alphas whose reflection is scaled by tint
// (pbrt-v3 plastic's Ks; 1 for coateddiffuse). The kernels read the coat's hemispherical
// reflectance, coat_re, instead of integrating it per hit (bsdf_coated_diffuse.h).
inline Material coated_diffuse_material(float3 reflectance, float eta, float alpha_x, float alpha_y,
                                        float3 tint = make_float3(1.0f, 1.0f, 1.0f)) {
    Material m = blank_material(MLT_MAT_COATED_DIFFUSE);
    store_rgb(m.reflectance, reflectance);
    store_rgb(m.tint, tint);
    m.eta = eta;
    m.alpha_x = alpha_x;
    m.alpha_y = alpha_y;
    m.coat_re = fr_dielectric_hemispherical(eta);
    return m;
}

// A coat (IOR eta, GGX alphas) over a conductor (GGX alphas, complex IOR cond_eta + i cond_k).
inline Material coated_conductor_material(float eta, float coat_alpha_x, float coat_alpha_y,
                                          float base_alpha_x, float base_alpha_y, float3 cond_eta,
                                          float3 cond_k) {
    Material m = blank_material(MLT_MAT_COATED_CONDUCTOR);
    m.eta = eta;
    m.alpha_x = coat_alpha_x;
    m.alpha_y = coat_alpha_y;
    m.base_alpha_x = base_alpha_x;
    m.base_alpha_y = base_alpha_y;
    store_rgb(m.cond_eta, cond_eta);
    store_rgb(m.cond_k, cond_k);
    return m;
}

inline Material thin_dielectric_material(float eta) {
    Material m = blank_material(MLT_MAT_THIN_DIELECTRIC);
    m.eta = eta;
    return m;
}

inline Material diffuse_transmission_material(float3 reflectance, float3 transmittance) {
    Material m = blank_material(MLT_MAT_DIFFUSE_TRANSMISSION);
    store_rgb(m.reflectance, reflectance);
    store_rgb(m.tint, transmittance);
    return m;
}

// Material a with probability 1 - amount, b with probability amount (indices into the same
// material table; bsdf_mix.h).
inline Material mix_material(uint a, uint b, float amount) {
    Material m = blank_material(MLT_MAT_MIX);
    m.mix_a = a;
    m.mix_b = b;
    m.mix_amount = amount;
    return m;
}

} // namespace mltedit
