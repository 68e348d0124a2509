// test_parser_shapes.cpp: the tessellated pbrt shapes (disk, cylinder, bilinearmesh) and object
// instancing, through small inline scenes (split from test_parser.cpp, same conventions).
#include "tests/support/scene_text.h"

#include <cmath>
#include <cstring>

using namespace mltedit;
using mltedit_test::check_near;
using mltedit_test::has_warning;
using mltedit_test::load_text;
using mltedit_test::TempDir;
using mltedit_test::triangle;
using mltedit_test::world;

namespace {

size_t triangle_count(const TriangleMeshDesc& m) {
    return m.indices.size() / 3;
}

double triangle_area(const TriangleMeshDesc& m, size_t t) {
    float3 a = m.p[m.indices[3 * t]], b = m.p[m.indices[3 * t + 1]], c = m.p[m.indices[3 * t + 2]];
    float3 n = cross(b - a, c - a);
    return 0.5 * std::sqrt(double(n.x) * n.x + double(n.y) * n.y + double(n.z) * n.z);
}

double mesh_area(const TriangleMeshDesc& m) {
    double sum = 0;
    for (size_t t = 0; t < triangle_count(m); ++t)
        sum += triangle_area(m, t);
    return sum;
}

// The unnormalized geometric normal of triangle t, as the kernels compute it before the flip.
float3 triangle_normal(const TriangleMeshDesc& m, size_t t) {
    float3 a = m.p[m.indices[3 * t]], b = m.p[m.indices[3 * t + 1]], c = m.p[m.indices[3 * t + 2]];
    return cross(b - a, c - a);
}

} // namespace

TEST_CASE("disk: tessellated area, orientation, annulus, partial phimax", "[parser][shapes]") {
    // 256 segments per turn (shapes.cpp): the inscribed polygon's area is
    // (N / 2) r^2 sin(2 pi / N), which is pi r^2 (1 - (2 pi / N)^2 / 6 + ...).
    const double N = 256;
    const double polygon = N / 2 * std::sin(2 * M_PI / N); // per unit r^2
    SceneDesc s = load_text(world("Shape \"disk\" \"float radius\" 2 \"float height\" 0.5\n"
                                  "Shape \"disk\" \"float radius\" 3 \"float innerradius\" 1\n"
                                  "Shape \"disk\" \"float phimax\" 90\n"
                                  "Translate 0 0 1\nScale 1 -1 1\nShape \"disk\"\n"
                                  "ReverseOrientation\nShape \"disk\"\n"));
    REQUIRE(s.meshes.size() == 5);
    const TriangleMeshDesc& full = s.meshes[0];
    CHECK(triangle_count(full) == 256);
    CHECK(mesh_area(full) == Approx(polygon * 4).epsilon(1e-5));
    CHECK(std::fabs(mesh_area(full) - M_PI * 4) / (M_PI * 4) < 1.1e-4); // the known error
    for (const float3& p : full.p)
        CHECK(p.z == 0.5f);
    // pbrt-v4's disk faces +z: every triangle winds counter-clockwise seen from +z.
    for (size_t t = 0; t < triangle_count(full); ++t)
        CHECK(triangle_normal(full, t).z > 0);
    CHECK_FALSE(full.flip_normals);
    CHECK(full.n.empty());
    REQUIRE(full.uv.size() == full.p.size());

    const TriangleMeshDesc& ring = s.meshes[1];
    CHECK(triangle_count(ring) == 512);
    CHECK(mesh_area(ring) == Approx(polygon * (9 - 1)).epsilon(1e-5));
    for (size_t t = 0; t < triangle_count(ring); ++t)
        CHECK(triangle_normal(ring, t).z > 0);

    const TriangleMeshDesc& quarter = s.meshes[2];
    CHECK(triangle_count(quarter) == 64);
    CHECK(mesh_area(quarter) == Approx(64 / 2.0 * std::sin(M_PI / 2 / 64)).epsilon(1e-5));

    // Scale 1 -1 1 swaps handedness: pbrt-v4 flips a quadric's normal by ReverseOrientation xor
    // handedness in object space, then transforms it (n = (0, 0, -1) here, not +z). The
    // reflected triangles' cross product already points along -z, so no flag is needed; with
    // ReverseOrientation on top it flips back to +z.
    const TriangleMeshDesc& mirrored = s.meshes[3];
    CHECK(mirrored.p[0].z == 1);
    CHECK(triangle_normal(mirrored, 0).z < 0);
    CHECK_FALSE(mirrored.flip_normals);
    CHECK(s.meshes[4].flip_normals);
    CHECK(s.warnings.empty());
}

