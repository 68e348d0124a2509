// materials.cpp: Material, MakeNamedMaterial, NamedMaterial and Texture (see materials.h).
#include "materials.h"

#include "../kernels/shared/bsdf_mix.h"
#include "../kernels/shared/fresnel.h"
#include "color_param.h"
#include "named_spectra.h"
#include "spectrum_rgb.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

namespace mltedit {

namespace {

const char* kSupportedMaterials =
    "diffuse, coateddiffuse, conductor, coatedconductor, dielectric, thindielectric, "
    "diffusetransmission, mix, interface (pbrt-v3 names: matte, plastic, substrate, metal, glass, "
    "mirror, none)";

Material blank(uint type) {
    Material m;
    std::memset(&m, 0, sizeof m);
    m.type = type;
    return m;
}

void store(float* dst, float3 c) {
    dst[0] = c.x;
    dst[1] = c.y;
    dst[2] = c.z;
}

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

// A colour parameter, or a "texture" parameter naming a spectrum texture. A constant texture
// gives its value; any other sets *tex to 1 + its node (when tex is given; else an error) and
// returns `def`. A given parameter that is not a varying texture sets *tex to 0.
float3 color_or_texture(const ParamList& params, const std::string& name, float3 def,
                        const TextureTable& textures, ColorUse use, Range range,
                        uint* tex = nullptr) {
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

// A float parameter, or a "texture" parameter naming a float texture (as color_or_texture).
float float_or_texture(const ParamList& params, const std::string& name, float def,
                       const TextureTable& textures, Range range, uint* tex = nullptr) {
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

// Dielectric eta: a float, a named glass, sampled pairs (value near 550 nm) or a float texture.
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

// GGX alpha from `prefix`roughness, `prefix`uroughness and `prefix`vroughness (pbrt-v4's
// "interface." and "conductor." prefixes of coatedconductor), `def` when none is given. With
// `textured`, varying textures go to its tex_alpha_x / tex_alpha_y (Material.tex_*), else they
// are refused.
void read_alpha(const ParamList& params, const TextureTable& textures, const std::string& prefix,
                float def, float& alpha_x, float& alpha_y, Material* textured = nullptr) {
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

void set_roughness(Material& m, const ParamList& params, const TextureTable& textures) {
    read_alpha(params, textures, "", 0, m.alpha_x, m.alpha_y, &m);
}

// A reflectance-like colour clamped to [0, 1] as pbrt-v4 does, with a warning when it was above.
float3 clamp_reflectance(const ParamList& params, const std::string& name, float3 r,
                         std::vector<std::string>& warnings) {
    if (r.x > 1 || r.y > 1 || r.z > 1) {
        warnings.push_back(params.find(name)->loc.str() + ": warning: \"" + name +
                           "\" above 1 in " + params.context() + " is clamped to 1");
        r = make_float3(std::fmin(r.x, 1.0f), std::fmin(r.y, 1.0f), std::fmin(r.z, 1.0f));
    }
    return r;
}

// Parameters of pbrt-v4's stochastic layer that the analytic model of bsdf_coated.h accepts but
// does not simulate: thickness (no attenuation), maxdepth and nsamples (no random walk), and the
// medium between the layers (albedo and g), which is reported when it is not empty.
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

// A coated diffuse material (bsdf_coated.h) from its resolved parameters.
Material coated_diffuse(float3 reflectance, float3 tint, float eta, float alpha_x, float alpha_y) {
    Material m = blank(MLT_MAT_COATED_DIFFUSE);
    store(m.reflectance, reflectance);
    store(m.tint, tint);
    m.eta = eta;
    m.alpha_x = alpha_x;
    m.alpha_y = alpha_y;
    m.coat_re = fr_dielectric_hemispherical(eta);
    return m;
}

// `m` with the texture fields of `tex` (types.h, Material.tex_*).
Material with_textures(Material m, const Material& tex) {
    m.tex_reflectance = tex.tex_reflectance;
    m.tex_alpha_x = tex.tex_alpha_x;
    m.tex_alpha_y = tex.tex_alpha_y;
    m.tex_flags = tex.tex_flags;
    return m;
}

Material make_coated_conductor(const ParamList& params, const TextureTable& textures,
                               std::vector<std::string>& warnings) {
    Material m = blank(MLT_MAT_COATED_CONDUCTOR);
    read_alpha(params, textures, "interface.", 0, m.alpha_x, m.alpha_y);
    read_alpha(params, textures, "conductor.", 0, m.base_alpha_x, m.base_alpha_y);
    m.eta = dielectric_eta(params, "interface.eta", textures, warnings);
    accept_layer_parameters(params, textures, warnings);
    const Param* refl = params.find("reflectance");
    if (refl && (params.has("conductor.eta") || params.has("conductor.k")))
        params.fail(*refl, "cannot be given together with \"conductor.eta\" or \"conductor.k\" "
                           "(pbrt-v4 refuses both)");
    if (refl) {
        // pbrt-v4's artist mode: eta = 1 and k = 2 sqrt(r) / sqrt(1 - r), which gives
        // reflectance r at normal incidence ((1 - 1)^2 + k^2) / ((1 + 1)^2 + k^2) = r.
        float3 r = color_or_texture(params, "reflectance", make_float3(0, 0, 0), textures,
                                    ColorUse::Reflectance, Range::NonNegative);
        auto k_of = [](float v) {
            v = std::fmin(std::fmax(v, 0.0f), 0.9999f);
            return 2 * std::sqrt(v) / std::sqrt(1 - v);
        };
        store(m.cond_eta, make_float3(1, 1, 1));
        store(m.cond_k, make_float3(k_of(r.x), k_of(r.y), k_of(r.z)));
        return m;
    }
    float3 cu_eta, cu_k;
    lookup_named_spectrum("metal-Cu-eta", cu_eta);
    lookup_named_spectrum("metal-Cu-k", cu_k);
    store(m.cond_eta, color_or_texture(params, "conductor.eta", cu_eta, textures,
                                       ColorUse::Unbounded, Range::Positive));
    store(m.cond_k, color_or_texture(params, "conductor.k", cu_k, textures, ColorUse::Unbounded,
                                     Range::NonNegative));
    return m;
}

// pbrt-v4 "mix": two named materials (defined before the mix) and the probability of the second.
Material make_mix(const ParamList& params, const Param* names, const TextureTable& textures,
                  const SceneDesc& scene) {
    params.expect_type(*names, {ParamType::String});
    if (names->strings.size() != 2)
        params.fail(*names, fmt::format("must name two materials (got {})", names->strings.size()));
    Material m = blank(MLT_MAT_MIX);
    uint* ids[2] = {&m.mix_a, &m.mix_b};
    for (int i = 0; i < 2; ++i) {
        auto it = scene.named_materials.find(names->strings[i]);
        if (it == scene.named_materials.end())
            params.fail(*names, "names the material \"" + names->strings[i] +
                                    "\", which is not defined (define it with MakeNamedMaterial "
                                    "before the mix)");
        *ids[i] = uint(it->second);
    }
    float amount = float_or_texture(params, "amount", 0.5f, textures, Range::Any);
    m.mix_amount = std::fmin(std::fmax(amount, 0.0f), 1.0f); // pbrt-v4: <= 0 first, >= 1 second
    return m;
}

// Mixes may name mixes: refuses cycles (possible when an edit redefines a material a mix uses)
// and chains deeper than the kernels resolve (MLT_MIX_MAX_DEPTH).
void check_mixes(const SceneDesc& scene, const SourceLoc& loc) {
    const size_t n = scene.materials.size();
    std::vector<int> depth(n, -1); // -1 unknown, -2 on the current path
    auto label = [&](size_t i) {
        return scene.material_names[i].empty() ? fmt::format("#{}", i)
                                               : "\"" + scene.material_names[i] + "\"";
    };
    // Iterative depth-first search (mix chains are short, but a file may hold many).
    for (size_t root = 0; root < n; ++root) {
        if (depth[root] >= 0) continue;
        std::vector<std::pair<size_t, int>> stack = {{root, 0}};
        while (!stack.empty()) {
            auto& [i, child] = stack.back();
            const Material& m = scene.materials[i];
            if (m.type != MLT_MAT_MIX) {
                depth[i] = 0;
                stack.pop_back();
                continue;
            }
            if (child == 0) depth[i] = -2;
            if (child < 2) {
                size_t c = child == 0 ? m.mix_a : m.mix_b;
                ++child;
                if (depth[c] == -2)
                    throw SceneError(loc, "mix material " + label(c) +
                                              " contains itself (a cycle of mix materials)");
                if (depth[c] == -1) stack.push_back({c, 0});
                continue;
            }
            depth[i] = 1 + std::max(depth[m.mix_a], depth[m.mix_b]);
            if (depth[i] > MLT_MIX_MAX_DEPTH)
                throw SceneError(loc, fmt::format("mix material {} nests {} mixes; at most {} are "
                                                  "supported",
                                                  label(i), depth[i], MLT_MIX_MAX_DEPTH));
            stack.pop_back();
        }
    }
}

} // namespace

Material diffuse_material(float3 reflectance) {
    Material m = blank(MLT_MAT_DIFFUSE);
    store(m.reflectance, reflectance);
    return m;
}

Material make_material(const std::string& type, const SourceLoc& type_loc, const ParamList& params,
                       const TextureTable& textures, const SceneDesc& scene,
                       const LoadOptions& options, std::vector<std::string>& warnings) {
    const float3 grey = make_float3(0.5f, 0.5f, 0.5f);
    if (type == "mix") {
        const Param* names = params.find("materials");
        if (!names)
            throw SceneError(type_loc, "mix material (" + params.context() +
                                           ") needs the parameter \"string materials\" naming two "
                                           "materials");
        return make_mix(params, names, textures, scene);
    }
    if (type == "diffuse" || type == "matte") {
        const char* name = type == "diffuse" ? "reflectance" : "Kd";
        uint tex = 0;
        float3 r = color_or_texture(params, name, grey, textures, ColorUse::Reflectance,
                                    Range::NonNegative, &tex);
        if (r.x > 1 || r.y > 1 || r.z > 1) {
            warnings.push_back(params.find(name)->loc.str() + ": warning: reflectance above 1 in " +
                               params.context() + " is clamped to 1");
            r = make_float3(std::fmin(r.x, 1.0f), std::fmin(r.y, 1.0f), std::fmin(r.z, 1.0f));
        }
        Material m = diffuse_material(r);
        m.tex_reflectance = tex;
        return m;
    }
    if (type == "conductor" || type == "metal") {
        if (const Param* p = params.find("reflectance"))
            params.fail(*p, "is not supported (pbrt-v4's artist-friendly conductor); give "
                            "\"eta\" and \"k\" instead");
        float3 cu_eta, cu_k;
        lookup_named_spectrum("metal-Cu-eta", cu_eta);
        lookup_named_spectrum("metal-Cu-k", cu_k);
        Material m = blank(MLT_MAT_CONDUCTOR);
        store(m.cond_eta, color_or_texture(params, "eta", cu_eta, textures, ColorUse::Unbounded,
                                           Range::Positive));
        store(m.cond_k, color_or_texture(params, "k", cu_k, textures, ColorUse::Unbounded,
                                         Range::NonNegative));
        set_roughness(m, params, textures);
        return m;
    }
    if (type == "dielectric" || type == "glass") {
        Material m = blank(MLT_MAT_DIELECTRIC);
        const char* name = (type == "glass" && !params.has("eta")) ? "index" : "eta";
        m.eta = dielectric_eta(params, name, textures, warnings);
        set_roughness(m, params, textures);
        return m;
    }
    if (type == "mirror") {
        Material m = blank(MLT_MAT_MIRROR);
        store(m.reflectance,
              color_or_texture(params, "Kr", make_float3(0.9f, 0.9f, 0.9f), textures,
                               ColorUse::Reflectance, Range::NonNegative, &m.tex_reflectance));
        return m;
    }
    if (type == "interface" || type == "none") return blank(MLT_MAT_INTERFACE);
    if (type == "coateddiffuse") {
        Material tex = blank(0); // collects the texture fields
        float3 r = clamp_reflectance(params, "reflectance",
                                     color_or_texture(params, "reflectance", grey, textures,
                                                      ColorUse::Reflectance, Range::NonNegative,
                                                      &tex.tex_reflectance),
                                     warnings);
        float ax, ay;
        read_alpha(params, textures, "", 0, ax, ay, &tex);
        float eta = dielectric_eta(params, "eta", textures, warnings);
        accept_layer_parameters(params, textures, warnings);
        return with_textures(coated_diffuse(r, make_float3(1, 1, 1), eta, ax, ay), tex);
    }
    if (type == "plastic") {
        // pbrt-v3: Lambertian Kd plus a GGX reflection Ks F(eta 1.5); here Kd under a coat of
        // eta 1.5 whose reflection is scaled by Ks (at most 1, so that energy is conserved).
        const float3 quarter = make_float3(0.25f, 0.25f, 0.25f);
        Material tex = blank(0);
        float3 kd = clamp_reflectance(params, "Kd",
                                      color_or_texture(params, "Kd", quarter, textures,
                                                       ColorUse::Reflectance, Range::NonNegative,
                                                       &tex.tex_reflectance),
                                      warnings);
        float3 ks = clamp_reflectance(params, "Ks",
                                      color_or_texture(params, "Ks", quarter, textures,
                                                       ColorUse::Reflectance, Range::NonNegative),
                                      warnings);
        float r = float_or_texture(params, "roughness", 0.1f, textures, Range::NonNegative,
                                   &tex.tex_alpha_x);
        const bool remap = params.get_bool("remaproughness", true);
        float alpha = remap ? std::sqrt(r) : r;
        tex.tex_alpha_y = tex.tex_alpha_x;
        if (remap && tex.tex_alpha_x) tex.tex_flags = MLT_MAT_TEX_REMAP_ROUGHNESS;
        return with_textures(coated_diffuse(kd, ks, 1.5f, alpha, alpha), tex);
    }
    if (type == "substrate") {
        // pbrt-v3's FresnelBlend: Kd under a specular layer reflecting Ks at normal incidence.
        // Here: a coat whose normal-incidence reflectance ((eta - 1) / (eta + 1))^2 is max(Ks),
        // eta = (1 + sqrt(R0)) / (1 - sqrt(R0)), tinted by Ks / max(Ks) (<= 1).
        Material tex = blank(0);
        float3 kd =
            clamp_reflectance(params, "Kd",
                              color_or_texture(params, "Kd", grey, textures, ColorUse::Reflectance,
                                               Range::NonNegative, &tex.tex_reflectance),
                              warnings);
        float3 ks = clamp_reflectance(params, "Ks",
                                      color_or_texture(params, "Ks", grey, textures,
                                                       ColorUse::Reflectance, Range::NonNegative),
                                      warnings);
        float ax, ay;
        read_alpha(params, textures, "", 0.1f, ax, ay, &tex);
        float r0 = std::fmin(std::fmax(ks.x, std::fmax(ks.y, ks.z)), 0.99f);
        float s = std::sqrt(r0);
        float3 tint = r0 > 0 ? make_float3(std::fmin(ks.x / r0, 1.0f), std::fmin(ks.y / r0, 1.0f),
                                           std::fmin(ks.z / r0, 1.0f))
                             : make_float3(1, 1, 1);
        return with_textures(coated_diffuse(kd, tint, (1 + s) / (1 - s), ax, ay), tex);
    }
    if (type == "coatedconductor") return make_coated_conductor(params, textures, warnings);
    if (type == "thindielectric") {
        Material m = blank(MLT_MAT_THIN_DIELECTRIC);
        m.eta = dielectric_eta(params, "eta", textures, warnings);
        return m;
    }
    if (type == "diffusetransmission") {
        const float3 quarter = make_float3(0.25f, 0.25f, 0.25f);
        float3 r = color_or_texture(params, "reflectance", quarter, textures, ColorUse::Reflectance,
                                    Range::NonNegative);
        float3 t = color_or_texture(params, "transmittance", quarter, textures,
                                    ColorUse::Reflectance, Range::NonNegative);
        float scale = params.get_float("scale", 1, Range::NonNegative);
        float_or_texture(params, "sigma", 0, textures, Range::NonNegative); // pbrt-v4 ignores it
        params.get_bool("remaproughness", true);                            // likewise
        auto unit = [](float3 c) {
            return make_float3(std::fmin(c.x, 1.0f), std::fmin(c.y, 1.0f), std::fmin(c.z, 1.0f));
        };
        r = unit(r * scale);
        t = unit(t * scale);
        if (r.x + t.x > 1 || r.y + t.y > 1 || r.z + t.z > 1)
            warnings.push_back(type_loc.str() + ": warning: reflectance + transmittance of " +
                               params.context() +
                               " exceeds 1: the surface scatters more than it "
                               "receives (pbrt-v4 renders it the same way)");
        Material m = blank(MLT_MAT_DIFFUSE_TRANSMISSION);
        store(m.reflectance, r);
        store(m.tint, t);
        return m;
    }

    std::string message = "material type \"" + type + "\" (" + params.context() +
                          ") is not supported; supported: " + kSupportedMaterials;
    if (!options.lenient) throw SceneError(type_loc, message);
    params.mark_all_used();
    warnings.push_back(type_loc.str() + ": warning: " + message +
                       "; substituted a grey diffuse (reflectance 0.5)");
    return diffuse_material(grey);
}

void SceneParser::material_directive(const Token& word, Lexer& lexer, bool named) {
    require_world(word);
    Token first = expect_string(lexer, word, named ? "a material name" : "a material type");
    ParamList params = ParamList::parse(lexer);
    std::string type = first.text;
    SourceLoc type_loc = first.loc;
    if (named) {
        params.set_context("MakeNamedMaterial \"" + first.text + "\"");
        const Param* tp = params.find("type");
        if (!tp)
            throw SceneError(word.loc, "MakeNamedMaterial \"" + first.text +
                                           "\" needs the parameter \"string type\"");
        type = params.get_string("type", "");
        type_loc = tp->loc;
    } else {
        params.set_context("Material \"" + first.text + "\"");
    }
    Material m =
        make_material(type, type_loc, params, textures_, scene_, options_, scene_.warnings);

    if (named) {
        auto it = scene_.named_materials.find(first.text);
        if (it != scene_.named_materials.end()) {
            if (!allow_redefinitions_) {
                const SourceLoc& was = scene_.material_locs[it->second];
                throw SceneError(first.loc, "named material \"" + first.text +
                                                "\" is defined twice (first at " + was.str() + ")");
            }
            scene_.materials[it->second] = m;
            scene_.material_locs[it->second] = word.loc;
        } else {
            scene_.named_materials[first.text] = int(scene_.materials.size());
            scene_.materials.push_back(m);
            scene_.material_names.push_back(first.text);
            scene_.material_locs.push_back(word.loc);
        }
    } else {
        state_.material = int(scene_.materials.size());
        scene_.materials.push_back(m);
        scene_.material_names.push_back("");
        scene_.material_locs.push_back(word.loc);
    }
    if (m.type == MLT_MAT_MIX || allow_redefinitions_) check_mixes(scene_, type_loc);
    report_unused(params);
}

void SceneParser::named_material(const Token& word, Lexer& lexer) {
    require_world(word);
    Token name = expect_string(lexer, word, "a material name");
    auto it = scene_.named_materials.find(name.text);
    if (it == scene_.named_materials.end())
        throw SceneError(name.loc, "unknown named material \"" + name.text +
                                       "\" (define it with MakeNamedMaterial first)");
    state_.material = it->second;
}

} // namespace mltedit
