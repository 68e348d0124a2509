// test_parser.cpp: every supported pbrt directive, through small inline scenes.
//
// Transform expectations are computed by hand from pbrt's conventions (CTM post-multiplied,
// Transform's 16 numbers column by column), not read back from the implementation.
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

float3 apply(const Transform& t, float3 p, float w = 1) {
    return make_float3(t.m[0][0] * p.x + t.m[0][1] * p.y + t.m[0][2] * p.z + t.m[0][3] * w,
                       t.m[1][0] * p.x + t.m[1][1] * p.y + t.m[1][2] * p.z + t.m[1][3] * w,
                       t.m[2][0] * p.x + t.m[2][1] * p.y + t.m[2][2] * p.z + t.m[2][3] * w);
}

} // namespace

TEST_CASE("render options: Film, Sampler, Integrator and their defaults", "[parser]") {
    SceneDesc d = load_text(world(""));
    CHECK(d.width == 1280);
    CHECK(d.height == 720);
    CHECK(d.spp == 16);
    CHECK(d.max_depth == 5);
    CHECK(d.warnings.empty());

    SceneDesc s =
        load_text("Film \"rgb\" \"integer xresolution\" 320 \"integer yresolution\" [ 200 ]\n"
                  "  \"string filename\" \"out.exr\"\n"
                  "Sampler \"halton\" \"integer pixelsamples\" [ 128 ]\n"
                  "Integrator \"path\" \"integer maxdepth\" [ 7 ]\n"
                  "PixelFilter \"box\"\nAccelerator \"bvh\" \"integer maxnodeprims\" 4\n"
                  "ColorSpace \"srgb\"\n" +
                  world(""));
    CHECK(s.width == 320);
    CHECK(s.height == 200);
    CHECK(s.film_filename == "out.exr");
    CHECK(s.spp == 128);
    CHECK(s.max_depth == 7);
    CHECK(s.integrator == "path");
    CHECK(s.warnings.empty());

    SceneDesc v3 = load_text("Film \"image\" \"integer xresolution\" 8 \"integer yresolution\" 4 "
                             "\"float iso\" 100\n" +
                             world("WorldEnd\n"));
    CHECK(v3.width == 8);
    CHECK(v3.height == 4);
    CHECK(has_warning(v3, "test.pbrt:1:62: warning: parameter \"float iso\" of Film \"image\" is "
                          "not used"));
}

TEST_CASE("options that are accepted but not honoured warn", "[parser]") {
    SceneDesc s = load_text("Integrator \"bdpt\" \"integer maxdepth\" 3\n"
                            "PixelFilter \"gaussian\" \"float xradius\" 2\n"
                            "Option \"bool disablepixeljitter\" true\n"
                            "Camera \"perspective\" \"float lensradius\" 0.1\n" +
                            world("Attribute \"shape\" \"float radius\" 2\n"));
    CHECK(s.max_depth == 3);
    CHECK(s.integrator == "bdpt");
    CHECK(has_warning(s, "test.pbrt:1:12: warning: Integrator \"bdpt\" is not implemented"));
    CHECK(has_warning(s, "test.pbrt:2:13: warning: PixelFilter \"gaussian\" is not honoured"));
    CHECK(has_warning(s, "test.pbrt:3:8: warning: Option \"bool disablepixeljitter\" is not "
                         "honoured"));
    CHECK(has_warning(s, "test.pbrt:4:22: warning: parameter \"float lensradius\" of Camera is "
                         "not honoured"));
    CHECK(has_warning(s, "test.pbrt:6:1: warning: Attribute \"shape\" is ignored"));
    CHECK(s.warnings.size() == 5); // the filter's radius is not reported a second time

    SceneDesc box = load_text("PixelFilter \"box\" \"float xradius\" 1\n" + world(""));
    CHECK(has_warning(box, "box filter radius is not honoured"));
}