TEST_CASE("cylinder: lateral area, outward shading normals, orientation", "[parser][shapes]") {
    const double N = 256;
    SceneDesc s = load_text(world("Shape \"cylinder\" \"float radius\" 0.5 \"float zmin\" -1 "
                                  "\"float zmax\" 2\n"
                                  "Shape \"cylinder\" \"float phimax\" 180\n"
                                  "Scale -1 1 1\nShape \"cylinder\"\n"));
    REQUIRE(s.meshes.size() == 3);
    const TriangleMeshDesc& c = s.meshes[0];
    CHECK(triangle_count(c) == 512);
    // N chords of length 2 r sin(pi / N) times the height 3.
    CHECK(mesh_area(c) == Approx(N * 2 * 0.5 * std::sin(M_PI / N) * 3).epsilon(1e-5));
    CHECK(std::fabs(mesh_area(c) - 2 * M_PI * 0.5 * 3) / (2 * M_PI * 0.5 * 3) < 2.6e-5);
    REQUIRE(c.n.size() == c.p.size());
    for (size_t i = 0; i < c.p.size(); ++i) {
        // The exact normal at each vertex: radial, unit, outwards.
        float3 radial = make_float3(c.p[i].x, c.p[i].y, 0) / 0.5f;
        check_near(c.n[i], radial, 1e-5f);
        CHECK((c.p[i].z == -1 || c.p[i].z == 2));
    }
    // Triangles wind outwards: the geometric normal agrees with the shading normal.
    for (size_t t = 0; t < triangle_count(c); ++t) {
        float3 centroid =
            (c.p[c.indices[3 * t]] + c.p[c.indices[3 * t + 1]] + c.p[c.indices[3 * t + 2]]) / 3.0f;
        CHECK(dot(triangle_normal(c, t), make_float3(centroid.x, centroid.y, 0)) > 0);
    }
    CHECK(triangle_count(s.meshes[1]) == 256);
    CHECK(mesh_area(s.meshes[1]) == Approx(128 * 2 * std::sin(M_PI / N) * 2).epsilon(1e-5));
    // Under a reflection pbrt-v4's cylinder normal points inwards (see the disk case).
    const TriangleMeshDesc& m = s.meshes[2];
    for (size_t i = 0; i < m.p.size(); ++i)
        CHECK(dot(m.n[i], make_float3(m.p[i].x, m.p[i].y, 0)) < 0);
}

TEST_CASE("bilinearmesh: two triangles per patch, pbrt's vertex order", "[parser][shapes]") {
    SceneDesc s = load_text(world(
        "Shape \"bilinearmesh\" \"point3 P\" [ 0 0 0  2 0 0  0 3 0  2 3 0  4 0 0  4 3 0 ]\n"
        "  \"integer indices\" [ 0 1 2 3  1 4 3 5 ] \"normal N\" [ 0 0 1  0 0 1  0 0 1  0 0 1  0 "
        "0 1  0 0 1 ]\n"
        "  \"point2 uv\" [ 0 0  1 0  0 1  1 1  2 0  2 1 ]\n"
        "Shape \"bilinearmesh\" \"point3 P\" [ 0 0 0  1 0 0  0 0 1  1 0 1 ]\n"));
    REQUIRE(s.meshes.size() == 2);
    const TriangleMeshDesc& m = s.meshes[0];
    // p00 p10 p01 p11 -> (p00, p10, p11), (p00, p11, p01).
    CHECK(m.indices == std::vector<uint32_t>{0, 1, 3, 0, 3, 2, 1, 4, 5, 1, 5, 3});
    CHECK(mesh_area(m) == Approx(12));
    CHECK(m.n.size() == 6);
    CHECK(m.uv.size() == 6);
    for (size_t t = 0; t < triangle_count(m); ++t)
        CHECK(triangle_normal(m, t).z > 0); // cross(dp/du, dp/dv) = +z
    const TriangleMeshDesc& one = s.meshes[1];
    CHECK(one.indices == std::vector<uint32_t>{0, 1, 3, 0, 3, 2});
    CHECK(triangle_normal(one, 0).y < 0); // (1, 0, 0) x (0, 0, 1) = (0, -1, 0)
}

