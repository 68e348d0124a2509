// geometry.cpp: flattening SceneDesc shapes and building their BVH.
#include "host/upload/geometry.h"

#include "host/upload/bvh.h"
#include "host/upload/bvh8.h"
#include "host/upload/tri_packs.h"

#include <cmath>

namespace mltedit {

namespace {

bool finite3(float3 v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

Primitive make_primitive(uint32_t kind, uint32_t v0, uint32_t v1, uint32_t v2, int material,
                         uint32_t flags) {
    Primitive p{};
    p.kind = kind;
    p.v0 = v0;
    p.v1 = v1;
    p.v2 = v2;
    p.material = static_cast<uint32_t>(material);
    p.light = -1;
    p.flags = flags;
    return p;
}

// A triangle's shading normals are its face's own: each within 1e-6 of parallel to the face
// normal (either sign), as a flat mesh written with normals has them. Path tracing's lanes then
// shade it with the face normal (MLT_PRIM_FLAT_NORMALS).
bool normals_are_the_face(const std::vector<Vertex>& v, const uint32_t idx[3]) {
    const float* a = v[idx[0]].p;
    const float* b = v[idx[1]].p;
    const float* c = v[idx[2]].p;
    const double e1[3] = {(double)b[0] - a[0], (double)b[1] - a[1], (double)b[2] - a[2]};
    const double e2[3] = {(double)c[0] - a[0], (double)c[1] - a[1], (double)c[2] - a[2]};
    const double ng[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                          e1[0] * e2[1] - e1[1] * e2[0]};
    const double lg = std::sqrt(ng[0] * ng[0] + ng[1] * ng[1] + ng[2] * ng[2]);
    for (int k = 0; k < 3; ++k) {
        const float* n = v[idx[k]].n;
        const double ln =
            std::sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
        const double cosine = (ng[0] * n[0] + ng[1] * n[1] + ng[2] * n[2]) / (lg * ln);
        if (!(std::fabs(cosine) > 1.0 - 1e-6)) return false;
    }
    return true;
}

void check_material(int material, const SourceLoc& loc) {
    if (material < 0) throw SceneError(loc, "shape has no material");
}

void add_mesh(const TriangleMeshDesc& mesh, SceneGeometry& geo, std::vector<Aabb>& bounds) {
    check_material(mesh.material, mesh.loc);
    const uint32_t base = static_cast<uint32_t>(geo.vertices.size());
    const bool has_normals = !mesh.n.empty();
    for (size_t i = 0; i < mesh.p.size(); ++i) {
        if (!finite3(mesh.p[i])) throw SceneError(mesh.loc, "non-finite vertex position");
        Vertex v{};
        v.p[0] = mesh.p[i].x;
        v.p[1] = mesh.p[i].y;
        v.p[2] = mesh.p[i].z;
        if (has_normals) {
            v.n[0] = mesh.n[i].x;
            v.n[1] = mesh.n[i].y;
            v.n[2] = mesh.n[i].z;
        }
        if (!mesh.uv.empty()) {
            v.uv[0] = mesh.uv[i].x;
            v.uv[1] = mesh.uv[i].y;
        }
        geo.vertices.push_back(v);
    }
    const uint32_t flags = (has_normals ? MLT_PRIM_HAS_NORMALS : 0u) |
                           (mesh.flip_normals ? MLT_PRIM_FLIP_NORMAL : 0u) |
                           (mesh.uv.empty() ? 0u : MLT_PRIM_HAS_UV);
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const uint32_t idx[3] = {base + mesh.indices[t], base + mesh.indices[t + 1],
                                 base + mesh.indices[t + 2]};
        const uint32_t flat =
            has_normals && normals_are_the_face(geo.vertices, idx) ? MLT_PRIM_FLAT_NORMALS : 0u;
        geo.prims.push_back(
            make_primitive(MLT_PRIM_TRIANGLE, idx[0], idx[1], idx[2], mesh.material, flags | flat));
        geo.prim_area_light.push_back(mesh.area_light);
        Aabb box;
        for (uint32_t v : idx)
            box.extend(geo.vertices[v].p);
        bounds.push_back(box);
    }
}

void add_sphere(const SphereDesc& sphere, SceneGeometry& geo, std::vector<Aabb>& bounds) {
    check_material(sphere.material, sphere.loc);
    if (!finite3(sphere.center) || !std::isfinite(sphere.radius) || !(sphere.radius > 0.0f))
        throw SceneError(sphere.loc, "sphere needs a finite centre and a positive radius");
    const uint32_t index = static_cast<uint32_t>(geo.spheres.size());
    Sphere s{};
    s.center[0] = sphere.center.x;
    s.center[1] = sphere.center.y;
    s.center[2] = sphere.center.z;
    s.radius = sphere.radius;
    geo.spheres.push_back(s);
    const uint32_t flags = sphere.flip_normals ? MLT_PRIM_FLIP_NORMAL : 0u;
    geo.prims.push_back(make_primitive(MLT_PRIM_SPHERE, index, 0, 0, sphere.material, flags));
    geo.prim_area_light.push_back(sphere.area_light);
    // Rounded outwards, so the box contains every point the intersector can report.
    Aabb box;
    for (int k = 0; k < 3; ++k) {
        box.lo[k] = std::nextafter(s.center[k] - s.radius, -MLT_INF);
        box.hi[k] = std::nextafter(s.center[k] + s.radius, MLT_INF);
    }
    bounds.push_back(box);
}

} // namespace

SceneGeometry build_geometry(const SceneDesc& scene) {
    SceneGeometry geo;
    std::vector<Aabb> bounds;
    for (const TriangleMeshDesc& mesh : scene.meshes)
        add_mesh(mesh, geo, bounds);
    for (const SphereDesc& sphere : scene.spheres)
        add_sphere(sphere, geo, bounds);

    Bvh bvh = build_bvh(bounds);
    geo.nodes = collapse_bvh8(bvh.nodes);
    std::vector<Primitive> prims(geo.prims.size());
    std::vector<int> area_light(geo.prims.size());
    for (size_t i = 0; i < bvh.order.size(); ++i) {
        prims[i] = geo.prims[bvh.order[i]];
        area_light[i] = geo.prim_area_light[bvh.order[i]];
    }
    geo.prims = std::move(prims);
    geo.prim_area_light = std::move(area_light);
    geo.packs = pack_leaves(geo.nodes, geo.prims, geo.vertices);
    if (!geo.prims.empty()) {
        const BvhNode& root = bvh.nodes[0];
        geo.bounds_min = make_float3(root.bmin[0], root.bmin[1], root.bmin[2]);
        geo.bounds_max = make_float3(root.bmax[0], root.bmax[1], root.bmax[2]);
    }
    return geo;
}

} // namespace mltedit
