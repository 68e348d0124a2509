// textures.cpp: the Texture directive, pbrt-v4's texture classes as TexNode trees (texture.h).
//
// Supported classes, parameters and defaults (pbrt-v4 names; "spectrum" and "float" textures):
//   constant      value = 1
//   imagemap      string filename (required; texture_image.h lists the formats), string
//                 encoding = "sRGB" for 8- and 16-bit files ("linear", "gamma <g>"; ignored for
//                 EXR and HDR), string wrap = "repeat" ("clamp", "black"), float scale = 1, bool
//                 invert = false, string filter = "bilinear" (others: a warning, bilinear is
//                 used), float maxanisotropy (accepted); float textures use the channel mean
//   checkerboard  integer dimension = 2 (3 is refused), texture/value tex1 = 1, tex2 = 0
//   scale         texture/value tex = 1, float texture/value scale = 1
//   mix           texture/value tex1 = 0, tex2 = 1, float texture/value amount = 0.5
//   imagemap and checkerboard: string mapping = "uv" (the only one), float uscale = 1,
//   vscale = 1, udelta = 0, vdelta = 0.
// A texture built only from constants (a scale or mix of values) folds into a constant, so that
// every material parameter accepts it; other textures are accepted by the parameters that
// materials.h names as textured.
#include "kernels/shared/bsdf/texture.h"
#include "meshio/color_param.h"
#include "meshio/parser.h"
#include "meshio/texture_image.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace mltedit {

namespace {

const char* kSupportedTextures = "constant, imagemap, checkerboard, scale, mix";

TexNode constant_node(float3 v) {
    TexNode n;
    std::memset(&n, 0, sizeof n);
    n.type = MLT_TEX_CONSTANT;
    n.value[0] = v.x, n.value[1] = v.y, n.value[2] = v.z;
    return n;
}

// Nesting depth of node i (1 for a leaf); trees are small and bounded by MLT_TEX_MAX_DEPTH.
uint node_depth(const std::vector<TexNode>& nodes, uint i) {
    uint d = 0;
    for (uint c = 0; c < texture_children(nodes[i].type); ++c)
        d = std::max(d, node_depth(nodes, nodes[i].child[c]));
    return d + 1;
}

std::string name_list(const std::map<std::string, uint>& names) {
    if (names.empty()) return "(none)";
    std::string out;
    for (const auto& [name, index] : names)
        out += (out.empty() ? "\"" : ", \"") + name + "\"";
    return out;
}

// The uv mapping parameters of imagemap and checkerboard.
void read_uv_mapping(const ParamList& params, TexNode& n) {
    if (const Param* m = params.find("mapping")) {
        std::string kind = params.get_string("mapping", "uv");
        if (kind != "uv")
            params.fail(*m, "\"" + kind + "\" is not supported (only the \"uv\" mapping)");
    }
    n.mapping[0] = params.get_float("uscale", 1);
    n.mapping[1] = params.get_float("vscale", 1);
    n.mapping[2] = params.get_float("udelta", 0);
    n.mapping[3] = params.get_float("vdelta", 0);
}

ImageEncoding read_encoding(const ParamList& params) {
    ImageEncoding e;
    const Param* p = params.find("encoding");
    if (!p) return e;
    std::string s = params.get_string("encoding", "sRGB");
    if (s == "sRGB") return e;
    if (s == "linear") {
        e.kind = ImageEncoding::Linear;
        return e;
    }
    float g = 0;
    char tail = 0;
    if (std::sscanf(s.c_str(), "gamma %f %c", &g, &tail) == 1 && g > 0) {
        e.kind = ImageEncoding::Gamma;
        e.gamma = g;
        return e;
    }
    params.fail(*p, "\"" + s +
                        "\" is not an encoding (expected \"sRGB\", \"linear\" or "
                        "\"gamma <value>\" with a positive value)");
}

uint read_wrap(const ParamList& params) {
    const Param* p = params.find("wrap");
    if (!p) return MLT_TEX_WRAP_REPEAT;
    std::string s = params.get_string("wrap", "repeat");
    if (s == "repeat") return MLT_TEX_WRAP_REPEAT;
    if (s == "clamp") return MLT_TEX_WRAP_CLAMP;
    if (s == "black") return MLT_TEX_WRAP_BLACK;
    params.fail(*p, "\"" + s + "\" is not supported (expected \"repeat\", \"clamp\" or \"black\")");
}

// A texture operand: a named texture of the given kind, or a value (a constant node), or `def`.
// Returns the node index.
uint texture_operand(const ParamList& params, const std::string& name, bool is_float, float3 def,
                     TextureTable& textures) {
    const Param* p = params.find(name);
    float3 v = def;
    if (p && p->type == ParamType::Texture) {
        params.expect_count(*p, 1);
        const auto& table = is_float ? textures.float_nodes : textures.spectrum_nodes;
        auto it = table.find(p->strings[0]);
        if (it == table.end())
            params.fail(*p, fmt::format("names the texture \"{}\", which is not a defined {} "
                                        "texture; the {} textures are: {}",
                                        p->strings[0], is_float ? "float" : "spectrum",
                                        is_float ? "float" : "spectrum", name_list(table)));
        return it->second;
    }
    if (p && is_float) {
        float f = params.get_float(name, def.x);
        v = make_float3(f, f, f);
    } else if (p) {
        v = get_color(params, name, def, ColorUse::Unbounded, Range::Any);
    }
    textures.nodes.push_back(constant_node(v));
    return uint(textures.nodes.size() - 1);
}

} // namespace