TEST_CASE("alpha is ignored with a warning naming its location", "[parser][shapes]") {
    SceneDesc s = load_text(world("Texture \"mask\" \"float\" \"constant\" \"float value\" 0.5\n"
                                  "Shape \"disk\" \"float alpha\" 0.5\n"
                                  "Shape \"sphere\" \"texture alpha\" \"mask\"\n"
                                  "Shape \"sphere\" \"float alpha\" 1\n"));
    CHECK(s.meshes.size() == 1);
    CHECK(s.spheres.size() == 2);
    CHECK(has_warning(s, "test.pbrt:3:14: warning: parameter \"float alpha\" of Shape \"disk\" "
                         "is ignored: mltedit has no alpha masks"));
    CHECK(has_warning(s, "test.pbrt:4:16: warning: parameter \"texture alpha\" of Shape "
                         "\"sphere\" is ignored"));
    CHECK(s.warnings.size() == 2); // alpha 1 is opaque: exactly what is rendered
}

TEST_CASE("object instancing: instance CTM times the CTM at the Shape", "[parser][instances]") {
    SceneDesc s = load_text(world(
        "ObjectInstance \"early\"\n" // pbrt-v4 resolves instances after parsing
        "MakeNamedMaterial \"red\" \"string type\" \"diffuse\" \"rgb reflectance\" [ 1 0 0 ]\n"
        "Translate 10 0 0\n"
        "ObjectBegin \"tri\"\n"
        "  NamedMaterial \"red\"\n"
        "  Scale 2 2 2\n" +
        triangle(make_float3(1, 0, 0), make_float3(0, 1, 0), make_float3(0, 0, 1)) +
        "  Shape \"sphere\" \"float radius\" 0.5\n"
        "ObjectEnd\n"
        "ObjectBegin \"early\"\n" +
        triangle(make_float3(0, 0, 0), make_float3(1, 0, 0), make_float3(0, 1, 0)) +
        "ObjectEnd\n"
        "Identity\n" + // ObjectEnd restored the Translate; Identity clears it
        triangle(make_float3(0, 0, 0), make_float3(1, 0, 0), make_float3(0, 1, 0)) +
        "Translate 0 5 0\nObjectInstance \"tri\"\n"
        "Identity\nRotate 90 0 0 1\nObjectInstance \"tri\"\n"
        "Identity\nScale -1 1 1\nObjectInstance \"tri\"\n"));
    // The plain triangle, then the instances in ObjectInstance order.
    REQUIRE(s.meshes.size() == 5);
    const int red = s.named_materials.at("red");
    check_near(s.meshes[0].p[1], make_float3(1, 0, 0));
    // "early" was defined under Translate 10 0 0 and instanced under the identity.
    check_near(s.meshes[1].p[1], make_float3(11, 0, 0));
    // "tri": Translate 10 0 0, Scale 2 at definition; Translate 0 5 0 at the instance:
    // (1, 0, 0) -> (2, 0, 0) -> (12, 0, 0) -> (12, 5, 0).
    check_near(s.meshes[2].p[0], make_float3(12, 5, 0));
    check_near(s.meshes[2].p[2], make_float3(10, 5, 2));
    CHECK(s.meshes[2].material == red);
    // Rotate 90 about z at the instance: (12, 0, 0) -> (0, 12, 0), (10, 2, 0) -> (-2, 10, 0).
    check_near(s.meshes[3].p[0], make_float3(0, 12, 0), 2e-5f);
    check_near(s.meshes[3].p[1], make_float3(-2, 10, 0), 2e-5f);
    CHECK_FALSE(s.meshes[3].flip_normals);
    // A mirroring instance flips the triangle's flag (its normal is M^-T n, as pbrt-v4).
    check_near(s.meshes[4].p[0], make_float3(-12, 0, 0));
    CHECK(s.meshes[4].flip_normals);
    // Spheres: the centre through both transforms, the radius through both scales.
    REQUIRE(s.spheres.size() == 3);
    check_near(s.spheres[0].center, make_float3(10, 5, 0));
    CHECK(s.spheres[0].radius == Approx(1.0f));
    check_near(s.spheres[1].center, make_float3(0, 10, 0), 2e-5f);
    check_near(s.spheres[2].center, make_float3(-10, 0, 0));
    CHECK_FALSE(s.spheres[2].flip_normals); // a sphere's outward normal survives a reflection
    CHECK(s.spheres[2].material == red);
    CHECK(s.warnings.empty());
}

