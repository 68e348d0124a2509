// materials.h: pbrt material definitions resolved into the shared Material struct (types.h).
//
// Supported types, pbrt-v4 names with their pbrt-v3 aliases, parameters and defaults:
//   diffuse (matte)      spectrum reflectance (v3: Kd) = 0.5, clamped to [0, 1] as pbrt-v4
//   conductor (metal)    spectrum eta = metal-Cu-eta, k = metal-Cu-k; float roughness = 0,
//                        uroughness, vroughness = roughness; bool remaproughness = true.
//                        "reflectance" (pbrt-v4's artist mode) is refused.
//   dielectric (glass)   float/spectrum eta (v3: index) = 1.5 (a named glass or sampled
//                        spectrum becomes its value near 550 nm); roughness as conductor
//   mirror (v3)          spectrum Kr = 0.9
//   interface (v3: none) no parameters: the ray passes through
//   coateddiffuse        spectrum reflectance = 0.5 (clamped to [0, 1]); roughness = 0,
//                        uroughness, vroughness, remaproughness as conductor; float/spectrum
//                        eta = 1.5; accepted but not simulated (bsdf_coated.h): float thickness
//                        = 0.01, spectrum albedo = 0 (a warning when not 0), float g = 0 (in
//                        (-1, 1)), integer maxdepth = 10, nsamples = 1
//   plastic (v3)         coateddiffuse with reflectance Kd = 0.25, eta 1.5, the coat's reflection
//                        scaled by Ks = 0.25 (clamped to [0, 1]), float roughness = 0.1
//   substrate (v3)       coateddiffuse with reflectance Kd = 0.5, uroughness = vroughness = 0.1,
//                        and a coat reflecting Ks = 0.5 at normal incidence: eta from
//                        R0 = max(Ks) (<= 0.99), tinted by Ks / max(Ks)
//   coatedconductor      interface.roughness, interface.uroughness, interface.vroughness = 0,
//                        interface.eta = 1.5, conductor.roughness, conductor.uroughness,
//                        conductor.vroughness = 0, remaproughness = true (both layers);
//                        spectrum conductor.eta, conductor.k = copper, or spectrum reflectance
//                        (pbrt-v4's artist mode: eta 1, k = 2 sqrt(r) / sqrt(1 - r)), not both;
//                        thickness, albedo, g, maxdepth, nsamples as coateddiffuse
//   thindielectric       float/spectrum eta = 1.5 (smooth only, as pbrt-v4)
//   diffusetransmission  spectrum reflectance = 0.25, transmittance = 0.25, float scale = 1;
//                        each scaled and clamped to [0, 1] (a warning when R + T > 1)
//   mix                  string materials (two named materials defined before it), float amount
//                        = 0.5 (clamped to [0, 1]): the probability of the second. Resolved per
//                        hit by a hash (bsdf_mix.h); cycles and nesting deeper than
//                        MLT_MIX_MAX_DEPTH are refused
// Roughness becomes GGX alpha: alpha = sqrt(roughness) when remaproughness is true (pbrt-v4's
// TrowbridgeReitzDistribution::RoughnessToAlpha), else alpha = roughness. Every colour or float
// parameter may also be a "texture" naming a constant texture (textures.cpp). Textures that vary
// over the surface (imagemap, checkerboard, ...) are accepted by the reflectance of diffuse,
// coateddiffuse, plastic and substrate (Kd) and mirror (Kr), and by roughness / uroughness /
// vroughness of conductor, dielectric, coateddiffuse and substrate (plastic: roughness); they
// become Material.tex_* and are evaluated per hit (kernels/shared/bsdf/texture.h). Elsewhere they
// are refused with the parameter's location. The Materials come from the constructors of
// material_make.h, so pad lanes and unused fields are 0 and equal definitions compare equal
// bytewise.
#pragma once

#include "meshio/material_make.h"
#include "meshio/parser.h"

#include <string>
#include <vector>

namespace mltedit {

// Resolves `type` (written at type_loc) with its parameters; `scene` supplies the named materials
// a mix refers to. An unsupported type throws, or, with options.lenient, gives a grey diffuse
// (0.5) and appends a warning.
Material make_material(const std::string& type, const SourceLoc& type_loc, const ParamList& params,
                       const TextureTable& textures, const SceneDesc& scene,
                       const LoadOptions& options, std::vector<std::string>& warnings);

} // namespace mltedit
