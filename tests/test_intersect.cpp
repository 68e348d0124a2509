// test_intersect.cpp: the ray-primitive tests and surface queries of kernels/shared/.
//
// Watertightness (no ray escapes a closed mesh through an edge or vertex), self-intersection
// avoidance with offset_ray_origin, rays from inside spheres, and the hit point and normals that
// surface_at reports.
#include "host/upload/geometry.h"
#include "host/upload/scene_setup.h"
#include "kernels/shared/core/sampling.h"
#include "kernels/shared/core/vecmath.h"
#include "kernels/shared/geometry/bvh_traverse.h"

#include <catch2/catch.hpp>

#include <random>

using namespace mltedit;

namespace {

struct Rng {
    std::mt19937 gen;
    explicit Rng(uint32_t seed) : gen(seed) {}
    float uniform(float lo = 0.0f, float hi = 1.0f) {
        return std::uniform_real_distribution<float>(lo, hi)(gen);
    }
    float3 direction() {
        std::normal_distribution<float> normal;
        return normalize(make_float3(normal(gen), normal(gen), normal(gen)));
    }
};

int intersect(const SceneGeometry& g, Ray ray, Hit* hit) {
    return scene_intersect(g.nodes.data(), g.packs.data(), g.prims.data(), g.spheres.data(), ray,
                           hit);
}

SurfacePoint surface(const SceneGeometry& g, Ray ray, Hit hit) {
    return surface_at(g.prims.data(), g.vertices.data(), g.spheres.data(), ray, hit);
}

// A closed, consistently wound, indexed UV sphere of `rings` x `segments` quads, with its poles.
TriangleMeshDesc closed_sphere_mesh(float3 center, float radius, int rings, int segments) {
    TriangleMeshDesc mesh;
    mesh.material = 0;
    mesh.p.push_back(center + make_float3(0, 0, radius));
    for (int r = 1; r < rings; ++r) {
        float theta = MLT_PI * r / rings;
        for (int s = 0; s < segments; ++s) {
            float phi = 2.0f * MLT_PI * s / segments;
            mesh.p.push_back(center + make_float3(std::sin(theta) * std::cos(phi),
                                                  std::sin(theta) * std::sin(phi),
                                                  std::cos(theta)) *
                                          radius);
        }
    }
    mesh.p.push_back(center - make_float3(0, 0, radius));
    const uint32_t south = static_cast<uint32_t>(mesh.p.size() - 1);
    auto ring_vertex = [&](int r, int s) {
        return uint32_t(1 + (r - 1) * segments + s % segments);
    };
    for (int s = 0; s < segments; ++s) {
        mesh.indices.insert(mesh.indices.end(), {0u, ring_vertex(1, s), ring_vertex(1, s + 1)});
        mesh.indices.insert(mesh.indices.end(),
                            {south, ring_vertex(rings - 1, s + 1), ring_vertex(rings - 1, s)});
    }
    for (int r = 1; r + 1 < rings; ++r)
        for (int s = 0; s < segments; ++s) {
            uint32_t a = ring_vertex(r, s), b = ring_vertex(r, s + 1);
            uint32_t c = ring_vertex(r + 1, s), d = ring_vertex(r + 1, s + 1);
            mesh.indices.insert(mesh.indices.end(), {a, c, d, a, d, b});
        }
    return mesh;
}

// The cube [-2, 2]^3, each face an n x n grid of quads split into two triangles. All coordinates
// are dyadic, so rays can be aimed exactly at vertices and edges.
TriangleMeshDesc grid_cube_mesh(int n) {
    TriangleMeshDesc mesh;
    mesh.material = 0;
    for (int axis = 0; axis < 3; ++axis)
        for (float side : {-2.0f, 2.0f}) {
            uint32_t base = static_cast<uint32_t>(mesh.p.size());
            for (int i = 0; i <= n; ++i)
                for (int j = 0; j <= n; ++j) {
                    float c[3];
                    c[axis] = side;
                    c[(axis + 1) % 3] = -2.0f + 4.0f * i / n;
                    c[(axis + 2) % 3] = -2.0f + 4.0f * j / n;
                    mesh.p.push_back(make_float3(c[0], c[1], c[2]));
                }
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) {
                    uint32_t a = base + i * (n + 1) + j, b = a + 1, c = a + (n + 1), d = c + 1;
                    mesh.indices.insert(mesh.indices.end(), {a, c, d, a, d, b});
                }
        }
    return mesh;
}