TEST_CASE("object instancing: an unused object adds nothing; shapes keep their locations",
          "[parser][instances]") {
    SceneDesc s = load_text(world("ObjectBegin \"unused\"\nShape \"sphere\"\nObjectEnd\n"
                                  "ObjectBegin \"disk\"\nShape \"disk\"\nObjectEnd\n"
                                  "ObjectInstance \"disk\"\nObjectInstance \"disk\"\n"));
    CHECK(s.spheres.empty());
    REQUIRE(s.meshes.size() == 2);
    CHECK(s.meshes[0].loc.line == 6);
    CHECK(triangle_count(s.meshes[1]) == 256);
}

TEST_CASE("Integrator: any name is accepted with one note; maxdepth is read",
          "[parser][integrator]") {
    for (const char* name : {"bdpt", "volpath", "sppm", "mlt", "lightpath", "randomwalk",
                             "simplepath", "ambientocclusion", "aov"}) {
        INFO(name);
        SceneDesc s = load_text(std::string("Integrator \"") + name +
                                "\" \"integer maxdepth\" 9 \"bool regularize\" true\n" + world(""));
        CHECK(s.integrator == name);
        CHECK(s.max_depth == 9);
        REQUIRE(s.warnings.size() == 1);
        CHECK(s.warnings[0] == std::string("test.pbrt:1:12: warning: Integrator \"") + name +
                                   "\" is not implemented: mltedit's own path sampler is used "
                                   "(maxdepth 9 is honoured; its other parameters are ignored)");
    }
    SceneDesc ao =
        load_text("Integrator \"ambientocclusion\" \"float maxdistance\" 2\n" + world(""));
    CHECK(ao.max_depth == 5);
    REQUIRE(ao.warnings.size() == 1);
    CHECK(has_warning(ao, "(maxdepth 5, pbrt's default; its other parameters are ignored)"));
    SceneDesc plain = load_text("Integrator \"sppm\"\n" + world(""));
    CHECK(has_warning(plain, "Integrator \"sppm\" is not implemented: mltedit's own path "
                             "sampler is used (maxdepth 5, pbrt's default)"));
}

TEST_CASE("media: vacuum interfaces load; --lenient ignores media with warnings",
          "[parser][media]") {
    SceneDesc vacuum = load_text(world("MediumInterface \"\" \"\"\nMediumInterface \"\"\n"
                                       "Shape \"sphere\" \"string interior\" \"\"\n"));
    CHECK(vacuum.warnings.empty());
    SceneDesc s = load_text("Camera \"perspective\" \"string medium\" \"fog\"\n" +
                                world("MakeNamedMedium \"fog\" \"string type\" \"homogeneous\" "
                                      "\"rgb sigma_a\" [ 1 1 1 ]\n"
                                      "MediumInterface \"fog\" \"\"\n"
                                      "Shape \"sphere\" \"string exterior\" \"fog\"\n"),
                            true);
    CHECK(s.spheres.size() == 1);
    CHECK(has_warning(s, "test.pbrt:1:22: warning: parameter \"string medium\" of Camera "
                         "\"perspective\": participating media are not supported; ignored"));
    CHECK(has_warning(s, "test.pbrt:3:1: warning: MakeNamedMedium: participating media are not "
                         "supported; ignored (--lenient)"));
    CHECK(has_warning(s, "test.pbrt:4:1: warning: MediumInterface: participating media"));
    CHECK(has_warning(s, "test.pbrt:5:16: warning: parameter \"string exterior\" of Shape"));
    CHECK(s.warnings.size() == 4);
}

