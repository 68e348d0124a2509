// edit.cpp: apply_edit and edited_material_names (see edit.h).
//
// An edit file is applied by the ordinary pbrt parser, run on a copy of S from inside the world
// block with redefinitions allowed: MakeNamedMaterial then replaces a material at its index and
// Texture adds to (or replaces in) S's texture table. What the parser would accept but an edit
// file must not hold is refused beforehand by check_edit_file (edit_scan.h).
#include "meshio/edit.h"

#include "kernels/shared/bsdf/texture.h"
#include "meshio/edit_scan.h"
#include "meshio/parser.h"
#include "meshio/scene_match.h"

#include <cstring>
#include <stdexcept>

namespace mltedit {

namespace {

SceneDesc apply_edit_file(const SceneDesc& source, const std::string& edit_path,
                          const std::string& text, const LoadOptions& options) {
    std::vector<std::string> warnings = check_edit_file(text, edit_path, source);
    SceneDesc target = source;
    target.warnings = std::move(warnings);
    SceneParser parser(target, options);
    parser.enter_world();
    parser.allow_redefinitions(true);
    parser.parse_file(edit_path);
    parser.finish();
    return target;
}

SceneDesc apply_second_scene(const SceneDesc& source, const std::string& scene_path,
                             const LoadOptions& options) {
    SceneDesc loaded = load_scene(scene_path, options);
    refuse_geometry_maps_in_scene(scene_path);
    return match_scene(source, loaded);
}

// Node i of S's texture table and node j of T's define the same texture (children and images
// compared by content: T's table may number its nodes differently).
bool same_texture(const TextureTable& s, uint i, const TextureTable& t, uint j) {
    TexNode a = s.nodes.at(i), b = t.nodes.at(j);
    if (a.type != b.type) return false;
    for (uint c = 0; c < texture_children(a.type); ++c)
        if (!same_texture(s, a.child[c], t, b.child[c])) return false;
    if (a.type == MLT_TEX_IMAGE) {
        const TextureImage& x = *s.images.at(a.image);
        const TextureImage& y = *t.images.at(b.image);
        if (x.width != y.width || x.height != y.height || x.rgb != y.rgb) return false;
    }
    for (TexNode* n : {&a, &b}) {
        n->image = 0;
        n->child[0] = n->child[1] = n->child[2] = 0;
    }
    return std::memcmp(&a, &b, sizeof a) == 0; // nodes are zeroed first (textures.cpp)
}

bool same_material(const SceneDesc& s, Material a, const SceneDesc& t, Material b) {
    uint* fa[3] = {&a.tex_reflectance, &a.tex_alpha_x, &a.tex_alpha_y};
    uint* fb[3] = {&b.tex_reflectance, &b.tex_alpha_x, &b.tex_alpha_y};
    for (int k = 0; k < 3; ++k) {
        if ((*fa[k] == 0) != (*fb[k] == 0)) return false;
        if (*fa[k] && !same_texture(s.textures, *fa[k] - 1, t.textures, *fb[k] - 1)) return false;
        *fa[k] = *fb[k] = 0;
    }
    // Material is zeroed before it is filled (materials.h), so bytes compare definitions.
    return std::memcmp(&a, &b, sizeof(Material)) == 0;
}

} // namespace

SceneDesc apply_edit(const SceneDesc& source, const std::string& edit_path,
                     const LoadOptions& options) {
    const std::string text = read_text(edit_path, "edit file");
    if (is_complete_scene(text, edit_path)) return apply_second_scene(source, edit_path, options);
    return apply_edit_file(source, edit_path, text, options);
}

std::vector<std::string> edited_material_names(const SceneDesc& s, const SceneDesc& t) {
    if (s.materials.size() != t.materials.size())
        throw std::invalid_argument("edited_material_names: S has " +
                                    std::to_string(s.materials.size()) + " materials, T has " +
                                    std::to_string(t.materials.size()) +
                                    " (T must come from apply_edit on S)");
    std::vector<std::string> names;
    for (size_t i = 0; i < s.materials.size(); ++i) {
        if (same_material(s, s.materials[i], t, t.materials[i])) continue;
        const std::string& name = s.material_names[i];
        names.push_back(name.empty() ? "#" + std::to_string(i) : name);
    }
    return names;
}

} // namespace mltedit
