// test_bvh.cpp: the BVH builder's invariants, and BVH queries checked against brute force.
//
// The brute-force reference loops over every primitive with the scalar intersection functions
// (intersect_primitive), whose arithmetic the traversal's packed test repeats lane by lane, so
// any difference is the BVH's or the packing's fault: a box that rejected a hit, a wrong order, a
// lost primitive, a lane that rounds otherwise.
#include "host/upload/bvh.h"
#include "host/upload/bvh8.h"
#include "host/upload/geometry.h"
#include "host/upload/scene_hash.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>

using namespace mltedit;

namespace {

struct Rng {
    std::mt19937 gen;
    explicit Rng(uint32_t seed) : gen(seed) {}
    float uniform(float lo = 0.0f, float hi = 1.0f) {
        return std::uniform_real_distribution<float>(lo, hi)(gen);
    }
    float3 in_box(float3 lo, float3 hi) {
        return make_float3(uniform(lo.x, hi.x), uniform(lo.y, hi.y), uniform(lo.z, hi.z));
    }
    // Uniform on the sphere, but one in six along an axis or in an axis plane (zero lanes).
    float3 direction() {
        std::normal_distribution<float> normal;
        float3 d = make_float3(normal(gen), normal(gen), normal(gen));
        int mode = static_cast<int>(uniform(0.0f, 6.0f));
        if (mode == 0) d.y = d.z = 0.0f;
        if (mode == 1) d.x = 0.0f;
        return normalize(d);
    }
};

int brute_closest(const SceneGeometry& g, Ray ray, Hit* hit) {
    PreparedRay r = prepare_ray(ray);
    float tmax = ray.tmax;
    int found = 0;
    for (uint32_t i = 0; i < g.prims.size(); ++i) {
        if (intersect_primitive(g.prims.data(), g.vertices.data(), g.spheres.data(), &r, i, tmax,
                                hit)) {
            tmax = hit->t;
            found = 1;
        }
    }
    return found;
}

// The t at which primitive `prim` alone reports a hit, or -1.
float prim_t(const SceneGeometry& g, Ray ray, uint32_t prim) {
    PreparedRay r = prepare_ray(ray);
    Hit h;
    return intersect_primitive(g.prims.data(), g.vertices.data(), g.spheres.data(), &r, prim,
                               ray.tmax, &h)
               ? h.t
               : -1.0f;
}

// Number of rays whose BVH closest hit or occlusion disagrees with brute force.
int count_mismatches(const SceneGeometry& g, const std::vector<Ray>& rays) {
    int mismatches = 0;
    for (const Ray& ray : rays) {
        Hit bvh_hit{}, ref_hit{};
        int bvh_found = scene_intersect(g.nodes.data(), g.packs.data(), g.prims.data(),
                                        g.spheres.data(), ray, &bvh_hit);
        int ref_found = brute_closest(g, ray, &ref_hit);
        int occluded =
            scene_occluded(g.nodes.data(), g.packs.data(), g.prims.data(), g.spheres.data(), ray);
        bool ok = bvh_found == ref_found && occluded == ref_found;
        // Two primitives can tie at exactly the same t; then either is a correct answer.
        // The packed test must give each triangle's own bits: t and, for the same primitive,
        // the barycentrics too.
        if (ok && ref_found)
            ok =
                bvh_hit.t == ref_hit.t &&
                (bvh_hit.prim == ref_hit.prim ? bvh_hit.b1 == ref_hit.b1 && bvh_hit.b2 == ref_hit.b2
                                              : prim_t(g, ray, bvh_hit.prim) == ref_hit.t);
        if (!ok && ++mismatches <= 3)
            WARN("mismatch: o=(" << ray.o.x << "," << ray.o.y << "," << ray.o.z << ") d=("
                                 << ray.d.x << "," << ray.d.y << "," << ray.d.z
                                 << ") bvh=" << bvh_found << " t=" << bvh_hit.t
                                 << " ref=" << ref_found << " t=" << ref_hit.t);
    }
    return mismatches;
}

// Rays from random points of the (slightly enlarged) scene box: half unbounded, half shadow-ray
// segments between two random points.
std::vector<Ray> random_rays(const SceneGeometry& g, int count, Rng& rng) {
    float3 pad = (g.bounds_max - g.bounds_min) * 0.1f;
    float3 lo = g.bounds_min - pad, hi = g.bounds_max + pad;
    std::vector<Ray> rays;
    for (int i = 0; i < count; ++i) {
        Ray ray;
        ray.o = rng.in_box(lo, hi);
        if (i % 2 == 0) {
            ray.d = rng.direction();
            ray.tmax = MLT_INF;
        } else {
            ray.d = rng.in_box(lo, hi) - ray.o;
            ray.tmax = 1.0f;
        }
        rays.push_back(ray);
    }
    return rays;
}

// Every primitive in exactly one leaf, every node reached once, children inside their parent,
// leaves of at most 4, depth within the traversal stack. Counts failures rather than asserting
// per node: a large scene would otherwise cost millions of assertions.
void check_invariants(const std::vector<BvhNode>& nodes, size_t num_prims) {
    REQUIRE(!nodes.empty());
    std::vector<int> prim_seen(num_prims, 0), node_seen(nodes.size(), 0);
    struct Item {
        uint32_t node;
        int depth;
    };
    std::vector<Item> stack{{0, 0}};
    node_seen[0] = 1;
    int max_depth = 0, bad_boxes = 0, bad_links = 0;
    while (!stack.empty()) {
        Item item = stack.back();
        stack.pop_back();
        const BvhNode& n = nodes[item.node];
        max_depth = std::max(max_depth, item.depth);
        for (int k = 0; k < 3; ++k)
            bad_boxes += !(n.bmin[k] <= n.bmax[k]);
        if (n.count > 0) {
            REQUIRE(n.count <= 4);
            REQUIRE(size_t(n.left_first) + n.count <= num_prims);
            for (uint32_t i = n.left_first; i < n.left_first + n.count; ++i)
                ++prim_seen[i];
            continue;
        }
        REQUIRE(n.left_first >= 1);
        REQUIRE(size_t(n.left_first) + 1 < nodes.size());
        for (uint32_t c = n.left_first; c <= n.left_first + 1; ++c) {
            bad_links += ++node_seen[c] != 1; // a tree: every node has one parent
            if (node_seen[c] != 1) continue;  // (and no cycles to loop on)
            for (int k = 0; k < 3; ++k)
                bad_boxes += !(nodes[c].bmin[k] >= n.bmin[k] && nodes[c].bmax[k] <= n.bmax[k]);
            stack.push_back({c, item.depth + 1});
        }
    }
    CHECK(bad_boxes == 0);
    CHECK(bad_links == 0);
    CHECK(max_depth <= MLT_BVH_MAX_DEPTH);
    CHECK(std::count(node_seen.begin(), node_seen.end(), 1) == long(nodes.size())); // all reached
    CHECK(std::count(prim_seen.begin(), prim_seen.end(), 1) == long(num_prims));    // each once
}

// The lanes of one packed leaf slot (types.h, Bvh8Node): each of its primitives once, in
// order, a triangle's vertices bit for bit, a sphere flagged with zero coordinates. Returns the
// number of faults.
int check_leaf_lanes(const SceneGeometry& g, uint32_t child, uint32_t count,
                     std::vector<int>& prim_seen) {
    int bad = 0;
    const uint32_t n = MLT_LEAF_COUNT(count), lane = MLT_LEAF_LANE(count);
    if (n > 4 ? lane != 0 : lane + n > 4) return 1;
    uint32_t first = 0;
    for (uint32_t i = 0; i < n; ++i) {
        const size_t pack = child + (lane + i) / 4;
        if (pack >= g.packs.size()) return bad + 1;
        const TriPack& pk = g.packs[pack];
        const uint32_t l = (lane + i) % 4;
        const uint32_t index = pk.prim[l] & ~MLT_PACK_SPHERE;
        if (i == 0) first = index;
        if (pk.prim[l] == MLT_PACK_UNUSED || index != first + i || index >= g.prims.size()) {
            ++bad;
            continue;
        }
        ++prim_seen[index];
        const Primitive& prim = g.prims[index];
        const bool sphere = (pk.prim[l] & MLT_PACK_SPHERE) != 0;
        bad += sphere != (prim.kind == MLT_PRIM_SPHERE);
        const uint32_t v[3] = {prim.v0, prim.v1, prim.v2};
        for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 3; ++k)
                bad += pk.p[c][k][l] != (sphere ? 0.0f : g.vertices[v[c]].p[k]);
    }
    return bad;
}

