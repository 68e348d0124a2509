// material_params.cpp: the parameter readers of the material types (see material_params.h).
#include "meshio/material_params.h"

#include "meshio/color_param.h"
#include "meshio/named_spectra.h"
#include "meshio/spectrum_rgb.h"

#include <fmt/format.h>

#include <cmath>

namespace mltedit {

namespace {

// Values of a texture (or any colour) must respect the range of the parameter that uses them.
void check_color_range(const ParamList& params, const Param& p, float3 c, Range range,
                       const std::string& what) {
    for (float v : {c.x, c.y, c.z}) {
        if ((range == Range::NonNegative && v < 0) || (range == Range::Positive && !(v > 0)))
            params.fail(p,
                        fmt::format("uses {} with value {} {} {}, which must be {}", what, c.x, c.y,
                                    c.z, range == Range::Positive ? "positive" : "non-negative"));
    }
}

std::string texture_names(const std::map<std::string, uint>& names) {
    std::string out;
    for (const auto& [name, index] : names)
        out += (out.empty() ? "\"" : ", \"") + name + "\"";
    return out.empty() ? "(none)" : out;
}

// A texture parameter that names no texture of its kind: the error lists the ones that exist.
[[noreturn]] void unknown_texture(const ParamList& params, const Param& p,
                                  const TextureTable& textures, bool is_float) {
    const auto& mine = is_float ? textures.float_nodes : textures.spectrum_nodes;
    const auto& other = is_float ? textures.spectrum_nodes : textures.float_nodes;
    const char* kind = is_float ? "float" : "spectrum";
    params.fail(
        p, fmt::format("names the texture \"{}\", which is not a defined {} texture{}; the "
                       "{} textures are: {}",
                       p.strings[0], kind,
                       other.count(p.strings[0])
                           ? fmt::format(" (it is a {} texture)", is_float ? "spectrum" : "float")
                           : "",
                       kind, texture_names(mine)));
}

// A texture that varies over the surface, used by a parameter that `tex` is null for.
[[noreturn]] void untexturable(const ParamList& params, const Param& p) {
    params.fail(p, "names the texture \"" + p.strings[0] +
                       "\", which varies over the surface; this parameter takes only values and "
                       "constant textures (textured parameters: the reflectance of diffuse, "
                       "coateddiffuse, plastic, substrate and mirror, the roughness of "
                       "conductor, dielectric, coateddiffuse, plastic and substrate)");
}

} // namespace

float3 color_or_texture(const ParamList& params, const std::string& name, float3 def,
                        const TextureTable& textures, ColorUse use, Range range, uint* tex) {
    const Param* p = params.find(name);
    if (!p) return def;
    if (tex) *tex = 0;
    if (p->type != ParamType::Texture) return color_value(params, *p, use, range);
    params.expect_count(*p, 1);
    auto it = textures.spectra.find(p->strings[0]);
    if (it == textures.spectra.end()) {
        auto node = textures.spectrum_nodes.find(p->strings[0]);
        if (node == textures.spectrum_nodes.end()) unknown_texture(params, *p, textures, false);
        if (!tex) untexturable(params, *p);
        *tex = node->second + 1;
        return def;
    }
    check_color_range(params, *p, it->second, range, "texture \"" + p->strings[0] + "\"");
    return it->second;
}

float float_or_texture(const ParamList& params, const std::string& name, float def,
                       const TextureTable& textures, Range range, uint* tex) {
    const Param* p = params.find(name);
    if (!p) return def;
    if (tex) *tex = 0;
    if (p->type != ParamType::Texture) return params.get_float(name, def, range);
    params.expect_count(*p, 1);
    auto it = textures.floats.find(p->strings[0]);
    if (it == textures.floats.end()) {
        auto node = textures.float_nodes.find(p->strings[0]);
        if (node == textures.float_nodes.end()) unknown_texture(params, *p, textures, true);
        if (!tex) untexturable(params, *p);
        *tex = node->second + 1;
        return def;
    }
    float v = it->second;
    check_color_range(params, *p, make_float3(v, v, v), range, "texture \"" + p->strings[0] + "\"");
    return v;
}

float dielectric_eta(const ParamList& params, const std::string& name, const TextureTable& textures,
                     std::vector<std::string>& warnings) {
    const Param* p = params.find(name);
    if (!p) return 1.5f;
    float eta = 0;
    if (p->type == ParamType::Spectrum && !p->strings.empty()) {
        float3 c;
        if (!lookup_named_spectrum(p->strings[0], c))
            color_value(params, *p, ColorUse::Unbounded, Range::Positive); // throws: unknown name
        eta = c.y;
    } else if (p->type == ParamType::Spectrum) {
        eta = float(pairs_value_at(p->numbers, 550.0));
        warnings.push_back(p->loc.str() + ": warning: parameter \"" + p->decl() + "\" of " +
                           params.context() + " varies with wavelength; mltedit uses its value " +
                           "at 550 nm (no dispersion)");
    } else if (p->type == ParamType::Texture) {
        eta = float_or_texture(params, name, 1.5f, textures, Range::Positive);
    } else {
        eta = params.get_float(name, 1.5f, Range::Positive);
    }
    if (!(eta > 0)) params.fail(*p, fmt::format("must be positive (got {})", eta));
    return eta;
}

void read_alpha(const ParamList& params, const TextureTable& textures, const std::string& prefix,
                float def, float& alpha_x, float& alpha_y, Material* textured) {
    uint tr = 0, tu = 0, tv = 0;
    uint* want = textured ? &tr : nullptr;
    float r =
        float_or_texture(params, prefix + "roughness", def, textures, Range::NonNegative, want);
    tu = tv = tr; // uroughness and vroughness default to roughness, texture included
    float u = float_or_texture(params, prefix + "uroughness", r, textures, Range::NonNegative,
                               textured ? &tu : nullptr);
    float v = float_or_texture(params, prefix + "vroughness", r, textures, Range::NonNegative,
                               textured ? &tv : nullptr);
    bool remap = params.get_bool("remaproughness", true);
    alpha_x = remap ? std::sqrt(u) : u;
    alpha_y = remap ? std::sqrt(v) : v;
    if (textured) {
        textured->tex_alpha_x = tu;
        textured->tex_alpha_y = tv;
        if (remap && (tu || tv)) textured->tex_flags |= MLT_MAT_TEX_REMAP_ROUGHNESS;
    }
}

float3 clamp_reflectance(const ParamList& params, const std::string& name, float3 r,
                         std::vector<std::string>& warnings) {
    if (r.x > 1 || r.y > 1 || r.z > 1) {
        warnings.push_back(params.find(name)->loc.str() + ": warning: \"" + name +
                           "\" above 1 in " + params.context() + " is clamped to 1");
        r = make_float3(std::fmin(r.x, 1.0f), std::fmin(r.y, 1.0f), std::fmin(r.z, 1.0f));
    }
    return r;
}

void accept_layer_parameters(const ParamList& params, const TextureTable& textures,
                             std::vector<std::string>& warnings) {
    float_or_texture(params, "thickness", 0.01f, textures, Range::NonNegative);
    params.get_int("maxdepth", 10, Range::Positive);
    params.get_int("nsamples", 1, Range::Positive);
    if (const Param* g = params.find("g")) {
        float v = float_or_texture(params, "g", 0, textures, Range::Any);
        if (!(std::fabs(v) < 1)) params.fail(*g, fmt::format("must lie in (-1, 1) (got {})", v));
    }
    float3 albedo = color_or_texture(params, "albedo", make_float3(0, 0, 0), textures,
                                     ColorUse::Reflectance, Range::NonNegative);
    if (albedo.x > 0 || albedo.y > 0 || albedo.z > 0)
        warnings.push_back(params.find("albedo")->loc.str() + ": warning: the scattering medium " +
                           "between the layers of " + params.context() +
                           " (\"albedo\", \"g\") is " +
                           "not simulated by mltedit's analytic layer model");
}

} // namespace mltedit