// The larger root of |o + t d - c| = r, in double precision (unit d, origin inside).
double far_root(Ray ray, const Sphere& s) {
    double f[3] = {double(ray.o.x) - s.center[0], double(ray.o.y) - s.center[1],
                   double(ray.o.z) - s.center[2]};
    double d[3] = {ray.d.x, ray.d.y, ray.d.z};
    double a = 0, b = 0, c = -double(s.radius) * s.radius;
    for (int k = 0; k < 3; ++k) {
        a += d[k] * d[k];
        b += f[k] * d[k];
        c += f[k] * f[k];
    }
    return (-b + std::sqrt(b * b - a * c)) / a;
}

} // namespace

TEST_CASE("intersect: rays from inside a closed mesh always hit it", "[intersect]") {
    // Rays aimed exactly at vertices and edge midpoints are the ones that slip through the cracks
    // of a non-watertight test.
    Rng rng(11);
    for (float3 center : {make_float3(0, 0, 0), make_float3(1000, -2000, 500)}) {
        SceneDesc scene;
        scene.meshes.push_back(closed_sphere_mesh(center, 3.0f, 12, 17));
        SceneGeometry g = build_geometry(scene);
        const TriangleMeshDesc& mesh = scene.meshes[0];
        int escaped = 0;
        for (int i = 0; i < 20000; ++i) {
            Ray ray;
            ray.o = center + rng.direction() * rng.uniform(0.0f, 1.5f);
            size_t t = static_cast<size_t>(rng.uniform(0.0f, 0.999f) * (mesh.indices.size() / 3));
            float3 a = mesh.p[mesh.indices[3 * t]], b = mesh.p[mesh.indices[3 * t + 1]];
            float3 target = i % 3 == 0 ? a : i % 3 == 1 ? (a + b) * 0.5f : a + rng.direction();
            ray.d = target - ray.o;
            ray.tmax = MLT_INF;
            Hit hit;
            if (!intersect(g, ray, &hit)) ++escaped;
        }
        CHECK(escaped == 0);
    }
}

TEST_CASE("intersect: rays exactly through mesh vertices and edges do not escape", "[intersect]") {
    // Axis-aligned and diagonal rays through dyadic points make the edge functions exactly zero,
    // the case a watertight test must decide consistently between neighbouring triangles.
    SceneDesc scene;
    scene.meshes.push_back(grid_cube_mesh(8));
    SceneGeometry g = build_geometry(scene);
    const float3 dirs[] = {make_float3(0, 0, 1),  make_float3(1, 1, 1), make_float3(-1, 1, 1),
                           make_float3(1, -1, 2), make_float3(0, 1, 1), make_float3(1, 0, 4)};
    int escaped = 0, rays = 0;
    for (int axis = 0; axis < 3; ++axis)
        for (float side : {-2.0f, 2.0f})
            for (int i = 0; i <= 32; ++i) // every vertex, edge midpoint and quad centre of a face
                for (int j = 0; j <= 32; ++j)
                    for (float3 d : dirs) {
                        float c[3], dd[3] = {d.x, d.y, d.z}, dir[3];
                        c[axis] = side;
                        c[(axis + 1) % 3] = -2.0f + i * 0.125f;
                        c[(axis + 2) % 3] = -2.0f + j * 0.125f;
                        // Rotate d so its main lane points out of this face.
                        for (int k = 0; k < 3; ++k)
                            dir[(axis + 1 + k) % 3] = dd[k];
                        dir[axis] *= side > 0 ? 1.0f : -1.0f;
                        Ray ray;
                        ray.d = make_float3(dir[0], dir[1], dir[2]);
                        ray.o = make_float3(c[0], c[1], c[2]) - ray.d * 0.25f;
                        ray.tmax = MLT_INF;
                        // Strictly inside (a ray in a face's plane is no test of the faces).
                        float3 a = fabs(ray.o);
                        if (!(a.x < 2.0f && a.y < 2.0f && a.z < 2.0f)) continue;
                        Hit hit;
                        ++rays;
                        if (!intersect(g, ray, &hit)) ++escaped;
                    }
    CHECK(rays > 20000);
    CHECK(escaped == 0);
}