// The 8-wide tree (bvh8.h): every primitive in exactly one leaf slot, every node reached once,
// a child's slot boxes inside its parent's slot box, leaves of at most 4, depth within the
// traversal stack's bound, unused slots flagged and zero-filled. With `g`, the nodes are its
// packed ones (tri_packs.h): a leaf's primitives are its lanes of its packs, which must hold
// their triangles' vertices exactly.
void check_invariants8(const std::vector<Bvh8Node>& nodes, size_t num_prims,
                       const SceneGeometry* g = nullptr) {
    REQUIRE(!nodes.empty());
    std::vector<int> prim_seen(num_prims, 0), node_seen(nodes.size(), 0);
    struct Item {
        uint32_t node;
        int depth;
        float lo[3], hi[3]; // the parent slot's box (the root: everything)
    };
    std::vector<Item> stack{{0, 0, {-MLT_INF, -MLT_INF, -MLT_INF}, {MLT_INF, MLT_INF, MLT_INF}}};
    node_seen[0] = 1;
    int max_depth = 0, bad_boxes = 0, bad_links = 0, bad_empty = 0, bad_packs = 0;
    while (!stack.empty()) {
        Item item = stack.back();
        stack.pop_back();
        const Bvh8Node& n = nodes[item.node];
        max_depth = std::max(max_depth, item.depth);
        for (int i = 0; i < MLT_BVH_WIDTH; ++i) {
            if (n.count[i] == MLT_BVH8_EMPTY) {
                bad_empty += n.child[i] != 0 || n.lo_x[i] != 0 || n.hi_z[i] != 0;
                continue;
            }
            const float lo[3] = {n.lo_x[i], n.lo_y[i], n.lo_z[i]};
            const float hi[3] = {n.hi_x[i], n.hi_y[i], n.hi_z[i]};
            for (int k = 0; k < 3; ++k)
                bad_boxes += !(lo[k] <= hi[k] && lo[k] >= item.lo[k] && hi[k] <= item.hi[k]);
            if (n.count[i] > 0) {
                REQUIRE(MLT_LEAF_COUNT(n.count[i]) <= 4);
                if (!g) {
                    REQUIRE(size_t(n.child[i]) + n.count[i] <= num_prims);
                    for (uint32_t p = n.child[i]; p < n.child[i] + n.count[i]; ++p)
                        ++prim_seen[p];
                    continue;
                }
                bad_packs += check_leaf_lanes(*g, n.child[i], n.count[i], prim_seen);
                continue;
            }
            const uint32_t c = n.child[i];
            REQUIRE(c > item.node); // depth-first layout: children after their parent
            REQUIRE(size_t(c) < nodes.size());
            bad_links += ++node_seen[c] != 1;
            if (node_seen[c] != 1) continue;
            stack.push_back({c, item.depth + 1, {lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}});
        }
    }
    CHECK(bad_boxes == 0);
    CHECK(bad_links == 0);
    CHECK(bad_empty == 0);
    CHECK(bad_packs == 0);
    CHECK(max_depth < MLT_BVH8_MAX_DEPTH);
    CHECK(std::count(node_seen.begin(), node_seen.end(), 1) == long(nodes.size())); // all reached
    CHECK(std::count(prim_seen.begin(), prim_seen.end(), 1) == long(num_prims));    // each once
}

