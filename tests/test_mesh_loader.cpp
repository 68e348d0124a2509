// test_mesh_loader.cpp: PLY (ASCII, binary little and big endian) and OBJ through OpenMesh.
#include "meshio/mesh_loader.h"
#include "tests/support/scene_text.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <future>

using namespace mltedit;
using mltedit_test::load_text;
using mltedit_test::TempDir;

namespace {

// Five vertices; a quad (0 1 2 3) and a triangle (1 4 2). Normals +z except vertex 4 (+y);
// texture coordinates (x, y) of each position.
const float kP[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0.5f, 0}};
const float kN[5][3] = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 1, 0}};

std::string ply_header(const char* format, int faces = 2) {
    return std::string("ply\nformat ") + format +
           " 1.0\ncomment written by test_mesh_loader\nelement vertex 5\n"
           "property float x\nproperty float y\nproperty float z\n"
           "property float nx\nproperty float ny\nproperty float nz\n"
           "property float u\nproperty float v\nelement face " +
           std::to_string(faces) + "\nproperty list uchar int vertex_indices\nend_header\n";
}

std::string ascii_ply() {
    std::string s = ply_header("ascii");
    for (int i = 0; i < 5; ++i) {
        char line[128];
        std::snprintf(line, sizeof line, "%g %g %g %g %g %g %g %g\n", kP[i][0], kP[i][1], kP[i][2],
                      kN[i][0], kN[i][1], kN[i][2], kP[i][0], kP[i][1]);
        s += line;
    }
    return s + "4 0 1 2 3\n3 1 4 2\n";
}

template <typename T> void put(std::string& out, T v, bool big_endian) {
    char bytes[sizeof(T)];
    std::memcpy(bytes, &v, sizeof(T));
    if (big_endian)
        for (size_t i = 0; i < sizeof(T) / 2; ++i)
            std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
    out.append(bytes, sizeof(T));
}

std::string binary_ply(bool big_endian) {
    std::string s = ply_header(big_endian ? "binary_big_endian" : "binary_little_endian");
    for (int i = 0; i < 5; ++i) {
        for (float v :
             {kP[i][0], kP[i][1], kP[i][2], kN[i][0], kN[i][1], kN[i][2], kP[i][0], kP[i][1]})
            put(s, v, big_endian);
    }
    put<unsigned char>(s, 4, big_endian);
    for (int v : {0, 1, 2, 3})
        put(s, v, big_endian);
    put<unsigned char>(s, 3, big_endian);
    for (int v : {1, 4, 2})
        put(s, v, big_endian);
    return s;
}

void check_quad_and_triangle(const MeshData& m) {
    REQUIRE(m.p.size() == 5);
    REQUIRE(m.n.size() == 5);
    REQUIRE(m.uv.size() == 5);
    CHECK(m.polygons == 2);
    // Fan triangulation of the quad, then the triangle as written.
    CHECK(m.indices == std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 1, 4, 2});
    for (int i = 0; i < 5; ++i) {
        CHECK(m.p[i].x == kP[i][0]);
        CHECK(m.p[i].y == kP[i][1]);
        CHECK(m.n[i].y == kN[i][1]);
        CHECK(m.n[i].z == kN[i][2]);
        CHECK(m.uv[i].x == kP[i][0]);
        CHECK(m.uv[i].y == kP[i][1]);
    }
}

const SourceLoc kWhere{"scene.pbrt", 7, 3};

std::string error_of(const std::string& path) {
    try {
        load_mesh_file(path, kWhere);
    } catch (const SceneError& e) {
        CHECK(e.loc.line == 7);
        CHECK(e.loc.column == 3);
        return e.what();
    }
    FAIL("expected a SceneError for " << path);
    return "";
}

} // namespace

TEST_CASE("PLY, ASCII and binary: positions, normals, uv, quads triangulated", "[mesh]") {
    TempDir dir;
    SECTION("ascii") {
        check_quad_and_triangle(load_mesh_file(dir.write("a.ply", ascii_ply()), kWhere));
    }
    SECTION("binary little endian") {
        check_quad_and_triangle(load_mesh_file(dir.write("b.ply", binary_ply(false)), kWhere));
    }
    SECTION("binary big endian") {
        check_quad_and_triangle(load_mesh_file(dir.write("c.PLY", binary_ply(true)), kWhere));
    }
}