TEST_CASE("intersect: triangle barycentrics reproduce the hit point", "[intersect]") {
    Rng rng(12);
    for (int i = 0; i < 1000; ++i) {
        SceneDesc scene;
        TriangleMeshDesc mesh;
        mesh.material = 0;
        // Well-shaped triangles seen at most 70 degrees off the normal: the barycentrics of a
        // sliver, or seen edge-on, are ill-conditioned whatever the intersector.
        float3 n, dir;
        do {
            mesh.p.clear();
            for (int k = 0; k < 3; ++k)
                mesh.p.push_back(rng.direction() * rng.uniform(0.5f, 2.0f));
            float3 e1 = mesh.p[1] - mesh.p[0], e2 = mesh.p[2] - mesh.p[0];
            float3 e3 = mesh.p[2] - mesh.p[1];
            float longest = std::fmax(dot(e1, e1), std::fmax(dot(e2, e2), dot(e3, e3)));
            n = cross(e1, e2);
            dir = rng.direction();
            if (length(n) > 0.2f * longest && std::fabs(dot(normalize(n), dir)) > 0.34f) break;
        } while (true);
        mesh.indices = {0, 1, 2};
        scene.meshes.push_back(mesh);
        SceneGeometry g = build_geometry(scene);
        float b1 = rng.uniform(0.05f, 0.45f), b2 = rng.uniform(0.05f, 0.45f);
        float3 target = mesh.p[0] * (1 - b1 - b2) + mesh.p[1] * b1 + mesh.p[2] * b2;
        Ray ray{target - dir * 5.0f, {}, MLT_INF};
        ray.d = target - ray.o;
        Hit hit;
        REQUIRE(intersect(g, ray, &hit));
        CHECK(hit.t == Approx(1.0f).epsilon(1e-4));
        CHECK(hit.b1 == Approx(b1).margin(1e-4));
        CHECK(hit.b2 == Approx(b2).margin(1e-4));
        SurfacePoint sp = surface(g, ray, hit);
        CHECK(length(sp.p - target) < 1e-4f);
    }
}

