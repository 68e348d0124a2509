#include "host/upload/scene_hash.h"

#include "host/util/hash.h"

#include <algorithm>

namespace mltedit {

namespace {
// The first `n` elements of v (all of them by default).
template <class T> void add_vector(Fnv1a64& h, const std::vector<T>& v, size_t n = size_t(-1)) {
    uint64_t count = n < v.size() ? n : v.size();
    h.add(&count, sizeof count);
    if (count) h.add(v.data(), count * sizeof(T));
}
// A light as the fingerprint sees it: the 80-byte layout Light had before issue 12 stored a
// triangle light's point, edges and normal in it (types.h, MLT_AREA_TRIANGLE). Those are copies of
// the geometry, already hashed with the vertices, so they are left out and the fingerprint of a
// scene, and with it every source image rendered before, stays the same.
struct FingerprintLight {
    uint32_t type, prim, twosided;
    float area, L[4], pos_dir[3], select_prob, axis[3], cos_inner, cos_outer;
    uint32_t envmap, pad[2];
};
static_assert(sizeof(FingerprintLight) == 80, "the fingerprint's light layout is fixed");

void add_lights(Fnv1a64& h, const std::vector<Light>& lights) {
    std::vector<FingerprintLight> v(lights.size());
    for (size_t i = 0; i < lights.size(); ++i) {
        const Light& l = lights[i];
        FingerprintLight& f = v[i];
        f = FingerprintLight{};
        f.type = l.type, f.prim = l.prim, f.twosided = l.twosided, f.area = l.area;
        f.select_prob = l.select_prob, f.cos_inner = l.cos_inner, f.cos_outer = l.cos_outer;
        f.envmap = l.envmap;
        std::copy(l.L, l.L + 4, f.L);
        if (l.type != MLT_LIGHT_AREA) {
            std::copy(l.pos_dir, l.pos_dir + 3, f.pos_dir);
            std::copy(l.axis, l.axis + 3, f.axis);
        }
    }
    add_vector(h, v);
}
} // namespace

uint64_t scene_hash(const HostScene& host) {
    Fnv1a64 h;
    SceneInfo info = host.info;
    info.num_scenes = 1; // the fingerprint describes the source scene alone
    info.num_nodes = 0;  // and not how its BVH is laid out (issue 12 made it 4-wide)
    h.add(&info, sizeof info);
    add_vector(h, host.geometry.vertices);
    // MLT_PRIM_FLAT_NORMALS and Material::lane_class are derived from the rest, for the path
    // tracer's lanes (host/upload/lane_support.h): left out, so that a scene's fingerprint, and
    // with it every source image rendered before them, stays the same.
    std::vector<Primitive> prims = host.geometry.prims;
    for (Primitive& p : prims)
        p.flags &= ~MLT_PRIM_FLAT_NORMALS;
    add_vector(h, prims);
    add_vector(h, host.geometry.spheres);
    add_lights(h, host.lights);
    add_vector(h, host.envmap);
    std::vector<Material> materials = host.materials_s;
    for (Material& m : materials)
        m.lane_class = 0u;
    add_vector(h, materials);
    // S's textures: the prefix of the merged tables that S's materials reach (texture_table.h).
    add_vector(h, host.textures.nodes, host.textures.source_nodes);
    add_vector(h, host.textures.images, host.textures.source_images);
    add_vector(h, host.textures.texels, host.textures.source_texels);
    return h.value();
}

} // namespace mltedit
