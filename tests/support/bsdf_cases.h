// bsdf_cases.h: materials, directions and uniform numbers for the BSDF tests.
//
// Materials come from the scene loader's constructors (meshio/material_make.h), so the tests see
// exactly what a scene file gives (the padding lanes stay zero, coat_re is derived). Uniform
// numbers come from std::mt19937 with a fixed seed per test, in [0, 1) with 24 random bits (the
// float grid of the kernels' samplers).
#pragma once

#include "kernels/shared/bsdf/bsdf.h"
#include "meshio/material_make.h"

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

// The materials, built by the scene loader's constructors (meshio/material_make.h), and a few
// cases made of them.
using mltedit::coated_conductor_material;
using mltedit::coated_diffuse_material;
using mltedit::conductor_material;
using mltedit::dielectric_material;
using mltedit::diffuse_material;
using mltedit::diffuse_transmission_material;
using mltedit::interface_material;
using mltedit::mirror_material;
using mltedit::mix_material;
using mltedit::thin_dielectric_material;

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