TEST_CASE("intersect: rays leaving a surface do not hit it again", "[intersect]") {
    Rng rng(13);
    int self_hits = 0, sphere_errors = 0;
    for (int i = 0; i < 4000; ++i) {
        // Scenes near the origin and far from it, small and large.
        float far = i % 4 == 0 ? 0.0f : i % 4 == 1 ? 100.0f : i % 4 == 2 ? 3000.0f : 20000.0f;
        float3 center = rng.direction() * far;
        float size = rng.uniform(0.1f, 10.0f) * (far > 1000.0f ? 10.0f : 1.0f);
        SceneDesc scene;
        bool is_sphere = i % 2 == 1;
        if (is_sphere) {
            SphereDesc s;
            s.center = center;
            s.radius = size;
            s.material = 0;
            scene.spheres.push_back(s);
        } else {
            TriangleMeshDesc mesh;
            mesh.material = 0;
            for (int k = 0; k < 3; ++k)
                mesh.p.push_back(center + rng.direction() * size);
            mesh.indices = {0, 1, 2};
            scene.meshes.push_back(mesh);
        }
        SceneGeometry g = build_geometry(scene);
        // A first hit from outside, as a path would have it.
        float3 target = is_sphere ? center + rng.direction() * (0.5f * size) : center;
        if (!is_sphere) {
            const float* v0 = g.vertices[0].p;
            const float* v1 = g.vertices[1].p;
            const float* v2 = g.vertices[2].p;
            float b1 = rng.uniform(0.0f, 0.5f), b2 = rng.uniform(0.0f, 0.5f);
            for (int k = 0; k < 3; ++k)
                (&target.x)[k] = v0[k] * (1 - b1 - b2) + v1[k] * b1 + v2[k] * b2;
        }
        Ray primary{target + rng.direction() * (3.0f * size), {}, MLT_INF};
        primary.d = normalize(target - primary.o);
        Hit hit;
        if (!intersect(g, primary, &hit)) continue; // grazed past a sliver: nothing to test
        SurfacePoint sp = surface(g, primary, hit);
        for (int j = 0; j < 16; ++j) {
            Ray ray{{}, rng.direction(), MLT_INF};
            float cos_theta = dot(ray.d, sp.ng);
            if (std::fabs(cos_theta) < 1e-3f) continue;
            ray.o = offset_ray_origin(sp.p, sp.ng, ray.d);
            Hit next;
            int found = intersect(g, ray, &next);
            if (!is_sphere) {
                self_hits += found;
            } else if (cos_theta > 0.0f) {
                self_hits += found; // leaving a convex body outwards
            } else {
                // Inwards, the ray must reach the far side, where a double-precision solve puts
                // it; the float solve is good to some ulps of the coordinates' magnitude.
                double t_far = far_root(ray, g.spheres[0]);
                double tol = 1e-5 * size + 2e-6 * (far + size) / std::fabs(cos_theta);
                if (!found || std::fabs(next.t - t_far) > tol) ++sphere_errors;
            }
        }
    }
    CHECK(self_hits == 0);
    CHECK(sphere_errors == 0);
}

TEST_CASE("intersect: spheres are hit from inside", "[intersect]") {
    Rng rng(14);
    SceneDesc scene;
    SphereDesc s;
    s.center = make_float3(3, -2, 7);
    s.radius = 2.5f;
    s.material = 0;
    scene.spheres.push_back(s);
    SceneGeometry g = build_geometry(scene);
    for (int i = 0; i < 2000; ++i) {
        Ray ray{s.center + rng.direction() * rng.uniform(0.0f, 2.4f), rng.direction(), MLT_INF};
        Hit hit;
        REQUIRE(intersect(g, ray, &hit));
        SurfacePoint sp = surface(g, ray, hit);
        CHECK(length(sp.p - s.center) == Approx(s.radius).epsilon(1e-5));
        CHECK(length(ray.o + ray.d * hit.t - s.center) == Approx(s.radius).epsilon(1e-4));
        CHECK(dot(sp.ng, ray.d) > 0.0f); // outward normal, seen from inside
        // A segment ending before the surface is not occluded.
        ray.tmax = hit.t * 0.99f;
        CHECK(
            !scene_occluded(g.nodes.data(), g.packs.data(), g.prims.data(), g.spheres.data(), ray));
    }
}

TEST_CASE("intersect: normal orientation follows pbrt-v4", "[intersect]") {
    // Triangle in z = 0 wound counter-clockwise seen from +z: cross(p1 - p0, p2 - p0) = +z.
    auto geometry = [](bool flip, bool normals, float3 n) {
        SceneDesc scene;
        TriangleMeshDesc mesh;
        mesh.material = 0;
        mesh.p = {make_float3(0, 0, 0), make_float3(1, 0, 0), make_float3(0, 1, 0)};
        mesh.indices = {0, 1, 2};
        mesh.flip_normals = flip;
        if (normals) mesh.n.assign(3, n);
        scene.meshes.push_back(mesh);
        SphereDesc s;
        s.center = make_float3(5, 0, 0);
        s.material = 0;
        s.flip_normals = flip;
        scene.spheres.push_back(s);
        return build_geometry(scene);
    };
    Ray down{make_float3(0.2f, 0.2f, 1), make_float3(0, 0, -1), MLT_INF};
    Ray at_sphere{make_float3(5, 0, 3), make_float3(0, 0, -1), MLT_INF};
    struct Case {
        bool flip, normals;
        float3 n;
        float expect_ng_z, expect_ns_z;
    };
    const Case cases[] = {
        {false, false, {}, 1, 1},
        {true, false, {}, -1, -1},
        {true, true, make_float3(0, 0, 1), 1, 1}, // shading normals decide the side
        {false, true, make_float3(0, 0, -1), -1, -1},
    };
    for (const Case& c : cases) {
        SceneGeometry g = geometry(c.flip, c.normals, c.n);
        Hit hit;
        REQUIRE(intersect(g, down, &hit));
        SurfacePoint sp = surface(g, down, hit);
        CHECK(sp.ng.z == Approx(c.expect_ng_z));
        CHECK(sp.ns.z == Approx(c.expect_ns_z));
        CHECK(sp.p.z == Approx(0.0f).margin(1e-6));
        REQUIRE(intersect(g, at_sphere, &hit));
        sp = surface(g, at_sphere, hit);
        CHECK(hit.t == Approx(2.0f));
        CHECK(sp.ng.z == Approx(c.flip ? -1.0f : 1.0f));
    }
}

