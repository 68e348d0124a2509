// materials.cpp: Material, MakeNamedMaterial and NamedMaterial (see materials.h). One function per
// pbrt material type reads its parameters (material_params.h) and builds the Material with the
// constructors of material_make.h.
#include "meshio/materials.h"

#include "kernels/shared/bsdf/bsdf_mix.h"
#include "meshio/material_make.h"
#include "meshio/material_params.h"
#include "meshio/named_spectra.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace mltedit {

namespace {

const char* kSupportedMaterials =
    "diffuse, coateddiffuse, conductor, coatedconductor, dielectric, thindielectric, "
    "diffusetransmission, mix, interface (pbrt-v3 names: matte, plastic, substrate, metal, glass, "
    "mirror, none)";

// What a material type's reader gets: the definition being resolved.
struct MaterialArgs {
    const std::string& type; // as written: a pbrt-v3 alias may name its parameters differently
    const SourceLoc& type_loc;
    const ParamList& params;
    const TextureTable& textures;
    const SceneDesc& scene; // the named materials a mix refers to
    std::vector<std::string>& warnings;
};

const float3 kGrey = {0.5f, 0.5f, 0.5f};

// `m` with the texture fields of `tex` (types.h, Material.tex_*).
Material with_textures(Material m, const Material& tex) {
    m.tex_reflectance = tex.tex_reflectance;
    m.tex_alpha_x = tex.tex_alpha_x;
    m.tex_alpha_y = tex.tex_alpha_y;
    m.tex_flags = tex.tex_flags;
    return m;
}

float3 copper_eta() {
    float3 c;
    lookup_named_spectrum("metal-Cu-eta", c);
    return c;
}

float3 copper_k() {
    float3 c;
    lookup_named_spectrum("metal-Cu-k", c);
    return c;
}

Material make_diffuse(const MaterialArgs& a) {
    const char* name = a.type == "diffuse" ? "reflectance" : "Kd";
    uint tex = 0;
    float3 r = color_or_texture(a.params, name, kGrey, a.textures, ColorUse::Reflectance,
                                Range::NonNegative, &tex);
    if (r.x > 1 || r.y > 1 || r.z > 1) {
        a.warnings.push_back(a.params.find(name)->loc.str() + ": warning: reflectance above 1 in " +
                             a.params.context() + " is clamped to 1");
        r = make_float3(std::fmin(r.x, 1.0f), std::fmin(r.y, 1.0f), std::fmin(r.z, 1.0f));
    }
    Material m = diffuse_material(r);
    m.tex_reflectance = tex;
    return m;
}

Material make_conductor(const MaterialArgs& a) {
    if (const Param* p = a.params.find("reflectance"))
        a.params.fail(*p, "is not supported (pbrt-v4's artist-friendly conductor); give "
                          "\"eta\" and \"k\" instead");
    float3 eta = color_or_texture(a.params, "eta", copper_eta(), a.textures, ColorUse::Unbounded,
                                  Range::Positive);
    float3 k = color_or_texture(a.params, "k", copper_k(), a.textures, ColorUse::Unbounded,
                                Range::NonNegative);
    Material tex = blank_material(0); // collects the texture fields
    float ax, ay;
    read_alpha(a.params, a.textures, "", 0, ax, ay, &tex);
    return with_textures(conductor_material(ax, ay, eta, k), tex);
}

Material make_dielectric(const MaterialArgs& a) {
    const char* name = (a.type == "glass" && !a.params.has("eta")) ? "index" : "eta";
    float eta = dielectric_eta(a.params, name, a.textures, a.warnings);
    Material tex = blank_material(0);
    float ax, ay;
    read_alpha(a.params, a.textures, "", 0, ax, ay, &tex);
    return with_textures(dielectric_material(eta, ax, ay), tex);
}

Material make_mirror(const MaterialArgs& a) {
    Material tex = blank_material(0);
    float3 kr = color_or_texture(a.params, "Kr", make_float3(0.9f, 0.9f, 0.9f), a.textures,
                                 ColorUse::Reflectance, Range::NonNegative, &tex.tex_reflectance);
    return with_textures(mirror_material(kr), tex);
}

Material make_interface(const MaterialArgs&) {
    return interface_material();
}

Material make_coated_diffuse(const MaterialArgs& a) {
    Material tex = blank_material(0);
    float3 r = clamp_reflectance(a.params, "reflectance",
                                 color_or_texture(a.params, "reflectance", kGrey, a.textures,
                                                  ColorUse::Reflectance, Range::NonNegative,
                                                  &tex.tex_reflectance),
                                 a.warnings);
    float ax, ay;
    read_alpha(a.params, a.textures, "", 0, ax, ay, &tex);
    float eta = dielectric_eta(a.params, "eta", a.textures, a.warnings);
    accept_layer_parameters(a.params, a.textures, a.warnings);
    return with_textures(coated_diffuse_material(r, eta, ax, ay), tex);
}

// pbrt-v3: Lambertian Kd plus a GGX reflection Ks F(eta 1.5); here Kd under a coat of eta 1.5
// whose reflection is scaled by Ks (at most 1, so that energy is conserved).
Material make_plastic(const MaterialArgs& a) {
    const float3 quarter = make_float3(0.25f, 0.25f, 0.25f);
    Material tex = blank_material(0);
    float3 kd = clamp_reflectance(a.params, "Kd",
                                  color_or_texture(a.params, "Kd", quarter, a.textures,
                                                   ColorUse::Reflectance, Range::NonNegative,
                                                   &tex.tex_reflectance),
                                  a.warnings);
    float3 ks = clamp_reflectance(a.params, "Ks",
                                  color_or_texture(a.params, "Ks", quarter, a.textures,
                                                   ColorUse::Reflectance, Range::NonNegative),
                                  a.warnings);
    float r = float_or_texture(a.params, "roughness", 0.1f, a.textures, Range::NonNegative,
                               &tex.tex_alpha_x);
    const bool remap = a.params.get_bool("remaproughness", true);
    float alpha = remap ? std::sqrt(r) : r;
    tex.tex_alpha_y = tex.tex_alpha_x;
    if (remap && tex.tex_alpha_x) tex.tex_flags = MLT_MAT_TEX_REMAP_ROUGHNESS;
    return with_textures(coated_diffuse_material(kd, 1.5f, alpha, alpha, ks), tex);
}

// pbrt-v3's FresnelBlend: Kd under a specular layer reflecting Ks at normal incidence. Here: a
// coat whose normal-incidence reflectance ((eta - 1) / (eta + 1))^2 is max(Ks),
// eta = (1 + sqrt(R0)) / (1 - sqrt(R0)), tinted by Ks / max(Ks) (<= 1).
Material make_substrate(const MaterialArgs& a) {
    Material tex = blank_material(0);
    float3 kd =
        clamp_reflectance(a.params, "Kd",
                          color_or_texture(a.params, "Kd", kGrey, a.textures, ColorUse::Reflectance,
                                           Range::NonNegative, &tex.tex_reflectance),
                          a.warnings);
    float3 ks = clamp_reflectance(a.params, "Ks",
                                  color_or_texture(a.params, "Ks", kGrey, a.textures,
                                                   ColorUse::Reflectance, Range::NonNegative),
                                  a.warnings);
    float ax, ay;
    read_alpha(a.params, a.textures, "", 0.1f, ax, ay, &tex);
    float r0 = std::fmin(std::fmax(ks.x, std::fmax(ks.y, ks.z)), 0.99f);
    float s = std::sqrt(r0);
    float3 tint = r0 > 0 ? make_float3(std::fmin(ks.x / r0, 1.0f), std::fmin(ks.y / r0, 1.0f),
                                       std::fmin(ks.z / r0, 1.0f))
                         : make_float3(1, 1, 1);
    return with_textures(coated_diffuse_material(kd, (1 + s) / (1 - s), ax, ay, tint), tex);
}

// The base's complex IOR: conductor.eta and conductor.k (copper by default), or pbrt-v4's artist
// mode, a reflectance r at normal incidence: eta = 1 and k = 2 sqrt(r) / sqrt(1 - r), since
// ((1 - 1)^2 + k^2) / ((1 + 1)^2 + k^2) = r.
void read_coated_conductor_base(const MaterialArgs& a, float3& eta, float3& k) {
    const Param* refl = a.params.find("reflectance");
    if (refl && (a.params.has("conductor.eta") || a.params.has("conductor.k")))
        a.params.fail(*refl, "cannot be given together with \"conductor.eta\" or \"conductor.k\" "
                             "(pbrt-v4 refuses both)");
    if (refl) {
        float3 r = color_or_texture(a.params, "reflectance", make_float3(0, 0, 0), a.textures,
                                    ColorUse::Reflectance, Range::NonNegative);
        auto k_of = [](float v) {
            v = std::fmin(std::fmax(v, 0.0f), 0.9999f);
            return 2 * std::sqrt(v) / std::sqrt(1 - v);
        };
        eta = make_float3(1, 1, 1);
        k = make_float3(k_of(r.x), k_of(r.y), k_of(r.z));
        return;
    }
    eta = color_or_texture(a.params, "conductor.eta", copper_eta(), a.textures, ColorUse::Unbounded,
                           Range::Positive);
    k = color_or_texture(a.params, "conductor.k", copper_k(), a.textures, ColorUse::Unbounded,
                         Range::NonNegative);
}

Material make_coated_conductor(const MaterialArgs& a) {
    float ax, ay, base_ax, base_ay;
    read_alpha(a.params, a.textures, "interface.", 0, ax, ay);
    read_alpha(a.params, a.textures, "conductor.", 0, base_ax, base_ay);
    float eta = dielectric_eta(a.params, "interface.eta", a.textures, a.warnings);
    accept_layer_parameters(a.params, a.textures, a.warnings);
    float3 cond_eta, cond_k;
    read_coated_conductor_base(a, cond_eta, cond_k);
    return coated_conductor_material(eta, ax, ay, base_ax, base_ay, cond_eta, cond_k);
}

Material make_thin_dielectric(const MaterialArgs& a) {
    return thin_dielectric_material(dielectric_eta(a.params, "eta", a.textures, a.warnings));
}

// The reflectance may be a varying texture (living-room of the public pbrt-v4 collection), the
// transmittance a constant one: the kernel's texture slot for reflectance (texture.h) is the
// only one this material has. A texture is evaluated and clamped per hit, so it cannot take
// "scale" here: a scale other than 1 with it is refused (Texture "scale" folds it in instead).
Material make_diffuse_transmission(const MaterialArgs& a) {
    const float3 quarter = make_float3(0.25f, 0.25f, 0.25f);
    uint tex = 0;
    float3 r = color_or_texture(a.params, "reflectance", quarter, a.textures, ColorUse::Reflectance,
                                Range::NonNegative, &tex);
    float3 t = color_or_texture(a.params, "transmittance", quarter, a.textures,
                                ColorUse::Reflectance, Range::NonNegative);
    float scale = a.params.get_float("scale", 1, Range::NonNegative);
    if (tex != 0 && scale != 1)
        a.params.fail(*a.params.find("scale"),
                      "is not supported with a textured reflectance; scale the texture instead "
                      "(Texture \"...\" \"spectrum\" \"scale\")");
    float_or_texture(a.params, "sigma", 0, a.textures, Range::NonNegative); // pbrt-v4 ignores it
    a.params.get_bool("remaproughness", true);                              // likewise
    auto unit = [](float3 c) {
        return make_float3(std::fmin(c.x, 1.0f), std::fmin(c.y, 1.0f), std::fmin(c.z, 1.0f));
    };
    r = unit(r * scale);
    t = unit(t * scale);
    if (tex == 0 && (r.x + t.x > 1 || r.y + t.y > 1 || r.z + t.z > 1))
        a.warnings.push_back(a.type_loc.str() + ": warning: reflectance + transmittance of " +
                             a.params.context() +
                             " exceeds 1: the surface scatters more than it "
                             "receives (pbrt-v4 renders it the same way)");
    Material m = diffuse_transmission_material(r, t);
    m.tex_reflectance = tex;
    return m;
}

// pbrt-v4 "mix": two named materials (defined before the mix) and the probability of the second.
Material make_mix(const MaterialArgs& a) {
    const Param* names = a.params.find("materials");
    if (!names)
        throw SceneError(a.type_loc, "mix material (" + a.params.context() +
                                         ") needs the parameter \"string materials\" naming two "
                                         "materials");
    a.params.expect_type(*names, {ParamType::String});
    if (names->strings.size() != 2)
        a.params.fail(*names,
                      fmt::format("must name two materials (got {})", names->strings.size()));
    uint ids[2];
    for (int i = 0; i < 2; ++i) {
        auto it = a.scene.named_materials.find(names->strings[i]);
        if (it == a.scene.named_materials.end())
            a.params.fail(*names, "names the material \"" + names->strings[i] +
                                      "\", which is not defined (define it with MakeNamedMaterial "
                                      "before the mix)");
        ids[i] = uint(it->second);
    }
    float amount = float_or_texture(a.params, "amount", 0.5f, a.textures, Range::Any);
    // pbrt-v4: <= 0 the first, >= 1 the second.
    return mix_material(ids[0], ids[1], std::fmin(std::fmax(amount, 0.0f), 1.0f));
}

// The pbrt type names (pbrt-v3 aliases included) and their readers.
struct MaterialReader {
    const char* type;
    Material (*make)(const MaterialArgs&);
};
const MaterialReader kReaders[] = {
    {"mix", make_mix},
    {"diffuse", make_diffuse},
    {"matte", make_diffuse},
    {"conductor", make_conductor},
    {"metal", make_conductor},
    {"dielectric", make_dielectric},
    {"glass", make_dielectric},
    {"mirror", make_mirror},
    {"interface", make_interface},
    {"none", make_interface},
    {"coateddiffuse", make_coated_diffuse},
    {"plastic", make_plastic},
    {"substrate", make_substrate},
    {"coatedconductor", make_coated_conductor},
    {"thindielectric", make_thin_dielectric},
    {"diffusetransmission", make_diffuse_transmission},
};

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

Material make_material(const std::string& type, const SourceLoc& type_loc, const ParamList& params,
                       const TextureTable& textures, const SceneDesc& scene,
                       const LoadOptions& options, std::vector<std::string>& warnings) {
    for (const MaterialReader& reader : kReaders) {
        if (type != reader.type) continue;
        if (!options.lenient)
            return reader.make(MaterialArgs{type, type_loc, params, textures, scene, warnings});
        // --lenient: a supported type with a parameter mltedit cannot render (conductor
        // "reflectance", a textured transmittance, a mix naming an unknown material) is an
        // unsupported material too, downgraded the same way, with the reader's own reason.
        try {
            return reader.make(MaterialArgs{type, type_loc, params, textures, scene, warnings});
        } catch (const SceneError& e) {
            params.mark_all_used();
            warnings.push_back(type_loc.str() + ": warning: " + params.context() +
                               " cannot be rendered as written (" + e.what() +
                               "); substituted a grey diffuse (reflectance 0.5) (--lenient)");
            return diffuse_material(kGrey);
        }
    }
    std::string message = "material type \"" + type + "\" (" + params.context() +
                          ") is not supported; supported: " + kSupportedMaterials;
    if (!options.lenient) throw SceneError(type_loc, message);
    params.mark_all_used();
    warnings.push_back(type_loc.str() + ": warning: " + message +
                       "; substituted a grey diffuse (reflectance 0.5)");
    return diffuse_material(kGrey);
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