// Leaf slot boxes contain the primitives they hold (after reordering).
void check_leaf_bounds(const SceneGeometry& g) {
    int outside = 0;
    for (const Bvh8Node& n : g.nodes) {
        for (int slot = 0; slot < MLT_BVH_WIDTH; ++slot) {
            if (n.count[slot] == MLT_BVH8_EMPTY || n.count[slot] == 0) continue;
            const float lo[3] = {n.lo_x[slot], n.lo_y[slot], n.lo_z[slot]};
            const float hi[3] = {n.hi_x[slot], n.hi_y[slot], n.hi_z[slot]};
            const uint32_t first_lane = MLT_LEAF_LANE(n.count[slot]);
            for (uint32_t i = 0; i < MLT_LEAF_COUNT(n.count[slot]); ++i) {
                const uint32_t lane = first_lane + i;
                const TriPack& pk = g.packs[n.child[slot] + lane / 4];
                const Primitive& p = g.prims[pk.prim[lane % 4] & ~MLT_PACK_SPHERE];
                for (int k = 0; k < 3; ++k) {
                    if (p.kind == MLT_PRIM_TRIANGLE) {
                        for (uint32_t v : {p.v0, p.v1, p.v2})
                            outside +=
                                !(g.vertices[v].p[k] >= lo[k] && g.vertices[v].p[k] <= hi[k]);
                    } else {
                        const Sphere& s = g.spheres[p.v0];
                        outside +=
                            !(s.center[k] - s.radius >= lo[k] && s.center[k] + s.radius <= hi[k]);
                    }
                }
            }
        }
    }
    CHECK(outside == 0);
}