TEST_CASE("PLY faces are kept as written, even where a half-edge mesh would not", "[mesh]") {
    TempDir dir;
    // Three triangles on one edge (non-manifold) and a repeated face: all kept, no vertex
    // duplicated.
    std::string ply = "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float "
                      "y\nproperty float z\nelement face 4\nproperty list uchar int "
                      "vertex_indices\nend_header\n"
                      "0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n"
                      "3 0 1 2\n3 1 0 3\n3 0 1 4\n3 0 1 2\n";
    MeshData m = load_mesh_file(dir.write("nm.ply", ply), kWhere);
    CHECK(m.p.size() == 5);
    CHECK(m.n.empty());
    CHECK(m.uv.empty());
    CHECK(m.indices == std::vector<uint32_t>{0, 1, 2, 1, 0, 3, 0, 1, 4, 0, 1, 2});
}

TEST_CASE("bad mesh files fail with the file and the Shape's location", "[mesh]") {
    TempDir dir;
    CHECK_THAT(error_of(dir.file("none.ply")),
               Catch::StartsWith("scene.pbrt:7:3: error: mesh file") &&
                   Catch::Contains("none.ply' does not exist"));
    CHECK_THAT(error_of(dir.write("m.stl", "solid x\n")), Catch::Contains("expected .ply or .obj"));

    std::string bad_index = ascii_ply();
    bad_index.replace(bad_index.find("3 1 4 2"), 7, "3 1 9 2");
    CHECK_THAT(error_of(dir.write("idx.ply", bad_index)),
               Catch::Contains("face 1 uses vertex 9, but there are 5 vertices"));

    std::string no_faces = ply_header("ascii", 0);
    for (int i = 0; i < 5; ++i)
        no_faces += "0 0 0 0 0 1 0 0\n";
    CHECK_THAT(error_of(dir.write("empty.ply", no_faces)), Catch::Contains("has no triangles"));

    // A body cut short: below what the header's counts need at the least, the header check
    // says so; above it, the body walk finds where the file ends.
    std::string truncated = binary_ply(false);
    truncated.resize(truncated.size() - 10);
    CHECK_THAT(error_of(dir.write("cut.ply", truncated)),
               Catch::Contains("cut.ply': face 1 (byte 470): list 'vertex_indices' of 3 items "
                               "needs 12 bytes, but only 2 are left in the file"));
    truncated.resize(truncated.size() - 20);
    CHECK_THAT(error_of(dir.write("cut2.ply", truncated)),
               Catch::Contains("need at least 162 bytes, but only 160 follow it"));

    CHECK_THAT(error_of(dir.write("junk.ply", "this is not a ply file\n")),
               Catch::Contains("not a PLY file"));
}

namespace {

// error_of, on a thread with a deadline: before the header check, OpenMesh never returned from
// these files (or ate memory until std::bad_alloc), so a hang must fail the test, not stall it.
std::string error_within(const std::string& path, int seconds) {
    auto result = std::async(std::launch::async, [path] {
        try {
            load_mesh_file(path, kWhere);
        } catch (const SceneError& e) {
            return std::string(e.what());
        } catch (const std::exception& e) {
            return std::string("not a SceneError: ") + e.what();
        }
        return std::string("no error");
    });
    if (result.wait_for(std::chrono::seconds(seconds)) != std::future_status::ready) {
        std::fprintf(stderr, "load_mesh_file(%s) did not return within %d s\n", path.c_str(),
                     seconds);
        std::_Exit(1); // the reader's thread cannot be stopped; end the test as a failure
    }
    return result.get();
}

} // namespace

