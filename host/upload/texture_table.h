// texture_table.h (host): the texture nodes, images and texels of S and T as the three buffers
// kernels/shared/bsdf/texture.h reads.
//
// S and T each carry their own TextureTable (an edit appends to a copy of S's; a second scene file
// has its own). Both are merged into one table by interning: equal nodes (children and images
// compared by content) get one index, so a material that an edit leaves alone refers to the same
// node in both scenes and still compares equal bytewise (the `edited` flags and the "same"
// shortcut of the path sampler rely on that). S's nodes come first, in an order that depends on S
// alone, so the scene hash can cover S's part without seeing T.
#pragma once

#include "meshio/scene_desc.h"

#include <cstddef>
#include <vector>

namespace mltedit {

struct TextureBuffers {
    std::vector<float> texels; // 4 floats per texel (rgb, 0)
    std::vector<TexImage> images;
    std::vector<TexNode> nodes;
    // How much of each array S's materials reach (the prefix that scene_hash covers).
    size_t source_texels = 0, source_images = 0, source_nodes = 0;
};

// Rewrites the tex_* fields of materials_s (textures of `source`) and materials_t (textures of
// `target`, or of `source` when null) to index the merged node table, and returns the table. Only
// nodes that some material reaches are kept.
TextureBuffers merge_textures(const SceneDesc& source, const SceneDesc* target,
                              std::vector<Material>& materials_s,
                              std::vector<Material>& materials_t);

} // namespace mltedit
