// texture_table.cpp (host): merging S's and T's textures (texture_table.h).
#include "host/upload/texture_table.h"

#include "kernels/shared/bsdf/texture.h"

#include <cstring>
#include <map>
#include <string>

namespace mltedit {

namespace {

class Merger {
  public:
    explicit Merger(TextureBuffers& out) : out_(out) {}

    // The merged index of node i of `table`; memo maps the table's indices already merged.
    uint node(const TextureTable& table, uint i, std::map<uint, uint>& memo) {
        auto done = memo.find(i);
        if (done != memo.end()) return done->second;
        TexNode n = table.nodes.at(i);
        for (uint c = 0; c < texture_children(n.type); ++c)
            n.child[c] = node(table, n.child[c], memo);
        if (n.type == MLT_TEX_IMAGE) n.image = image(*table.images.at(n.image));
        // Nodes are zeroed before they are filled (textures.cpp), so bytes compare definitions.
        std::string key(reinterpret_cast<const char*>(&n), sizeof n);
        auto it = nodes_.find(key);
        uint id = 0;
        if (it != nodes_.end()) {
            id = it->second;
        } else {
            id = uint(out_.nodes.size());
            out_.nodes.push_back(n);
            nodes_.emplace(key, id);
        }
        memo[i] = id;
        return id;
    }

    void material(const TextureTable& table, Material& m, std::map<uint, uint>& memo) {
        for (uint* tex : {&m.tex_reflectance, &m.tex_alpha_x, &m.tex_alpha_y})
            if (*tex != 0) *tex = node(table, *tex - 1, memo) + 1;
    }

  private:
    // Equal images (the same file read by S and by T) are stored once.
    uint image(const TextureImage& im) {
        for (size_t k = 0; k < images_.size(); ++k)
            if (images_[k]->width == im.width && images_[k]->height == im.height &&
                images_[k]->rgb == im.rgb)
                return uint(k);
        TexImage d{};
        d.offset = uint(out_.texels.size() / 4);
        d.width = uint(im.width);
        d.height = uint(im.height);
        for (size_t p = 0; p + 2 < im.rgb.size(); p += 3) {
            out_.texels.insert(out_.texels.end(), {im.rgb[p], im.rgb[p + 1], im.rgb[p + 2], 0.0f});
        }
        out_.images.push_back(d);
        images_.push_back(&im);
        return uint(images_.size() - 1);
    }

    TextureBuffers& out_;
    std::map<std::string, uint> nodes_;
    std::vector<const TextureImage*> images_;
};

} // namespace

TextureBuffers merge_textures(const SceneDesc& source, const SceneDesc* target,
                              std::vector<Material>& materials_s,
                              std::vector<Material>& materials_t) {
    TextureBuffers out;
    Merger merger(out);
    std::map<uint, uint> memo_s, memo_t;
    for (Material& m : materials_s)
        merger.material(source.textures, m, memo_s);
    out.source_texels = out.texels.size();
    out.source_images = out.images.size();
    out.source_nodes = out.nodes.size();
    const TextureTable& t = target ? target->textures : source.textures;
    for (Material& m : materials_t)
        merger.material(t, m, target ? memo_t : memo_s);
    return out;
}

} // namespace mltedit