TEST_CASE("PLY headers that do not end, or promise more than the file holds, are refused",
          "[mesh]") {
    TempDir dir;
    std::string header = ply_header("binary_little_endian");
    const size_t end = header.find("end_header");
    REQUIRE(end != std::string::npos);
    std::string no_end = header.substr(0, end) + "0123456789"; // no end_header, some bytes
    CHECK_THAT(error_within(dir.write("noend.ply", no_end), 30),
               Catch::Contains("noend.ply': no 'end_header' line") &&
                   Catch::Contains("truncated or damaged"));
    std::string cut_early = header.substr(0, header.find("element face") + 9);
    CHECK_THAT(error_within(dir.write("early.ply", cut_early), 30),
               Catch::Contains("no 'end_header' line"));
    // Cut right after the header: 5 vertices and 2 faces declared, nothing follows.
    CHECK_THAT(error_within(dir.write("empty-body.ply", header), 30),
               Catch::Contains("declares 5 vertex, 2 face") && Catch::Contains("truncated"));
    // A count the file could never hold.
    std::string huge = "ply\nformat binary_little_endian 1.0\nelement vertex 100000000\n"
                       "property float x\nproperty float y\nproperty float z\nend_header\n" +
                       std::string(1000, '\0');
    CHECK_THAT(error_within(dir.write("huge.ply", huge), 30),
               Catch::Contains("100000000 vertex, which need at least 1200000000 bytes, but only "
                               "1000 follow it"));
    std::string bad_count = "ply\nformat ascii 1.0\nelement vertex -3\nend_header\n";
    CHECK_THAT(error_within(dir.write("count.ply", bad_count), 30),
               Catch::Contains("header line 3: expected 'element NAME COUNT'"));
    // Found by tests/fuzz: OpenMesh loops forever on a format line with more after it, and on
    // control bytes inside the header; each line is now checked whole.
    std::string trailing = header;
    trailing.replace(trailing.find("1.0\n"), 4, "1.0 extra\n");
    CHECK_THAT(error_within(dir.write("trailing.ply", trailing + std::string(200, '\0')), 30),
               Catch::Contains("header line 2: expected 'format ascii|binary_little_endian|"
                               "binary_big_endian 1.0'"));
    const std::string control = std::string("ply\nformat ascii pl\x03", 21) +
                                std::string(8, '\0') + " element face\nend_header\n0 0 0\n";
    CHECK_THAT(error_within(dir.write("control.ply", control), 30),
               Catch::Contains("header line 2: a byte 0x03 that is not printable ASCII"));
    CHECK_THAT(error_within(dir.write("novertex.ply", "ply\nformat ascii 1.0\nelement face 0\n"
                                                      "end_header\n"),
                            30),
               Catch::Contains("the header declares no 'element vertex'"));
    CHECK_THAT(error_within(dir.write("prop.ply", "ply\nformat ascii 1.0\nelement vertex 1\n"
                                                  "property float\nend_header\n0\n"),
                            30),
               Catch::Contains("header line 4: expected 'property TYPE NAME'"));
    // Found by tests/fuzz: vertices without properties, then bytes OpenMesh's reader ran out of
    // memory on (2 GiB in a few seconds). Items with nothing to read, and vertices without
    // positions, are refused by the header check.
    const std::string bare = std::string("ply\nformat ascii 1.0\nelement vertex 7\nend_header\n"
                                         "0 0 0\xff\xff\xff\x15\xff\xff\xff\x17 1 0\x01\x00\x00"
                                         "\x09\n0 1 (\n4 0 1 2 3\n",
                                         87);
    CHECK_THAT(error_within(dir.write("bare.ply", bare), 30),
               Catch::Contains("header line 3: element 'vertex' has 7 items but no properties"));
    CHECK_THAT(error_within(dir.write("bare-extra.ply",
                                      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float "
                                      "x\nproperty float y\nproperty float z\nelement extra "
                                      "2\nend_header\n0 0 0\n"),
                            30),
               Catch::Contains("header line 7: element 'extra' has 2 items but no properties"));
    CHECK_THAT(error_within(dir.write("noz.ply", "ply\nformat ascii 1.0\nelement vertex 1\n"
                                                 "property float x\nproperty float y\n"
                                                 "end_header\n0 0\n"),
                            30),
               Catch::Contains("header line 3: element 'vertex' has no 'property TYPE z'"));
    // Found by tests/fuzz: OpenMesh reads on through an obj_info line and took an 'element' in
    // it for a declaration (3 GiB in 20 s on this file). Other obj_info lines still load.
    std::string obj_info = ascii_ply();
    obj_info.insert(obj_info.find("element vertex"), "obj_info fty list uchar element x_int v\n");
    CHECK_THAT(error_within(dir.write("objinfo.ply", obj_info), 30),
               Catch::Contains("header line 4: an 'obj_info' line with the word 'element'"));
    std::string fine = ascii_ply();
    fine.insert(fine.find("element vertex"), "obj_info scanner 3 comment element 9\n");
    CHECK(load_mesh_file(dir.write("objinfo-ok.ply", fine), kWhere).indices.size() == 9);
}