void add_triangle(TriangleMeshDesc& mesh, float3 a, float3 b, float3 c) {
    uint32_t base = static_cast<uint32_t>(mesh.p.size());
    mesh.p.insert(mesh.p.end(), {a, b, c});
    mesh.indices.insert(mesh.indices.end(), {base, base + 1, base + 2});
}

// Random small triangles, axis-aligned ones, long slivers, zero-area ones (collinear and with a
// repeated vertex), exact duplicates and fans of triangles sharing edges.
SceneDesc triangle_soup(int count, Rng& rng) {
    SceneDesc scene;
    TriangleMeshDesc mesh;
    mesh.material = 0;
    const float3 lo = make_float3(-10, -10, -10), hi = make_float3(10, 10, 10);
    for (int i = 0; i < count; ++i) {
        float3 a = rng.in_box(lo, hi);
        float s = rng.uniform(0.05f, 2.0f);
        float3 b = a + rng.direction() * s, c = a + rng.direction() * s;
        switch (i % 8) {
        case 1:
            b.x = c.x = a.x;
            break; // in a plane x = const
        case 2:
            b.y = c.y = a.y;
            b.z = a.z;
            break; // in a plane y = const, one edge along x
        case 3:
            c = a + (b - a) * 0.5f;
            break; // collinear: zero area
        case 4:
            c = b;
            break; // repeated vertex: zero area
        case 5:
            c = a + (b - a) * 20.0f + make_float3(0, 0.01f, 0);
            break; // sliver
        default:
            break;
        }
        add_triangle(mesh, a, b, c);
        if (i % 16 == 6) add_triangle(mesh, a, b, c);                      // duplicate
        if (i % 16 == 7) add_triangle(mesh, c, b, a + (b + c - a * 2.0f)); // shares edge b-c
    }
    scene.meshes.push_back(mesh);
    return scene;
}

SceneDesc random_spheres(int count, Rng& rng) {
    SceneDesc scene;
    for (int i = 0; i < count; ++i) {
        SphereDesc s;
        s.center = rng.in_box(make_float3(-10, -10, -10), make_float3(10, 10, 10));
        s.radius = i % 10 == 0 ? rng.uniform(2.0f, 5.0f) : rng.uniform(0.01f, 1.0f);
        s.material = 0;
        s.flip_normals = i % 3 == 0;
        scene.spheres.push_back(s);
    }
    return scene;
}

} // namespace

