// bsdf_cases.h: materials, directions and uniform numbers for the BSDF tests.
//
// Materials are built field by field from a zeroed struct, as the scene loader leaves them (the
// padding lanes stay zero). Uniform numbers come from std::mt19937 with a fixed seed per test, in
// [0, 1) with 24 random bits (the float grid of the kernels' samplers).
#pragma once

#include "kernels/shared/bsdf.h"

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace mltedit::test {

inline float uniform01(std::mt19937& rng) {
    return static_cast<float>(rng() >> 8) * 0x1p-24f;
}

inline float2 uniform2(std::mt19937& rng) {
    float a = uniform01(rng);
    return make_float2(a, uniform01(rng));
}

// The unit direction with polar cosine cos_theta (from +z) and azimuth phi.
inline float3 spherical_direction(float cos_theta, float phi) {
    float s = std::sqrt(std::fmax(0.0f, 1.0f - cos_theta * cos_theta));
    return make_float3(s * std::cos(phi), s * std::sin(phi), cos_theta);
}

inline void set3(float* dst, float3 v) {
    dst[0] = v.x;
    dst[1] = v.y;
    dst[2] = v.z;
}

inline Material diffuse_material(float3 reflectance) {
    Material m = {};
    m.type = MLT_MAT_DIFFUSE;
    set3(m.reflectance, reflectance);
    return m;
}

inline Material conductor_material(float alpha_x, float alpha_y, float3 eta, float3 k) {
    Material m = {};
    m.type = MLT_MAT_CONDUCTOR;
    m.alpha_x = alpha_x;
    m.alpha_y = alpha_y;
    set3(m.cond_eta, eta);
    set3(m.cond_k, k);
    return m;
}

// Copper-like complex IOR (pbrt's metal-Cu-eta/k at about 650, 550, 450 nm).
inline Material copper_material(float alpha_x, float alpha_y) {
    return conductor_material(alpha_x, alpha_y, make_float3(0.27f, 0.95f, 1.16f),
                              make_float3(3.61f, 2.58f, 2.40f));
}

// eta = 0, k = 1: r_parallel and r_perp have modulus 1 at every angle, so F = 1 (a perfect
// reflector, for the white furnace).
inline Material white_conductor_material(float alpha_x, float alpha_y) {
    return conductor_material(alpha_x, alpha_y, make_float3(0.0f, 0.0f, 0.0f),
                              make_float3(1.0f, 1.0f, 1.0f));
}

inline Material dielectric_material(float eta, float alpha_x, float alpha_y) {
    Material m = {};
    m.type = MLT_MAT_DIELECTRIC;
    m.eta = eta;
    m.alpha_x = alpha_x;
    m.alpha_y = alpha_y;
    return m;
}

inline Material mirror_material(float3 kr) {
    Material m = {};
    m.type = MLT_MAT_MIRROR;
    set3(m.reflectance, kr);
    return m;
}

inline Material interface_material() {
    Material m = {};
    m.type = MLT_MAT_INTERFACE;
    return m;
}

// A coated diffuse material (bsdf_coated.h) as the loader builds it: coat_re from eta.
inline Material coated_diffuse_material(float3 reflectance, float eta, float alpha_x, float alpha_y,
                                        float3 tint = make_float3(1.0f, 1.0f, 1.0f)) {
    Material m = {};
    m.type = MLT_MAT_COATED_DIFFUSE;
    set3(m.reflectance, reflectance);
    set3(m.tint, tint);
    m.eta = eta;
    m.alpha_x = alpha_x;
    m.alpha_y = alpha_y;
    m.coat_re = fr_dielectric_hemispherical(eta);
    return m;
}

// A coated conductor: coat (eta, alpha) over a conductor (base alpha, complex IOR).
inline Material coated_conductor_material(float eta, float coat_alpha_x, float coat_alpha_y,
                                          float base_alpha_x, float base_alpha_y, float3 cond_eta,
                                          float3 cond_k) {
    Material m = {};
    m.type = MLT_MAT_COATED_CONDUCTOR;
    m.eta = eta;
    m.alpha_x = coat_alpha_x;
    m.alpha_y = coat_alpha_y;
    m.base_alpha_x = base_alpha_x;
    m.base_alpha_y = base_alpha_y;
    set3(m.cond_eta, cond_eta);
    set3(m.cond_k, cond_k);
    return m;
}

// Copper under a coat of eta 1.5.
inline Material coated_copper_material(float coat_alpha, float base_alpha) {
    return coated_conductor_material(1.5f, coat_alpha, coat_alpha, base_alpha, base_alpha,
                                     make_float3(0.27f, 0.95f, 1.16f),
                                     make_float3(3.61f, 2.58f, 2.40f));
}

// A perfect reflector (eta 0, F = 1 at every angle for any k) under a coat of eta 1.5.
inline Material coated_white_conductor_material(float coat_alpha, float base_alpha) {
    return coated_conductor_material(1.5f, coat_alpha, coat_alpha, base_alpha, base_alpha,
                                     make_float3(0.0f, 0.0f, 0.0f), make_float3(1.0f, 1.0f, 1.0f));
}

inline Material thin_dielectric_material(float eta) {
    Material m = {};
    m.type = MLT_MAT_THIN_DIELECTRIC;
    m.eta = eta;
    return m;
}

inline Material diffuse_transmission_material(float3 reflectance, float3 transmittance) {
    Material m = {};
    m.type = MLT_MAT_DIFFUSE_TRANSMISSION;
    set3(m.reflectance, reflectance);
    set3(m.tint, transmittance);
    return m;
}

// Silver: pbrt's metal-Ag-eta and metal-Ag-k as the scene loader reduces them to RGB.
inline float3 silver_eta() {
    return make_float3(0.155265f, 0.116723f, 0.138381f);
}

inline float3 silver_k() {
    return make_float3(4.82834f, 3.12225f, 2.14695f);
}

// The coffee scene's materials (shared/scenes/coffee/scene-v4.pbrt), as the loader resolves them:
// coateddiffuse with alpha 0.001 (remaproughness false: just rough, not a delta) and 0.1, smooth
// glass, smooth silver and the lights' diffuse.
struct NamedMaterial {
    std::string name;
    Material m;
};

inline std::vector<NamedMaterial> coffee_materials() {
    return {{"Plastic_Orange", coated_diffuse_material(make_float3(1.0f, 0.378676f, 0.013473f),
                                                       1.5f, 0.001f, 0.001f)},
            {"Plastic_Black",
             coated_diffuse_material(make_float3(0.00631f, 0.00631f, 0.00631f), 1.5f, 0.1f, 0.1f)},
            {"Floor", coated_diffuse_material(make_float3(0.578596f, 0.578596f, 0.578596f), 1.5f,
                                              0.001f, 0.001f)},
            {"Glass", dielectric_material(1.5f, 0.0f, 0.0f)},
            {"Metal", conductor_material(0.0f, 0.0f, silver_eta(), silver_k())},
            {"light diffuse", diffuse_material(make_float3(0.5f, 0.5f, 0.5f))}};
}

// A material and an outgoing direction, with a name for the test log.
struct BsdfCase {
    std::string name;
    Material m;
    float3 wo;
};

} // namespace mltedit::test