TEST_CASE("PLY bodies: list counts and values are checked before OpenMesh reads them",
          "[mesh]") {
    TempDir dir;
    // Found by tests/fuzz: OpenMesh read the count "0-1" as 0, then a count from what followed,
    // and allocated 2 GiB for it. The walk refuses the token, naming its line.
    std::string fuzz = ascii_ply();
    fuzz.replace(fuzz.find("3 1 4 2"), 7, "0-1\x8b 0 0 1");
    CHECK_THAT(error_within(dir.write("fuzz.ply", fuzz), 30),
               Catch::Contains("fuzz.ply': line 22: face 1: expected a list count for "
                               "'vertex_indices', got '0-1\\x8b'"));
    std::string negative = ascii_ply();
    negative.replace(negative.find("3 1 4 2"), 7, "-3 1 4 2");
    CHECK_THAT(error_within(dir.write("neg.ply", negative), 30),
               Catch::Contains("line 22: face 1: list 'vertex_indices' has count -3: expected 0 "
                               "to 255"));
    std::string wide = ascii_ply();
    wide.replace(wide.find("3 1 4 2"), 7, "300 1 4 2");
    CHECK_THAT(error_within(dir.write("wide.ply", wide), 30),
               Catch::Contains("has count 300: expected 0 to 255"));
    std::string word = ascii_ply();
    word.replace(word.find("\n1 0 0"), 6, "\n1 zero 0");
    CHECK_THAT(error_within(dir.write("word.ply", word), 30),
               Catch::Contains("line 17: vertex 1: expected a number for 'y', got 'zero'"));
    std::string short_ascii = ascii_ply();
    short_ascii.replace(short_ascii.find("3 1 4 2"), 7, "200 1 4 2");
    CHECK_THAT(error_within(dir.write("long.ply", short_ascii), 30),
               Catch::Contains("list 'vertex_indices' of 200 items, but only 6 bytes are left"));
    // The last item needs no separator after it: a file without a final newline loads.
    std::string no_newline = ascii_ply();
    no_newline.pop_back();
    CHECK(load_mesh_file(dir.write("nonl.ply", no_newline), kWhere).indices.size() == 9);
    std::string cut_list = no_newline.substr(0, no_newline.size() - 2); // "3 1 4 2" -> "3 1 4"
    CHECK_THAT(error_within(dir.write("cutlist.ply", cut_list), 30),
               Catch::Contains("line 22: face 1: list 'vertex_indices' of 3 items, but only 3 "
                               "bytes are left"));
    // Within the header's estimate (two bytes a value), but a value short.
    CHECK_THAT(error_within(dir.write("cutascii.ply", "ply\nformat ascii 1.0\nelement vertex 3\n"
                                                      "property float x\nproperty float y\n"
                                                      "property float z\nend_header\n"
                                                      "1 2 3 4 5 6 7 8" +
                                                          std::string(10, ' ')),
                            30),
               Catch::Contains("the file ends in vertex 2 of 3 (property 'z'): it is truncated"));

    // Binary: an int count, negative, or larger than the file.
    auto int_count_ply = [](int count) {
        std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n"
                        "property float x\nproperty float y\nproperty float z\n"
                        "element face 1\nproperty list int int vertex_indices\nend_header\n";
        for (int i = 0; i < 9; ++i)
            put(s, float(i % 3 == i / 3), false);
        put(s, count, false);
        for (int v : {0, 1, 2})
            put(s, v, false);
        return s;
    };
    CHECK(load_mesh_file(dir.write("ok.ply", int_count_ply(3)), kWhere).indices.size() == 3);
    CHECK_THAT(error_within(dir.write("bneg.ply", int_count_ply(-1)), 30),
               Catch::Contains("face 0 (byte 203): list 'vertex_indices' has a negative count"));
    CHECK_THAT(error_within(dir.write("bhuge.ply", int_count_ply(1 << 29)), 30),
               Catch::Contains("list 'vertex_indices' of 536870912 items needs 2147483648 bytes, "
                               "but only 12 are left"));
    CHECK_THAT(error_within(dir.write("bfloat.ply",
                                      "ply\nformat ascii 1.0\nelement vertex 0\nelement face 0\n"
                                      "property list float int vertex_indices\nend_header\n"),
                            30),
               Catch::Contains("header line 5: a list count of type 'float': expected an integer "
                               "type"));
}