TEST_CASE("Camera: the CTM is world-to-camera, pbrt's LookAt, fov and screenwindow", "[parser]") {
    SceneDesc s = load_text("LookAt 1 2 3  1 2 10  0 1 0\n"
                            "Camera \"perspective\" \"float fov\" 45 \"float screenwindow\" [ -1 1 "
                            "-0.5 0.5 ]\n" +
                            world(""));
    const Transform& c2w = s.camera.camera_to_world;
    check_near(apply(c2w, make_float3(0, 0, 0)), make_float3(1, 2, 3));
    // Camera +z is the viewing direction, +y up, +x = cross(up, dir) = (0,1,0) x (0,0,1) = +x.
    check_near(apply(c2w, make_float3(0, 0, 1), 0), make_float3(0, 0, 1));
    check_near(apply(c2w, make_float3(0, 1, 0), 0), make_float3(0, 1, 0));
    check_near(apply(c2w, make_float3(1, 0, 0), 0), make_float3(1, 0, 0));
    CHECK(s.camera.fov_degrees == 45);
    CHECK(s.camera.has_screen_window);
    CHECK(s.camera.screen_window[2] == -0.5f);
    CHECK(s.camera.loc.line == 2);

    // Looking down -x: dir = (-1,0,0), camera +x = cross(up, dir) = (0,1,0) x (-1,0,0) = (0,0,1).
    SceneDesc t = load_text("LookAt 0 0 0  -5 0 0  0 1 0\nCamera \"perspective\"\n" + world(""));
    check_near(apply(t.camera.camera_to_world, make_float3(1, 0, 0), 0), make_float3(0, 0, 1));
    CHECK(t.camera.fov_degrees == 90);
    CHECK_FALSE(t.camera.has_screen_window);

    // A Scale -1 1 1 before LookAt mirrors camera x (and nothing else).
    SceneDesc m =
        load_text("Scale -1 1 1\nLookAt 0 0 0  0 0 1  0 1 0\nCamera \"perspective\"\n" + world(""));
    check_near(apply(m.camera.camera_to_world, make_float3(1, 0, 0), 0), make_float3(-1, 0, 0));
    check_near(apply(m.camera.camera_to_world, make_float3(0, 0, 1), 0), make_float3(0, 0, 1));
}

TEST_CASE("Transform and ConcatTransform read pbrt's column-major numbers", "[parser]") {
    // Columns: x axis, y axis, z axis, translation (5 6 7).
    SceneDesc s = load_text(
        world("Transform [ 1 0 0 0  0 1 0 0  0 0 1 0  5 6 7 1 ]\n" +
              triangle(make_float3(1, 2, 3), make_float3(0, 0, 0), make_float3(0, 1, 0))));
    REQUIRE(s.meshes.size() == 1);
    check_near(s.meshes[0].p[0], make_float3(6, 8, 10));
    check_near(s.meshes[0].p[1], make_float3(5, 6, 7));

    // ConcatTransform post-multiplies: Translate 1 0 0, then a matrix swapping x and y.
    SceneDesc c = load_text(
        world("Translate 1 0 0\n"
              "ConcatTransform [ 0 1 0 0  1 0 0 0  0 0 1 0  0 0 0 1 ]\n" +
              triangle(make_float3(2, 3, 4), make_float3(0, 0, 0), make_float3(0, 0, 1))));
    check_near(c.meshes[0].p[0], make_float3(4, 2, 4)); // swap -> (3,2,4), then +x
    CHECK(c.meshes[0].flip_normals);                    // a swap of two axes has det -1

    // Brackets are optional for the 16 numbers.
    SceneDesc b = load_text(
        world("Transform 2 0 0 0 0 2 0 0 0 0 2 0 0 0 0 1\n" +
              triangle(make_float3(1, 1, 1), make_float3(0, 0, 0), make_float3(0, 0, 1))));
    check_near(b.meshes[0].p[0], make_float3(2, 2, 2));
}