TEST_CASE("bvh: random triangle soup matches brute force", "[bvh]") {
    Rng rng(1);
    SceneGeometry g = build_geometry(triangle_soup(3000, rng));
    check_invariants8(g.nodes, g.prims.size(), &g);
    check_leaf_bounds(g);
    std::vector<Ray> rays = random_rays(g, 10000, rng);
    // Rays aimed at vertices and edge midpoints, where boxes and triangles touch.
    for (int i = 0; i < 2000; ++i) {
        const Primitive& p =
            g.prims[static_cast<size_t>(rng.uniform(0.0f, 1.0f) * 0.999f * g.prims.size())];
        const float* v0 = g.vertices[p.v0].p;
        const float* v1 = g.vertices[p.v1].p;
        float3 target = make_float3(v0[0], v0[1], v0[2]);
        if (i % 2) target = (target + make_float3(v1[0], v1[1], v1[2])) * 0.5f;
        Ray ray;
        ray.o = rng.in_box(make_float3(-15, -15, -15), make_float3(15, 15, 15));
        ray.d = target - ray.o;
        ray.tmax = MLT_INF;
        rays.push_back(ray);
    }
    CHECK(count_mismatches(g, rays) == 0);
}

TEST_CASE("bvh: random spheres match brute force", "[bvh]") {
    Rng rng(2);
    SceneGeometry g = build_geometry(random_spheres(400, rng));
    check_invariants8(g.nodes, g.prims.size(), &g);
    check_leaf_bounds(g);
    CHECK(count_mismatches(g, random_rays(g, 10000, rng)) == 0);
}

TEST_CASE("bvh: triangles and spheres together match brute force", "[bvh]") {
    Rng rng(3);
    SceneDesc scene = triangle_soup(1000, rng);
    scene.spheres = random_spheres(100, rng).spheres;
    SceneGeometry g = build_geometry(scene);
    check_invariants8(g.nodes, g.prims.size(), &g);
    CHECK(count_mismatches(g, random_rays(g, 10000, rng)) == 0);
}

TEST_CASE("bvh: degenerate inputs still give a valid tree", "[bvh]") {
    SECTION("identical boxes (coincident centroids)") {
        std::vector<Aabb> boxes(37);
        for (Aabb& b : boxes) {
            const float p[3] = {1, 2, 3}, q[3] = {2, 3, 3};
            b.extend(p);
            b.extend(q);
        }
        Bvh bvh = build_bvh(boxes);
        check_invariants(bvh.nodes, boxes.size());
        check_invariants8(collapse_bvh8(bvh.nodes), boxes.size());
    }
    SECTION("points (zero-volume boxes) on a line") {
        std::vector<Aabb> boxes(100);
        for (size_t i = 0; i < boxes.size(); ++i) {
            const float p[3] = {float(i % 7), 0, 0};
            boxes[i].extend(p);
        }
        Bvh bvh = build_bvh(boxes);
        check_invariants(bvh.nodes, boxes.size());
        check_invariants8(collapse_bvh8(bvh.nodes), boxes.size());
    }
    SECTION("exponentially spaced boxes stay within the depth bound") {
        // The SAH peels off one box per level here; the median fallback must cap the depth.
        std::vector<Aabb> boxes(300);
        for (size_t i = 0; i < boxes.size(); ++i) {
            const float p[3] = {std::pow(1.3f, float(i)), 0, 0};
            const float q[3] = {p[0] * 1.01f, 1, 1};
            boxes[i].extend(p);
            boxes[i].extend(q);
        }
        Bvh bvh = build_bvh(boxes);
        CHECK(bvh.depth <= MLT_BVH_MAX_DEPTH);
        check_invariants(bvh.nodes, boxes.size());
        check_invariants8(collapse_bvh8(bvh.nodes), boxes.size());
    }
    SECTION("one primitive: the root is a leaf") {
        std::vector<Aabb> boxes(1);
        const float p[3] = {0, 0, 0};
        boxes[0].extend(p);
        Bvh bvh = build_bvh(boxes);
        REQUIRE(bvh.nodes.size() == 1);
        CHECK(bvh.nodes[0].count == 1);
        std::vector<Bvh8Node> wide = collapse_bvh8(bvh.nodes); // the leaf is the root's one slot
        REQUIRE(wide.size() == 1);
        CHECK(wide[0].count[0] == 1);
        CHECK(wide[0].count[1] == MLT_BVH8_EMPTY);
        check_invariants8(wide, 1);
    }
    SECTION("non-finite bounds are refused") {
        std::vector<Aabb> boxes(2);
        const float p[3] = {0, 0, 0}, q[3] = {NAN, 0, 0};
        boxes[0].extend(p);
        boxes[1].extend(p);
        boxes[1].lo[0] = q[0];
        CHECK_THROWS_AS(build_bvh(boxes), std::invalid_argument);
    }
}