TEST_CASE("spot light: position, axis, cone cosines, power", "[parser][lights]") {
    SceneDesc s = load_text(world(
        "LightSource \"spot\" \"rgb I\" [ 1 2 3 ] \"float scale\" 2 \"point3 from\" [ 0 1 0 ]\n"
        "  \"point3 to\" [ 0 1 5 ] \"float coneangle\" 40 \"float conedelta\" 10\n"
        "Translate 0 0 3\nRotate 90 1 0 0\n"
        "LightSource \"spot\" \"float power\" 10\n"));
    REQUIRE(s.lights.size() == 2);
    const LightDesc& a = s.lights[0];
    CHECK(a.type == LightDesc::Spot);
    check_near(a.L, make_float3(2, 4, 6));
    check_near(a.position, make_float3(0, 1, 0));
    check_near(a.direction, make_float3(0, 0, 1));
    CHECK(a.cos_outer == Approx(std::cos(40 * M_PI / 180)));
    CHECK(a.cos_inner == Approx(std::cos(30 * M_PI / 180)));
    const LightDesc& b = s.lights[1];
    // Rotate 90 about x takes +z to -y; the light sits at the translated origin.
    check_near(b.position, make_float3(0, 0, 3));
    check_near(b.direction, make_float3(0, -1, 0));
    // pbrt-v4: I scaled by power / (2 pi ((1 - cos_inner) + (cos_inner - cos_outer) / 2)).
    double ci = std::cos(25 * M_PI / 180), co = std::cos(30 * M_PI / 180);
    double k_e = 2 * M_PI * ((1 - ci) + (ci - co) / 2);
    CHECK(b.L.x == Approx(10 / k_e).epsilon(1e-5));
    CHECK(s.warnings.empty());

    // A point light's power: I = power / (4 pi), as pbrt-v4.
    SceneDesc p = load_text(world("LightSource \"point\" \"float power\" 8\n"));
    CHECK(p.lights[0].L.y == Approx(8 / (4 * M_PI)).epsilon(1e-6));
    CHECK(p.warnings.empty());
}

TEST_CASE("instancing past the memory or index limit is refused before any copy is made",
          "[parser][instances]") {
    // Issue 13: 10^8 instanced triangles grew memory at 400 MB/s to a bare std::bad_alloc. Here a
    // 20 000-triangle object is instanced 120 000 times: 2.4e9 triangles, past 2^31 on any machine
    // and past this one's memory at 256 bytes a triangle. The count comes first, so the refusal is
    // quick and takes no memory.
    const int grid = 100; // 2 * 100 * 100 triangles
    std::string mesh = "ObjectBegin \"big\"\nShape \"trianglemesh\" \"point3 P\" [";
    for (int y = 0; y <= grid; ++y)
        for (int x = 0; x <= grid; ++x)
            mesh += " " + std::to_string(x) + " " + std::to_string(y) + " 0";
    mesh += " ] \"integer indices\" [";
    for (int y = 0; y < grid; ++y)
        for (int x = 0; x < grid; ++x) {
            const int v = y * (grid + 1) + x;
            for (int i : {v, v + 1, v + grid + 1, v + 1, v + grid + 2, v + grid + 1})
                mesh += " " + std::to_string(i);
        }
    mesh += " ]\nObjectEnd\n";
    std::string text = mesh;
    for (int i = 0; i < 120000; ++i)
        text += "ObjectInstance \"big\"\n";
    const auto t0 = std::chrono::steady_clock::now();
    try {
        load_text(world(text));
        FAIL("expected a SceneError");
    } catch (const mltedit::SceneError& e) {
        const std::string what = e.what();
        INFO(what);
        CHECK_THAT(what, Catch::StartsWith("test.pbrt:"));
        CHECK_THAT(what, Catch::Contains("triangles at this ObjectInstance"));
        CHECK_THAT(what, Catch::Contains("of memory to build") ||
                             Catch::Contains("mltedit renders at most 2147483647"));
    }
    CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 30);
}
