#include "host/upload/scene_hash.h"

#include "host/util/hash.h"

namespace mltedit {

namespace {
// The first `n` elements of v (all of them by default).
template <class T> void add_vector(Fnv1a64& h, const std::vector<T>& v, size_t n = size_t(-1)) {
    uint64_t count = n < v.size() ? n : v.size();
    h.add(&count, sizeof count);
    if (count) h.add(v.data(), count * sizeof(T));
}
} // namespace

uint64_t scene_hash(const HostScene& host) {
    Fnv1a64 h;
    SceneInfo info = host.info;
    info.num_scenes = 1; // the fingerprint describes the source scene alone
    info.num_nodes = 0;  // and not how its BVH is laid out (issue 12 made it 4-wide)
    h.add(&info, sizeof info);
    add_vector(h, host.geometry.vertices);
    add_vector(h, host.geometry.prims);
    add_vector(h, host.geometry.spheres);
    add_vector(h, host.lights);
    add_vector(h, host.envmap);
    add_vector(h, host.materials_s);
    // S's textures: the prefix of the merged tables that S's materials reach (texture_table.h).
    add_vector(h, host.textures.nodes, host.textures.source_nodes);
    add_vector(h, host.textures.images, host.textures.source_images);
    add_vector(h, host.textures.texels, host.textures.source_texels);
    return h.value();
}

} // namespace mltedit