TEST_CASE("Translate, Scale, Rotate, Identity compose as pbrt (last applied first)", "[parser]") {
    SceneDesc s = load_text(
        world("Translate 1 0 0\nScale 2 2 2\n" +
              triangle(make_float3(1, 0, 0), make_float3(0, 1, 0), make_float3(0, 0, 1)) +
              "Identity\nRotate 90 0 0 1\n" +
              triangle(make_float3(1, 0, 0), make_float3(0, 1, 0), make_float3(0, 0, 1)) +
              "Identity\nRotate 90 1 0 0\nTranslate 0 1 0\n" +
              triangle(make_float3(0, 0, 0), make_float3(0, 1, 0), make_float3(0, 0, 1))));
    REQUIRE(s.meshes.size() == 3);
    check_near(s.meshes[0].p[0], make_float3(3, 0, 0));
    check_near(s.meshes[0].p[1], make_float3(1, 2, 0));
    // Rotate 90 about +z: x -> y, y -> -x.
    check_near(s.meshes[1].p[0], make_float3(0, 1, 0));
    check_near(s.meshes[1].p[1], make_float3(-1, 0, 0));
    check_near(s.meshes[1].p[2], make_float3(0, 0, 1));
    // Rotate 90 about +x after translating by +y: (0,0,0) -> (0,1,0) -> (0,0,1).
    check_near(s.meshes[2].p[0], make_float3(0, 0, 1));
    check_near(s.meshes[2].p[2], make_float3(0, -1, 1));
}

TEST_CASE("WorldBegin resets the CTM; named coordinate systems", "[parser]") {
    SceneDesc s = load_text(
        "LookAt 0 0 -5  0 0 0  0 1 0\nCamera \"perspective\"\n"
        "Translate 100 0 0\n" +
        world(triangle(make_float3(1, 0, 0), make_float3(0, 1, 0), make_float3(0, 0, 1)) +
              "Translate 0 0 3\nCoordinateSystem \"lifted\"\nIdentity\n" +
              "CoordSysTransform \"lifted\"\n" +
              triangle(make_float3(0, 0, 0), make_float3(0, 1, 0), make_float3(1, 0, 0)) +
              "CoordSysTransform \"camera\"\n" +
              triangle(make_float3(0, 0, 0), make_float3(0, 0, 1), make_float3(1, 0, 0)) +
              "CoordSysTransform \"world\"\n" +
              triangle(make_float3(0, 0, 0), make_float3(0, 0, 1), make_float3(1, 0, 0))));
    REQUIRE(s.meshes.size() == 4);
    check_near(s.meshes[0].p[0], make_float3(1, 0, 0));
    check_near(s.meshes[1].p[0], make_float3(0, 0, 3));
    // "camera" places geometry in camera space: the origin is the eye, +z the view direction.
    check_near(s.meshes[2].p[0], make_float3(0, 0, -5));
    check_near(s.meshes[2].p[1], make_float3(0, 0, -4));
    check_near(s.meshes[3].p[1], make_float3(0, 0, 1));
}

TEST_CASE("AttributeBegin/End restore the graphics state, TransformBegin/End the CTM", "[parser]") {
    SceneDesc s = load_text(
        world("MakeNamedMaterial \"red\" \"string type\" \"diffuse\" "
              "\"rgb reflectance\" [ 1 0 0 ]\n"
              "AttributeBegin\n  NamedMaterial \"red\"\n  Translate 0 5 0\n"
              "  ReverseOrientation\n" +
              triangle(make_float3(0, 0, 0), make_float3(1, 0, 0), make_float3(0, 1, 0)) +
              "AttributeEnd\n" +
              triangle(make_float3(0, 0, 0), make_float3(1, 0, 0), make_float3(0, 1, 0)) +
              "TransformBegin\n  Translate 0 0 2\n  NamedMaterial \"red\"\n"
              "TransformEnd\n" +
              triangle(make_float3(0, 0, 0), make_float3(1, 0, 0), make_float3(0, 1, 0))));
    REQUIRE(s.meshes.size() == 3);
    int red = s.named_materials.at("red");
    CHECK(s.meshes[0].material == red);
    check_near(s.meshes[0].p[0], make_float3(0, 5, 0));
    CHECK(s.meshes[0].flip_normals);
    // After AttributeEnd: default material, no translation, no reverse orientation.
    CHECK(s.meshes[1].material != red);
    CHECK(s.materials[s.meshes[1].material].type == MLT_MAT_DIFFUSE);
    CHECK(s.materials[s.meshes[1].material].reflectance[0] == 0.5f);
    check_near(s.meshes[1].p[0], make_float3(0, 0, 0));
    CHECK_FALSE(s.meshes[1].flip_normals);
    // TransformEnd restores only the CTM: the material chosen inside stays.
    check_near(s.meshes[2].p[0], make_float3(0, 0, 0));
    CHECK(s.meshes[2].material == red);
}

