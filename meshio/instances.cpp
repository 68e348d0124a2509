// instances.cpp: pbrt-v4 object instancing (ObjectBegin/End, ObjectInstance), flattened into
// world-space copies of the object's shapes when the world ends.
#include "meshio/parser.h"

#include "meshio/host_memory.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace mltedit {

// pbrt-v4: ObjectBegin "name" is an AttributeBegin that also opens the definition of `name`.
void SceneParser::object_begin(const Token& word, Lexer& lexer) {
    require_world(word);
    Token name = expect_string(lexer, word, "an object name");
    if (!open_object_.empty()) {
        const SourceLoc& at = objects_.at(open_object_).loc;
        throw SceneError(word.loc, fmt::format("ObjectBegin inside the definition of object \"{}\" "
                                               "(opened at line {}, column {}): object "
                                               "definitions cannot be nested",
                                               open_object_, at.line, at.column));
    }
    auto found = objects_.find(name.text);
    if (found != objects_.end())
        throw SceneError(name.loc, fmt::format("object \"{}\" is defined twice (first at {})",
                                               name.text, found->second.loc.str()));
    block_begin(word, BlockKind::Object);
    objects_[name.text].loc = word.loc;
    open_object_ = name.text;
}

void SceneParser::object_instance(const Token& word, Lexer& lexer) {
    require_world(word);
    Token name = expect_string(lexer, word, "an object name");
    if (!open_object_.empty())
        throw SceneError(word.loc, "ObjectInstance inside the definition of object \"" +
                                       open_object_ + "\" (pbrt-v4 does not allow it)");
    instances_.push_back(InstanceUse{name.text, word.loc, name.loc, state_.ctm});
}

// Counted before any copy is made: the copies are what exhausts memory. Triangles are indexed by
// 32-bit integers on the device, and each costs kHostBytesPerTriangle on the host until upload.
void SceneParser::check_instanced_size() const {
    unsigned long long triangles = 0;
    for (const TriangleMeshDesc& mesh : scene_.meshes)
        triangles += mesh.indices.size() / 3;
    const unsigned long long memory = physical_memory_bytes();
    const unsigned long long by_memory = memory ? memory / kHostBytesPerTriangle : ~0ull;
    const unsigned long long limit = std::min<unsigned long long>((1ull << 31) - 1, by_memory);
    for (const InstanceUse& use : instances_) {
        auto found = objects_.find(use.name);
        if (found == objects_.end()) continue; // reported by flatten_instances
        for (const TriangleMeshDesc& mesh : found->second.meshes)
            triangles += mesh.indices.size() / 3;
        if (triangles <= limit) continue;
        throw SceneError(
            use.loc,
            limit == by_memory
                ? fmt::format("the scene reaches {} triangles at this ObjectInstance, which needs "
                              "about {} of memory to build ({} bytes a triangle); this machine "
                              "has {}",
                              triangles, format_gib(triangles * kHostBytesPerTriangle),
                              kHostBytesPerTriangle, format_gib(memory))
                : fmt::format("the scene reaches {} triangles at this ObjectInstance; mltedit "
                              "renders at most {}",
                              triangles, limit));
    }
}

void SceneParser::flatten_instances() {
    check_instanced_size();
    for (const InstanceUse& use : instances_) {
        auto found = objects_.find(use.name);
        if (found == objects_.end()) {
            std::string known;
            for (const auto& [name, def] : objects_)
                known += (known.empty() ? "" : ", ") + ("\"" + name + "\"");
            throw SceneError(use.name_loc,
                             "ObjectInstance names the unknown object \"" + use.name +
                                 "\" (defined objects: " + (known.empty() ? "none" : known) + ")");
        }
        const ObjectDef& def = found->second;
        const Mat4& m = use.ctm;
        Mat4 inv;
        if (!inverse(m, inv))
            throw SceneError(use.loc,
                             "the transform at ObjectInstance is singular (a zero scale?)");
        const bool swaps = det3x3(m) < 0;
        for (const TriangleMeshDesc& src : def.meshes) {
            TriangleMeshDesc mesh = src;
            for (float3& p : mesh.p)
                p = to_float3(apply_point(m, to_vec3d(p)));
            for (float3& n : mesh.n) {
                Vec3d w = apply_normal(inv, to_vec3d(n));
                double len = std::sqrt(w.x * w.x + w.y * w.y + w.z * w.z);
                n = to_float3(Vec3d{w.x / len, w.y / len, w.z / len});
            }
            // pbrt-v4 transforms an instance's normals as normals (M^-T n). A triangle's
            // normal is a cross product of transformed edges, which a reflection negates: the
            // flag compensates.
            mesh.flip_normals = src.flip_normals != swaps;
            scene_.meshes.push_back(std::move(mesh));
        }
        if (!def.spheres.empty()) {
            double s = 0;
            if (!is_similarity(m, &s))
                throw SceneError(use.loc,
                                 "object \"" + use.name + "\" holds a sphere (" +
                                     def.spheres[0].loc.str() +
                                     "), and its ObjectInstance has a non-uniform scale, shear "
                                     "or projection (spheres need a similarity)");
            for (const SphereDesc& src : def.spheres) {
                SphereDesc sphere = src;
                sphere.center = to_float3(apply_point(m, to_vec3d(src.center)));
                sphere.radius = float(src.radius * s);
                // The instance transform carries the normal (M^-T n): a sphere's outward
                // normal stays outward under a reflection, so its flag is kept.
                sphere.flip_normals = src.flip_normals;
                scene_.spheres.push_back(sphere);
            }
        }
    }
    instances_.clear();
    objects_.clear();
}

} // namespace mltedit
