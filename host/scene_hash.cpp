#include "host/scene_hash.h"

#include "host/hash.h"

namespace mltedit {

namespace {
template <class T> void add_vector(Fnv1a64& h, const std::vector<T>& v) {
    uint64_t n = v.size();
    h.add(&n, sizeof n);
    if (!v.empty()) h.add(v.data(), v.size() * sizeof(T));
}
} // namespace

uint64_t scene_hash(const HostScene& host) {
    Fnv1a64 h;
    SceneInfo info = host.info;
    info.num_scenes = 1; // the fingerprint describes the source scene alone
    h.add(&info, sizeof info);
    add_vector(h, host.geometry.vertices);
    add_vector(h, host.geometry.prims);
    add_vector(h, host.geometry.spheres);
    add_vector(h, host.lights);
    add_vector(h, host.envmap);
    add_vector(h, host.materials_s);
    return h.value();
}

} // namespace mltedit
