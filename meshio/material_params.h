// material_params.h: reading the parameters of a material definition (materials.cpp): colours and
// floats that may name textures, a dielectric's eta, GGX alphas from pbrt's roughness parameters,
// clamped reflectances and the layered materials' accepted but unsimulated parameters. Every
// reader marks what it reads as used and throws SceneError at the parameter's location.
#pragma once

#include "meshio/color_param.h"
#include "meshio/scene_desc.h"

#include <string>
#include <vector>

namespace mltedit {

// A colour parameter, or a "texture" parameter naming a spectrum texture. A constant texture
// gives its value; any other sets *tex to 1 + its node (when tex is given; else an error) and
// returns `def`. A given parameter that is not a varying texture sets *tex to 0.
float3 color_or_texture(const ParamList& params, const std::string& name, float3 def,
                        const TextureTable& textures, ColorUse use, Range range,
                        uint* tex = nullptr);

// A float parameter, or a "texture" parameter naming a float texture (as color_or_texture).
float float_or_texture(const ParamList& params, const std::string& name, float def,
                       const TextureTable& textures, Range range, uint* tex = nullptr);

// Dielectric eta: a float, a named glass, sampled pairs (value near 550 nm) or a float texture.
float dielectric_eta(const ParamList& params, const std::string& name, const TextureTable& textures,
                     std::vector<std::string>& warnings);

// GGX alpha from `prefix`roughness, `prefix`uroughness and `prefix`vroughness (pbrt-v4's
// "interface." and "conductor." prefixes of coatedconductor), `def` when none is given. With
// `textured`, varying textures go to its tex_alpha_x / tex_alpha_y (Material.tex_*), else they
// are refused.
void read_alpha(const ParamList& params, const TextureTable& textures, const std::string& prefix,
                float def, float& alpha_x, float& alpha_y, Material* textured = nullptr);

// A reflectance-like colour clamped to [0, 1] as pbrt-v4 does, with a warning when it was above.
float3 clamp_reflectance(const ParamList& params, const std::string& name, float3 r,
                         std::vector<std::string>& warnings);

// Parameters of pbrt-v4's stochastic layer that the analytic model of bsdf_coated.h accepts but
// does not simulate: thickness (no attenuation), maxdepth and nsamples (no random walk), and the
// medium between the layers (albedo and g), which is reported when it is not empty.
void accept_layer_parameters(const ParamList& params, const TextureTable& textures,
                             std::vector<std::string>& warnings);

} // namespace mltedit