TEST_CASE("bvh: small and deep trees match brute force", "[bvh]") {
    Rng rng(6);
    SECTION("one to five triangles: the root is a leaf, or has leaves for slots") {
        for (int n = 1; n <= 5; ++n) {
            SceneGeometry g = build_geometry(triangle_soup(n, rng));
            check_invariants8(g.nodes, g.prims.size(), &g);
            CHECK(count_mismatches(g, random_rays(g, 2000, rng)) == 0);
        }
    }
    SECTION("exponentially spaced triangles: the deepest tree the builder makes") {
        // The SAH peels one triangle per level; the traversal stack must still suffice.
        SceneDesc scene;
        TriangleMeshDesc mesh;
        mesh.material = 0;
        for (int i = 0; i < 300; ++i) {
            float x = std::pow(1.15f, float(i)) * 1e-6f;
            add_triangle(mesh, make_float3(x, 0, 0), make_float3(x * 1.01f, 1, 0),
                         make_float3(x, 0, 1));
        }
        scene.meshes.push_back(mesh);
        SceneGeometry g = build_geometry(scene);
        check_invariants8(g.nodes, g.prims.size(), &g);
        std::vector<Ray> rays = random_rays(g, 4000, rng);
        for (int i = 0; i < 2000; ++i) { // along the row, through every triangle
            Ray ray;
            ray.o = make_float3(-1.0f, rng.uniform(0.0f, 0.5f), rng.uniform(0.0f, 0.5f));
            ray.d = make_float3(1.0f, rng.uniform(-1e-3f, 1e-3f), rng.uniform(-1e-3f, 1e-3f));
            ray.tmax = MLT_INF;
            rays.push_back(ray);
        }
        CHECK(count_mismatches(g, rays) == 0);
    }
}

TEST_CASE("bvh: the 8-wide collapse keeps its depth bound where greedy slots alone would not",
          "[bvh]") {
    // A spine of binary nodes 59 levels deep, each beside a complete subtree of 8 leaves whose
    // boxes are all the spine node's own, larger than the rest of the spine's (half its size):
    // the greedy rule fills a node from that subtree and leaves the next spine node a slot, one
    // spine level per 8-wide level, 59 levels against the stack's bound of MLT_BVH8_MAX_DEPTH.
    // Without the fixed rule's fallback collapse_bvh8 throws; with it the tree stays within the
    // bound and holds every leaf once.
    std::vector<BvhNode> bin(1);
    uint32_t prims = 0;
    auto box = [&](uint32_t n, float size) {
        for (int k = 0; k < 3; ++k)
            bin[n].bmin[k] = 0.0f, bin[n].bmax[k] = size;
    };
    auto children = [&](uint32_t n) {
        bin[n].count = 0;
        bin[n].left_first = (uint32_t)bin.size();
        bin.resize(bin.size() + 2);
        return bin[n].left_first;
    };
    uint32_t spine = 0;
    float size = 1e3f;
    for (int level = 0; level < 59; ++level) {
        box(spine, size);
        const uint32_t c = children(spine);
        std::vector<uint32_t> frontier{c}; // the big subtree, three levels, 8 leaves
        for (int depth = 0; depth < 3; ++depth) {
            std::vector<uint32_t> next;
            for (uint32_t n : frontier) {
                box(n, size);
                const uint32_t k = children(n);
                next.push_back(k);
                next.push_back(k + 1);
            }
            frontier = next;
        }
        for (uint32_t n : frontier) {
            box(n, size);
            bin[n].count = 1;
            bin[n].left_first = prims++;
        }
        spine = c + 1;
        size /= 2;
    }
    box(spine, size);
    bin[spine].count = 1;
    bin[spine].left_first = prims++;
    std::vector<Bvh8Node> nodes = collapse_bvh8(bin);
    check_invariants8(nodes, prims);
}