TEST_CASE("normals go through the inverse transpose; flip_normals follows handedness", "[parser]") {
    SceneDesc s = load_text(
        world("Scale 1 2 1\nShape \"trianglemesh\" \"point3 P\" [ 0 0 0 1 0 0 "
              "0 1 0 ] \"normal N\" [ 1 1 0  1 1 0  0 0 1 ]\n"
              "Identity\nScale -1 1 1\n" +
              triangle(make_float3(0, 0, 0), make_float3(1, 0, 0), make_float3(0, 1, 0)) +
              "ReverseOrientation\n" +
              triangle(make_float3(0, 0, 0), make_float3(1, 0, 0), make_float3(0, 1, 0))));
    REQUIRE(s.meshes.size() == 3);
    // (M^-1)^T for Scale(1,2,1) is Scale(1,0.5,1): (1,1,0) -> (1,0.5,0), normalized.
    float l = std::sqrt(1.25f);
    check_near(s.meshes[0].n[0], make_float3(1 / l, 0.5f / l, 0));
    check_near(s.meshes[0].n[2], make_float3(0, 0, 1));
    check_near(s.meshes[0].p[2], make_float3(0, 2, 0));
    CHECK_FALSE(s.meshes[0].flip_normals);
    CHECK(s.meshes[1].flip_normals);       // det < 0
    CHECK_FALSE(s.meshes[2].flip_normals); // det < 0 xor ReverseOrientation
}

TEST_CASE("trianglemesh: indices, uv, st and pbrt-v3 float uv", "[parser]") {
    SceneDesc s = load_text(world(
        "Shape \"trianglemesh\" \"point P\" [ 0 0 0 1 0 0 1 1 0 0 1 0 ] \"integer indices\" [ 0 "
        "1 2 0 2 3 ] \"point2 uv\" [ 0 0 1 0 1 1 0 1 ]\n"
        "Shape \"trianglemesh\" \"point3 P\" [ 0 0 0 1 0 0 0 1 0 ] \"point2 st\" [ 0 0 0.5 0 0 "
        "0.5 ]\n"
        "Shape \"trianglemesh\" \"point3 P\" [ 0 0 0 1 0 0 0 1 0 ] \"float uv\" [ 0 0 1 0 0 1 "
        "]\n"));
    REQUIRE(s.meshes.size() == 3);
    CHECK(s.meshes[0].indices == std::vector<uint32_t>{0, 1, 2, 0, 2, 3});
    REQUIRE(s.meshes[0].uv.size() == 4);
    CHECK(s.meshes[0].uv[2].x == 1);
    CHECK(s.meshes[0].uv[2].y == 1);
    CHECK(s.meshes[0].n.empty());
    CHECK(s.meshes[1].indices == std::vector<uint32_t>{0, 1, 2});
    CHECK(s.meshes[1].uv[1].x == 0.5f);
    CHECK(s.meshes[2].uv[2].y == 1);
    CHECK(s.meshes[0].loc.line == 2);
    CHECK(s.meshes[0].loc.column == 1);
}