TEST_CASE("intersect: a triangle light's stored point and normal are the ones surface_at reports",
          "[intersect][lights]") {
    // Next-event estimation reads a triangle light's p0, edges and oriented normal from its Light
    // (types.h, MLT_AREA_TRIANGLE) instead of surface_at_triangle. Emission sidedness must agree
    // between sampling the light and hitting it, so the stored normal must be the hit's normal
    // at every point; where shading normals straddle the triangle it cannot be, and the light is
    // oriented per point instead.
    struct Case {
        const char* name;
        bool flip, normals;
        float3 n[3];
        uint expect_shape;
    };
    const float3 up = make_float3(0, 0, 1), down = make_float3(0, 0, -1);
    const Case cases[] = {
        {"no shading normals", false, false, {}, MLT_AREA_TRIANGLE},
        {"ReverseOrientation", true, false, {}, MLT_AREA_TRIANGLE},
        {"shading normals below", false, true, {down, down, normalize(make_float3(1, 0, -1))},
         MLT_AREA_TRIANGLE},
        {"shading normals above, flipped", true, true, {up, up, up}, MLT_AREA_TRIANGLE},
        {"shading normals on both sides", false, true, {up, down, up},
         MLT_AREA_TRIANGLE_PER_POINT},
        {"a shading normal in the plane", false, true, {up, make_float3(1, 0, 0), up},
         MLT_AREA_TRIANGLE_PER_POINT},
    };
    for (const Case& c : cases) {
        INFO(c.name);
        SceneDesc scene;
        TriangleMeshDesc mesh;
        mesh.material = 0;
        mesh.p = {make_float3(0.5f, -1, 2), make_float3(3, 0.25f, 2), make_float3(1, 2, 2)};
        mesh.indices = {0, 1, 2};
        mesh.flip_normals = c.flip;
        if (c.normals) mesh.n.assign(c.n, c.n + 3);
        mesh.area_light = 0;
        scene.meshes.push_back(mesh);
        scene.area_lights.push_back(AreaLightDesc{});
        HostScene host = prepare_scene(scene, nullptr, SceneOverrides{});
        REQUIRE(host.lights.size() == 1);
        const Light& light = host.lights[0];
        CHECK(light.shape == c.expect_shape);
        if (light.shape != MLT_AREA_TRIANGLE) continue;
        const SceneGeometry& g = host.geometry;
        Rng rng(11);
        for (int i = 0; i < 200; ++i) {
            const float2 b = sample_uniform_triangle(make_float2(rng.uniform(), rng.uniform()));
            Hit hit;
            hit.t = 0.0f;
            hit.prim = light.prim;
            hit.b1 = b.x;
            hit.b2 = b.y;
            const SurfacePoint sp = surface_at_triangle(&g.prims[light.prim], g.vertices.data(), hit);
            const float3 p = load_float3_private(light.pos_dir) +
                             load_float3_private(light.edge1) * b.x +
                             load_float3_private(light.edge2) * b.y;
            CHECK(length(p - sp.p) < 1e-6f);
            CHECK(dot(load_float3_private(light.axis), sp.ng) > 1.0f - 1e-6f);
        }
    }
}