TEST_CASE("bvh: an empty scene never reports a hit", "[bvh]") {
    SceneGeometry g = build_geometry(SceneDesc{});
    REQUIRE(g.nodes.size() == 1);
    Ray ray{make_float3(0, 0, 0), make_float3(0, 0, 1), MLT_INF};
    Hit hit;
    CHECK(scene_intersect(g.nodes.data(), g.packs.data(), g.prims.data(), g.spheres.data(), ray,
                          &hit) == 0);
    CHECK(scene_occluded(g.nodes.data(), g.packs.data(), g.prims.data(), g.spheres.data(), ray) ==
          0);
}

TEST_CASE("bvh: the build is deterministic", "[bvh]") {
    Rng a(4), b(4);
    SceneGeometry ga = build_geometry(triangle_soup(2000, a));
    SceneGeometry gb = build_geometry(triangle_soup(2000, b));
    REQUIRE(ga.nodes.size() == gb.nodes.size());
    CHECK(std::memcmp(ga.nodes.data(), gb.nodes.data(), ga.nodes.size() * sizeof(Bvh8Node)) == 0);
    CHECK(std::memcmp(ga.prims.data(), gb.prims.data(), ga.prims.size() * sizeof(Primitive)) == 0);
    REQUIRE(ga.packs.size() == gb.packs.size());
    CHECK(std::memcmp(ga.packs.data(), gb.packs.data(), ga.packs.size() * sizeof(TriPack)) == 0);
}

TEST_CASE("bvh: primitives keep their material, flags and area light", "[bvh]") {
    SceneDesc scene;
    for (int m = 0; m < 3; ++m) {
        TriangleMeshDesc mesh;
        for (int i = 0; i < 5; ++i)
            add_triangle(mesh, make_float3(float(m), float(i), 0),
                         make_float3(m + 1.0f, float(i), 0), make_float3(float(m), i + 1.0f, 0.5f));
        mesh.material = m;
        mesh.area_light = m == 1 ? 7 : -1;
        mesh.flip_normals = m == 2;
        if (m == 0) mesh.n.assign(mesh.p.size(), make_float3(0, 0, 1));
        scene.meshes.push_back(mesh);
    }
    SphereDesc s;
    s.material = 5;
    s.area_light = 3;
    scene.spheres.push_back(s);
    SceneGeometry g = build_geometry(scene);
    REQUIRE(g.prims.size() == 16);
    REQUIRE(g.prim_area_light.size() == 16);
    for (size_t i = 0; i < g.prims.size(); ++i) {
        const Primitive& p = g.prims[i];
        CHECK(p.light == -1);
        if (p.kind == MLT_PRIM_SPHERE) {
            CHECK(p.material == 5);
            CHECK(g.prim_area_light[i] == 3);
            continue;
        }
        // The first vertex's x identifies the mesh the triangle came from.
        int m = static_cast<int>(g.vertices[p.v0].p[0]);
        CHECK(p.material == uint32_t(m));
        CHECK(g.prim_area_light[i] == (m == 1 ? 7 : -1));
        CHECK(p.flags == (m == 0 ? MLT_PRIM_HAS_NORMALS : m == 2 ? MLT_PRIM_FLIP_NORMAL : 0u));
    }
}

TEST_CASE("bvh: shared scenes match brute force", "[bvh][scenes]") {
    struct Case {
        std::string path;
        bool lenient;
    };
    const std::vector<Case> cases = {
        {std::string(MLTEDIT_SHARED_SCENES) + "/cornell-box/scene-v4.pbrt", false},
        {std::string(MLTEDIT_SHARED_SCENES) + "/veach-mis/scene-v4.pbrt", false},
        {std::string(MLTEDIT_SHARED_SCENES) + "/coffee/scene-v4.pbrt", true},
        {std::string(MLTEDIT_SOURCE_DIR) + "/scenes/cornell-box/scene.pbrt", false},
    };
    for (const Case& c : cases) {
        if (!std::filesystem::exists(c.path)) {
            WARN("skipped, not found: " << c.path);
            continue;
        }
        INFO(c.path);
        LoadOptions options;
        options.lenient = c.lenient;
        SceneGeometry g = build_geometry(load_scene(c.path, options));
        REQUIRE(!g.prims.empty());
        check_invariants8(g.nodes, g.prims.size(), &g);
        check_leaf_bounds(g);
        // Brute force costs rays x primitives: keep it near 1e8 primitive tests (the coffee
        // scene, ~240k triangles, gets some 400 rays; the small scenes 10^4).
        int rays = static_cast<int>(std::min<size_t>(10000, 100000000 / g.prims.size()));
        Rng rng(5);
        CHECK(count_mismatches(g, random_rays(g, rays, rng)) == 0);
    }
}