TEST_CASE("sphere: world-space center and radius under a similarity", "[parser]") {
    SceneDesc s = load_text(world("AttributeBegin\nTranslate 1 2 3\nScale 2 2 2\nRotate 30 1 1 0\n"
                                  "Shape \"sphere\" \"float radius\" 1.5\nAttributeEnd\n"
                                  "Scale -1 -1 -1\nShape \"sphere\" \"float radius\" [ 0.25 ] "
                                  "\"float zmin\" -0.25 \"float phimax\" 360\n"));
    REQUIRE(s.spheres.size() == 2);
    check_near(s.spheres[0].center, make_float3(1, 2, 3));
    CHECK(s.spheres[0].radius == Approx(3.0f).epsilon(1e-6));
    CHECK_FALSE(s.spheres[0].flip_normals);
    CHECK(s.spheres[1].radius == Approx(0.25f).epsilon(1e-6));
    CHECK(s.spheres[1].flip_normals);
    CHECK(s.warnings.empty());
}

TEST_CASE("Include and Import resolve paths against the including file", "[parser]") {
    TempDir dir;
    dir.write("scene/main.pbrt", "Include \"parts/camera.pbrt\"\nWorldBegin\n"
                                 "Import \"parts/geometry.pbrt\"\n");
    dir.write("scene/parts/camera.pbrt", "Film \"rgb\" \"integer xresolution\" 33\n");
    dir.write("scene/parts/geometry.pbrt", "Include \"deeper/sphere.pbrt\"\n");
    dir.write("scene/parts/deeper/sphere.pbrt", "Shape \"sphere\" \"float radius\" 4\n");
    SceneDesc s = load_scene(dir.file("scene/main.pbrt"));
    CHECK(s.width == 33);
    REQUIRE(s.spheres.size() == 1);
    CHECK(s.spheres[0].radius == 4);
    // Locations name the included file.
    CHECK(s.spheres[0].loc.file.find("deeper/sphere.pbrt") != std::string::npos);
    CHECK(s.spheres[0].loc.line == 1);

    // From a string, Include resolves against base_dir.
    SceneDesc t =
        load_text("Include \"parts/camera.pbrt\"\n" + world(""), false, dir.file("scene"));
    CHECK(t.width == 33);
}

TEST_CASE("lexer: comments, escapes, bare values, bools written both ways", "[parser]") {
    SceneDesc s = load_text(
        "# a comment\nFilm \"rgb\" # trailing comment\n"
        "  \"string filename\" \"dir\\\\a \\\"b\\\".exr\" # more\n" +
        world("AreaLightSource \"diffuse\" \"bool twosided\" true\n" +
              triangle(make_float3(0, 0, 0), make_float3(1, 0, 0), make_float3(0, 1, 0)) +
              "AreaLightSource \"diffuse\" \"bool twosided\" [ \"false\" ] "
              "\"float scale\" +2.5e0\n" +
              triangle(make_float3(0, 0, 0), make_float3(1, 0, 0), make_float3(0, 1, 0))));
    CHECK(s.film_filename == "dir\\a \"b\".exr");
    REQUIRE(s.area_lights.size() == 2);
    CHECK(s.area_lights[0].twosided);
    CHECK_FALSE(s.area_lights[1].twosided);
    CHECK(s.area_lights[1].L.x == 2.5f);
}

TEST_CASE("unused parameters warn with their location", "[parser]") {
    SceneDesc s = load_text(world("Shape \"sphere\" \"float radius\" 1 \"float bogus\" 2\n"
                                  "MakeNamedMaterial \"m\" \"string type\" \"diffuse\"\n"
                                  "   \"float sigma\" 10\n"));
    CHECK(has_warning(s, "test.pbrt:2:33: warning: parameter \"float bogus\" of Shape "
                         "\"sphere\" is not used"));
    CHECK(has_warning(s, "test.pbrt:4:4: warning: parameter \"float sigma\" of "
                         "MakeNamedMaterial \"m\" is not used"));
    CHECK(s.warnings.size() == 2);
}