TEST_CASE("OBJ: polygons triangulated, vertices split where texture coordinates differ", "[mesh]") {
    TempDir dir;
    std::string obj = "# test\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\n"
                      "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\nvn 0 0 1\n"
                      "f 1/1/1 2/2/1 3/3/1 4/4/1\n"
                      "f 2/5/1 5/2/1 3/3/1\n";
    MeshData m = load_mesh_file(dir.write("q.obj", obj), kWhere);
    CHECK(m.polygons == 2);
    REQUIRE(m.indices.size() == 9);
    // Vertex 2 carries two coordinates, (1 0) and (0.5 0.5): it is split; vertex 3 is not.
    REQUIRE(m.p.size() == 6);
    REQUIRE(m.uv.size() == 6);
    CHECK(m.n.size() == 6);
    for (int t = 0; t < 3; ++t)
        for (int k = 0; k < 3; ++k)
            CHECK(m.indices[3 * t + k] < m.p.size());
    // The second face's first corner is position (1 0 0) with uv (0.5 0.5).
    uint32_t c = m.indices[6];
    CHECK(m.p[c].x == 1);
    CHECK(m.uv[c].x == 0.5f);
    CHECK(m.uv[m.indices[1]].x == 1);    // first face, corner 2: position (1 0 0), uv (1 0)
    CHECK(m.indices[2] == m.indices[8]); // vertex 3 with uv (1 1) is shared
}

TEST_CASE("plymesh and objmesh shapes: relative paths, transform, warnings", "[mesh][parser]") {
    TempDir dir;
    dir.write("models/quad.ply", binary_ply(false));
    dir.write("models/quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
    SceneDesc s = load_text("WorldBegin\nTranslate 0 0 5\nScale 2 2 2\n"
                            "Shape \"plymesh\" \"string filename\" \"models/quad.ply\" "
                            "\"texture displacement\" \"d\"\n"
                            "ReverseOrientation\n"
                            "Shape \"objmesh\" \"string filename\" \"models/quad.obj\"\n",
                            false, dir.path().string());
    REQUIRE(s.meshes.size() == 2);
    const TriangleMeshDesc& ply = s.meshes[0];
    REQUIRE(ply.p.size() == 5);
    CHECK(ply.p[4].x == 4);
    CHECK(ply.p[4].y == 1);
    CHECK(ply.p[4].z == 5);
    CHECK(ply.n[4].y == 1); // normals renormalized after the uniform scale
    CHECK(ply.indices.size() == 9);
    CHECK_FALSE(ply.flip_normals);
    const TriangleMeshDesc& obj = s.meshes[1];
    CHECK(obj.indices.size() == 6);
    CHECK(obj.p[2].x == 2);
    CHECK(obj.flip_normals);
    REQUIRE(s.warnings.size() == 1);
    CHECK(s.warnings[0].find("test.pbrt:4:53: warning: parameter \"texture displacement\"") == 0);
}