TEST_CASE("bvh: the scene hash does not depend on how the BVH is laid out", "[bvh]") {
    // Source images are checked by this fingerprint (rerender --source): a new tree layout
    // (issue 12 made it 4-wide, with fewer nodes) must not disown the renders of the same scene.
    Rng rng(7);
    SceneDesc scene = triangle_soup(50, rng);
    HostScene host = prepare_scene(scene, nullptr, SceneOverrides{});
    const uint64_t h = scene_hash(host);
    HostScene other_tree = host;
    other_tree.info.num_nodes += 5;
    other_tree.geometry.nodes.resize(other_tree.geometry.nodes.size() + 5);
    CHECK(scene_hash(other_tree) == h);
    HostScene moved = host; // what the scene is does count
    moved.geometry.vertices[0].p[0] += 1.0f;
    CHECK(scene_hash(moved) != h);
}

TEST_CASE("bvh: the scene hash leaves out what a triangle light copies from its triangle",
          "[bvh]") {
    // A triangle light stores its triangle's point, edges and normal (types.h, MLT_AREA_TRIANGLE)
    // for next-event estimation. They are copies of the vertices, which are hashed already, so
    // the fingerprint must not see them: source images rendered before they existed keep their
    // hash.
    Rng rng(9);
    SceneDesc scene = triangle_soup(20, rng);
    scene.meshes[0].area_light = 0;
    scene.area_lights.push_back(AreaLightDesc{});
    HostScene host = prepare_scene(scene, nullptr, SceneOverrides{});
    REQUIRE(!host.lights.empty());
    const uint64_t h = scene_hash(host);
    HostScene without = host;
    for (Light& l : without.lights) {
        REQUIRE(l.type == MLT_LIGHT_AREA);
        l.shape = 0;
        std::fill(l.pos_dir, l.pos_dir + 3, 0.0f);
        std::fill(l.axis, l.axis + 3, 0.0f);
        std::fill(l.edge1, l.edge1 + 3, 0.0f);
        std::fill(l.edge2, l.edge2 + 3, 0.0f);
    }
    CHECK(scene_hash(without) == h);
    HostScene brighter = host; // what the light is does count
    brighter.lights[0].L[1] *= 2.0f;
    CHECK(scene_hash(brighter) != h);
}

TEST_CASE("bvh: the scene hash leaves out what the path tracer's lanes derive", "[bvh]") {
    // MLT_PRIM_FLAT_NORMALS and Material::lane_class are functions of the rest of the scene
    // (host/upload/lane_support.h); the source images rendered before them keep their hash,
    // among them bench/refs' H of the Cornell box that the CI's quality guard reads.
    Rng rng(11);
    SceneDesc scene = triangle_soup(20, rng);
    HostScene host = prepare_scene(scene, nullptr, SceneOverrides{});
    const uint64_t h = scene_hash(host);
    HostScene derived = host;
    for (Primitive& p : derived.geometry.prims)
        p.flags ^= MLT_PRIM_FLAT_NORMALS;
    for (Material& m : derived.materials_s)
        m.lane_class ^= 3u;
    CHECK(scene_hash(derived) == h);
    HostScene flipped = host; // a flag that is the scene's own does count
    flipped.geometry.prims[0].flags ^= MLT_PRIM_FLIP_NORMAL;
    CHECK(scene_hash(flipped) != h);
}