void SceneParser::texture_directive(const Token& word, Lexer& lexer, const std::string& base_dir) {
    require_world(word);
    Token name = expect_string(lexer, word, "a texture name");
    Token type = expect_string(lexer, word, "a texture type (\"spectrum\" or \"float\")");
    Token cls = expect_string(lexer, word, "a texture class");
    ParamList params = ParamList::parse(lexer);
    params.set_context("Texture \"" + name.text + "\"");
    bool is_float = type.text == "float";
    if (!is_float && type.text != "spectrum" && type.text != "color")
        throw SceneError(type.loc, "texture type \"" + type.text +
                                       "\" is not supported (expected \"spectrum\" or \"float\")");

    TexNode node = constant_node(make_float3(1, 1, 1));
    const float3 one = make_float3(1, 1, 1), zero = make_float3(0, 0, 0);
    if (cls.text == "constant") {
        if (is_float) {
            float v = params.get_float("value", 1);
            node = constant_node(make_float3(v, v, v));
        } else {
            node = constant_node(get_color(params, "value", one, ColorUse::Unbounded, Range::Any));
        }
    } else if (cls.text == "imagemap") {
        const Param* file = params.find("filename");
        if (!file)
            throw SceneError(cls.loc, "imagemap texture \"" + name.text +
                                          "\" needs the parameter \"string filename\"");
        std::filesystem::path path(params.get_string("filename", ""));
        if (!path.is_absolute() && !base_dir.empty()) path = std::filesystem::path(base_dir) / path;
        node.type = MLT_TEX_IMAGE;
        read_uv_mapping(params, node);
        node.wrap = read_wrap(params);
        node.value[0] = params.get_float("scale", 1);
        node.invert = params.get_bool("invert", false) ? 1u : 0u;
        params.get_float("maxanisotropy", 8);
        std::string filter = params.get_string("filter", "bilinear");
        if (filter != "bilinear")
            warn(params.find("filter")->loc, "texture filter \"" + filter + "\" of " +
                                                 params.context() +
                                                 " is not supported; bilinear is used");
        textures_.images.push_back(
            load_texture_image(path.string(), file->loc, read_encoding(params), is_float));
        node.image = uint(textures_.images.size() - 1);
    } else if (cls.text == "checkerboard") {
        int dim = params.get_int("dimension", 2);
        if (dim != 2)
            params.fail(*params.find("dimension"),
                        fmt::format("{} is not supported (only 2D checkerboards)", dim));
        node.type = MLT_TEX_CHECKER;
        read_uv_mapping(params, node);
        node.child[0] = texture_operand(params, "tex1", is_float, one, textures_);
        node.child[1] = texture_operand(params, "tex2", is_float, zero, textures_);
    } else if (cls.text == "scale") {
        node.type = MLT_TEX_SCALE;
        node.child[0] = texture_operand(params, "tex", is_float, one, textures_);
        node.child[1] = texture_operand(params, "scale", true, one, textures_);
    } else if (cls.text == "mix") {
        node.type = MLT_TEX_MIX;
        node.child[0] = texture_operand(params, "tex1", is_float, zero, textures_);
        node.child[1] = texture_operand(params, "tex2", is_float, one, textures_);
        node.child[2] =
            texture_operand(params, "amount", true, make_float3(0.5f, 0.5f, 0.5f), textures_);
    } else {
        std::string message = "texture class \"" + cls.text +
                              "\" is not supported (supported: " + kSupportedTextures + ")";
        if (!options_.lenient) throw SceneError(cls.loc, message);
        params.mark_all_used();
        warn(cls.loc, message + "; substituted the constant 0.5");
        node = constant_node(make_float3(0.5f, 0.5f, 0.5f));
    }

    // Fold a scale or mix of constants into a constant (the checkerboard varies over the surface).
    const uint nc = texture_children(node.type);
    bool all_constant = node.type == MLT_TEX_SCALE || node.type == MLT_TEX_MIX;
    for (uint c = 0; c < nc; ++c)
        all_constant = all_constant && textures_.nodes[node.child[c]].type == MLT_TEX_CONSTANT;
    if (all_constant) {
        float3 values[3];
        for (uint c = 0; c < nc; ++c) {
            const float* v = textures_.nodes[node.child[c]].value;
            values[c] = make_float3(v[0], v[1], v[2]);
        }
        TextureView none{nullptr, nullptr, nullptr};
        node = constant_node(texture_node_value(&none, &node, values, make_float2(0, 0)));
    }

    std::string key = (is_float ? "float:" : "spectrum:") + name.text;
    auto was = textures_.locs.find(key);
    if (was != textures_.locs.end() && !allow_redefinitions_)
        throw SceneError(name.loc, "texture \"" + name.text + "\" is defined twice (first at " +
                                       was->second.str() + ")");
    textures_.nodes.push_back(node);
    const uint index = uint(textures_.nodes.size() - 1);
    if (node_depth(textures_.nodes, index) > MLT_TEX_MAX_DEPTH)
        throw SceneError(cls.loc, fmt::format("texture \"{}\" nests textures {} deep; at most {} "
                                              "levels are supported",
                                              name.text, node_depth(textures_.nodes, index),
                                              MLT_TEX_MAX_DEPTH));
    textures_.locs[key] = word.loc;
    const float3 value = make_float3(node.value[0], node.value[1], node.value[2]);
    if (is_float) {
        textures_.float_nodes[name.text] = index;
        if (node.type == MLT_TEX_CONSTANT)
            textures_.floats[name.text] = value.x;
        else
            textures_.floats.erase(name.text);
    } else {
        textures_.spectrum_nodes[name.text] = index;
        if (node.type == MLT_TEX_CONSTANT)
            textures_.spectra[name.text] = value;
        else
            textures_.spectra.erase(name.text);
    }
    report_unused(params);
}

} // namespace mltedit
