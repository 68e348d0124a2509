// test_parser_materials.cpp: materials, constant textures, lights and lenient substitutions.
#include "kernels/shared/bsdf/fresnel.h"
#include "meshio/parser.h"
#include "tests/support/scene_text.h"

#include <cmath>
#include <cstring>

using namespace mltedit;
using mltedit_test::check_rgb;
using mltedit_test::check_rgb_6;
using mltedit_test::has_warning;
using mltedit_test::load_text;
using mltedit_test::named;
using mltedit_test::world;

namespace {

const char* kTriangle = "Shape \"trianglemesh\" \"point3 P\" [ 0 0 0 1 0 0 0 1 0 ]\n";

} // namespace

TEST_CASE("diffuse and matte: reflectance as rgb, float, or clamped above 1", "[parser]") {
    SceneDesc s = load_text(world(
        "MakeNamedMaterial \"a\" \"string type\" \"diffuse\" \"rgb reflectance\" [ 0.1 0.2 0.3 ]\n"
        "MakeNamedMaterial \"b\" \"string type\" \"diffuse\" \"float reflectance\" 0.25\n"
        "MakeNamedMaterial \"c\" \"string type\" \"matte\" \"color Kd\" [ 0.4 0.5 0.6 ]\n"
        "MakeNamedMaterial \"d\" \"string type\" \"diffuse\"\n"
        "MakeNamedMaterial \"e\" \"string type\" \"diffuse\" \"rgb reflectance\" [ 2 0.5 0.5 ]\n"));
    CHECK(named(s, "a").type == MLT_MAT_DIFFUSE);
    check_rgb(named(s, "a").reflectance, 0.1f, 0.2f, 0.3f);
    check_rgb(named(s, "b").reflectance, 0.25f, 0.25f, 0.25f);
    check_rgb(named(s, "c").reflectance, 0.4f, 0.5f, 0.6f);
    check_rgb(named(s, "d").reflectance, 0.5f, 0.5f, 0.5f);
    check_rgb(named(s, "e").reflectance, 1, 0.5f, 0.5f);
    CHECK(has_warning(s, "test.pbrt:6:47: warning: reflectance above 1"));
    CHECK(s.material_names.size() == s.materials.size());
    CHECK(s.material_names[s.named_materials.at("c")] == "c");
}

TEST_CASE("conductor: named spectra, default copper, roughness remapping", "[parser]") {
    SceneDesc s = load_text(world(
        "MakeNamedMaterial \"cu\" \"string type\" \"conductor\"\n"
        "MakeNamedMaterial \"au\" \"string type\" \"conductor\" \"spectrum eta\" \"metal-Au-eta\"\n"
        "   \"spectrum k\" \"metal-Au-k\" \"float roughness\" 0.04\n"
        "MakeNamedMaterial \"raw\" \"string type\" \"metal\" \"rgb eta\" [ 1 2 3 ] \"rgb k\" [ 4 5 "
        "6 ]\n"
        "   \"float uroughness\" 0.01 \"float vroughness\" 0.09 \"bool remaproughness\" false\n"
        "MakeNamedMaterial \"aniso\" \"string type\" \"conductor\" \"float uroughness\" 0.25 "
        "\"float vroughness\" 0.16\n"));
    const Material& cu = named(s, "cu");
    CHECK(cu.type == MLT_MAT_CONDUCTOR);
    check_rgb_6(cu.cond_eta, 0.200438f, 0.924033f, 1.102212f);
    check_rgb_6(cu.cond_k, 3.912949f, 2.452848f, 2.142188f);
    CHECK(cu.alpha_x == 0);
    CHECK(cu.alpha_y == 0);
    const Material& au = named(s, "au");
    check_rgb(au.cond_eta, 0.1431189557f, 0.3749570432f, 1.4424785571f);
    check_rgb(au.cond_k, 3.9831604247f, 2.3857207478f, 1.6032152899f);
    CHECK(au.alpha_x == Approx(0.2f).epsilon(1e-6)); // sqrt(0.04)
    CHECK(au.alpha_y == Approx(0.2f).epsilon(1e-6));
    const Material& raw = named(s, "raw");
    check_rgb(raw.cond_eta, 1, 2, 3);
    check_rgb(raw.cond_k, 4, 5, 6);
    CHECK(raw.alpha_x == Approx(0.01f).epsilon(1e-6));
    CHECK(raw.alpha_y == Approx(0.09f).epsilon(1e-6));
    CHECK(named(s, "aniso").alpha_x == Approx(0.5f).epsilon(1e-6));
    CHECK(named(s, "aniso").alpha_y == Approx(0.4f).epsilon(1e-6));
}

TEST_CASE("dielectric, glass, mirror and interface", "[parser]") {
    SceneDesc s = load_text(world(
        "MakeNamedMaterial \"d\" \"string type\" \"dielectric\"\n"
        "MakeNamedMaterial \"bk7\" \"string type\" \"dielectric\" \"spectrum eta\" \"glass-BK7\"\n"
        "   \"float roughness\" 0.01\n"
        "MakeNamedMaterial \"g\" \"string type\" \"glass\" \"float index\" 1.33\n"
        "MakeNamedMaterial \"pairs\" \"string type\" \"dielectric\" \"spectrum eta\" [ 500 1.6 600 "
        "1.5 ]\n"
        "MakeNamedMaterial \"m\" \"string type\" \"mirror\"\n"
        "MakeNamedMaterial \"m2\" \"string type\" \"mirror\" \"rgb Kr\" [ 0.2 0.3 0.4 ]\n"
        "MakeNamedMaterial \"i\" \"string type\" \"interface\"\n"));
    CHECK(named(s, "d").type == MLT_MAT_DIELECTRIC);
    CHECK(named(s, "d").eta == 1.5f);
    CHECK(named(s, "bk7").eta == Approx(1.5168f).epsilon(1e-6));
    CHECK(named(s, "bk7").alpha_x == Approx(0.1f).epsilon(1e-6));
    CHECK(named(s, "g").eta == Approx(1.33f).epsilon(1e-6));
    CHECK(named(s, "pairs").eta == Approx(1.55f).epsilon(1e-6)); // linear at 550 nm
    CHECK(has_warning(s, "test.pbrt:6:54: warning: parameter \"spectrum eta\""));
    CHECK(named(s, "m").type == MLT_MAT_MIRROR);
    check_rgb(named(s, "m").reflectance, 0.9f, 0.9f, 0.9f);
    check_rgb(named(s, "m2").reflectance, 0.2f, 0.3f, 0.4f);
    CHECK(named(s, "i").type == MLT_MAT_INTERFACE);
}

TEST_CASE("materials are zero outside their fields, so equal definitions compare equal",
          "[parser]") {
    SceneDesc s = load_text(world("MakeNamedMaterial \"a\" \"string type\" \"diffuse\" \"rgb "
                                  "reflectance\" [ 0.3 0.3 0.3 ]\n"
                                  "Material \"diffuse\" \"float reflectance\" 0.3\n" +
                                  std::string(kTriangle)));
    REQUIRE(s.materials.size() == 2);
    CHECK(std::memcmp(&s.materials[0], &s.materials[1], sizeof(Material)) == 0);
    CHECK(s.materials[0].reflectance[3] == 0);
    CHECK(s.materials[0].cond_eta[0] == 0);
    CHECK(s.materials[0].eta == 0);
    // The anonymous Material applies to the shapes after it.
    CHECK(s.meshes[0].material == 1);
    CHECK(s.material_names[1].empty());
}

TEST_CASE("the default material is diffuse 0.5 and is created only when used", "[parser]") {
    SceneDesc none = load_text(world("MakeNamedMaterial \"a\" \"string type\" \"interface\"\n"
                                     "NamedMaterial \"a\"\n" +
                                     std::string(kTriangle)));
    CHECK(none.materials.size() == 1);
    SceneDesc s = load_text(world(std::string(kTriangle) + kTriangle));
    REQUIRE(s.materials.size() == 1);
    CHECK(s.meshes[0].material == 0);
    CHECK(s.meshes[1].material == 0);
    check_rgb(s.materials[0].reflectance, 0.5f, 0.5f, 0.5f);
}

TEST_CASE("constant textures feed colour and float parameters", "[parser]") {
    SceneDesc s = load_text(world(
        "Texture \"albedo\" \"spectrum\" \"constant\" \"rgb value\" [ 0.2 0.4 0.6 ]\n"
        "Texture \"grey\" \"color\" \"constant\" \"float value\" 0.7\n"
        "Texture \"rough\" \"float\" \"constant\" \"float value\" 0.36\n"
        "MakeNamedMaterial \"a\" \"string type\" \"diffuse\" \"texture reflectance\" \"albedo\"\n"
        "MakeNamedMaterial \"b\" \"string type\" \"matte\" \"texture Kd\" \"grey\"\n"
        "MakeNamedMaterial \"c\" \"string type\" \"conductor\" \"texture roughness\" \"rough\"\n"));
    check_rgb(named(s, "a").reflectance, 0.2f, 0.4f, 0.6f);
    check_rgb(named(s, "b").reflectance, 0.7f, 0.7f, 0.7f);
    CHECK(named(s, "c").alpha_x == Approx(0.6f).epsilon(1e-6));
    CHECK(s.warnings.empty());
}

TEST_CASE("lights: point, distant, infinite under the CTM, with scale", "[parser]") {
    SceneDesc s = load_text(world("Translate 1 2 3\n"
                                  "LightSource \"point\" \"rgb I\" [ 1 2 3 ] \"float scale\" 2 "
                                  "\"point3 from\" [ 1 0 0 ]\n"
                                  "Rotate 90 0 0 1\n"
                                  "LightSource \"distant\" \"rgb L\" [ 4 4 4 ]\n"
                                  "LightSource \"distant\" \"point3 from\" [ 1 0 0 ] \"point3 to\" "
                                  "[ 0 0 0 ] \"float L\" 3\n"
                                  "LightSource \"infinite\" \"rgb L\" [ 0.1 0.2 0.3 ] \"float "
                                  "scale\" 10\n"));
    REQUIRE(s.lights.size() == 4);
    const LightDesc& p = s.lights[0];
    CHECK(p.type == LightDesc::Point);
    CHECK(p.position.x == 2);
    CHECK(p.position.y == 2);
    CHECK(p.position.z == 3);
    CHECK(p.L.x == 2);
    CHECK(p.L.z == 6);
    // Default from (0,0,0) to (0,0,1): towards the light is -z; rotation about z keeps it.
    const LightDesc& d = s.lights[1];
    CHECK(d.type == LightDesc::Distant);
    CHECK(d.direction.x == Approx(0).margin(1e-6));
    CHECK(d.direction.z == Approx(-1).margin(1e-6));
    CHECK(d.L.y == 4);
    // from - to = +x, rotated 90 degrees about z: +y. Translation does not move a direction.
    const LightDesc& d2 = s.lights[2];
    CHECK(d2.direction.x == Approx(0).margin(1e-6));
    CHECK(d2.direction.y == Approx(1).margin(1e-6));
    CHECK(d2.L.x == 3);
    const LightDesc& inf = s.lights[3];
    CHECK(inf.type == LightDesc::Infinite);
    CHECK(inf.L.x == Approx(1));
    CHECK(inf.L.z == Approx(3));
    CHECK(s.warnings.empty());
}

TEST_CASE("AreaLightSource applies to later shapes of its attribute block", "[parser]") {
    SceneDesc s =
        load_text(world(std::string(kTriangle) +
                        "AttributeBegin\n"
                        "  AreaLightSource \"diffuse\" \"rgb L\" [ 1 2 3 ] \"float "
                        "scale\" 2 \"bool twosided\" true\n" +
                        kTriangle + "  Shape \"sphere\"\n" + "AttributeEnd\n" + kTriangle));
    REQUIRE(s.meshes.size() == 3);
    REQUIRE(s.area_lights.size() == 1);
    CHECK(s.meshes[0].area_light == -1);
    CHECK(s.meshes[1].area_light == 0);
    CHECK(s.spheres[0].area_light == 0);
    CHECK(s.meshes[2].area_light == -1);
    CHECK(s.area_lights[0].L.x == 2);
    CHECK(s.area_lights[0].L.z == 6);
    CHECK(s.area_lights[0].twosided);
    CHECK(s.area_lights[0].loc.line == 4);
}

TEST_CASE("blackbody emission is normalised to luminance 1", "[parser]") {
    SceneDesc s = load_text(world("LightSource \"point\" \"blackbody I\" [ 6500 ]\n"
                                  "LightSource \"point\" \"blackbody I\" [ 2700 ] \"float scale\" "
                                  "3\n"
                                  "LightSource \"point\" \"spectrum I\" [ 400 1 700 1 ]\n"
                                  "LightSource \"point\" \"spectrum I\" \"stdillum-D65\"\n"));
    REQUIRE(s.lights.size() == 4);
    CHECK(s.lights[3].L.x == 1);
    CHECK(s.lights[3].L.z == 1);
    auto lum = [](float3 c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; };
    float3 d65 = s.lights[0].L, warm = s.lights[1].L;
    CHECK(lum(d65) == Approx(1).epsilon(0.01));
    // 6500 K is close to the sRGB white point: channels within 10% of each other.
    CHECK(d65.x == Approx(d65.z).epsilon(0.1));
    CHECK(lum(warm) == Approx(3).epsilon(0.01));
    CHECK(warm.x > warm.y);
    CHECK(warm.y > warm.z);
    CHECK(lum(s.lights[2].L) == Approx(1).epsilon(0.01));
}

TEST_CASE("lenient loading substitutes and skips with warnings", "[parser]") {
    std::string text = world(
        "MakeNamedMaterial \"coat\" \"string type\" \"subsurface\" \"rgb reflectance\" [ 1 0 0 "
        "]\n"
        "Texture \"img\" \"spectrum\" \"fbm\" \"integer octaves\" 8\n"
        "MakeNamedMaterial \"t\" \"string type\" \"diffuse\" \"texture reflectance\" \"img\"\n"
        "Shape \"curve\" \"float width\" 2\n"
        "MakeNamedMedium \"fog\" \"string type\" \"homogeneous\"\n"
        "MediumInterface \"fog\" \"\"\n");
    SceneDesc s = load_text(text, true);
    check_rgb(named(s, "coat").reflectance, 0.5f, 0.5f, 0.5f);
    check_rgb(named(s, "t").reflectance, 0.5f, 0.5f, 0.5f);
    CHECK(s.meshes.empty());
    CHECK(has_warning(s, "test.pbrt:2:26: warning: material type \"subsurface\""));
    CHECK(has_warning(s, "test.pbrt:3:26: warning: texture class \"fbm\" is not supported"));
    CHECK(has_warning(s, "test.pbrt:5:7: warning: Shape \"curve\" is not supported"));
    CHECK(has_warning(s, "test.pbrt:6:1: warning: MakeNamedMedium: participating media"));
    CHECK(has_warning(s, "test.pbrt:7:1: warning: MediumInterface: participating media"));
    CHECK(s.warnings.size() == 5); // no "unused parameter" noise for substituted things
}

TEST_CASE("lenient loading also downgrades supported types with parameters it cannot render",
          "[parser]") {
    // Issue 13: --lenient substituted unknown types only; a supported type with an unsupported
    // parameter still failed the load.
    std::string text = world(
        "Texture \"c\" \"spectrum\" \"checkerboard\"\n"
        "MakeNamedMaterial \"gold\" \"string type\" \"conductor\" \"rgb reflectance\" [ 1 0.8 0 "
        "]\n"
        "MakeNamedMaterial \"leaf\" \"string type\" \"diffusetransmission\" "
        "\"texture transmittance\" \"c\"\n");
    CHECK_THROWS_WITH(load_text(text), Catch::Contains("test.pbrt:3:52: error: parameter \"rgb "
                                                       "reflectance\""));
    SceneDesc s = load_text(text, true);
    check_rgb(named(s, "gold").reflectance, 0.5f, 0.5f, 0.5f);
    CHECK(named(s, "gold").type == MLT_MAT_DIFFUSE);
    CHECK(named(s, "leaf").type == MLT_MAT_DIFFUSE);
    CHECK(has_warning(s, "test.pbrt:3:26: warning: MakeNamedMaterial \"gold\" cannot be rendered "
                         "as written"));
    CHECK(has_warning(s, "test.pbrt:4:26: warning: MakeNamedMaterial \"leaf\" cannot be rendered "
                         "as written"));
    CHECK(s.warnings.size() == 2);
}

TEST_CASE("diffusetransmission takes a textured reflectance", "[parser][textures]") {
    // Issue 13: living-room and living-room-2 of the public collection did not load.
    SceneDesc s = load_text(world(
        "Texture \"c\" \"spectrum\" \"checkerboard\" \"rgb tex1\" [ 0.1 0.2 0.3 ]\n"
        "MakeNamedMaterial \"leaf\" \"string type\" \"diffusetransmission\" "
        "\"texture reflectance\" \"c\" \"rgb transmittance\" [ 0.5 0.4 0.3 ]\n"));
    const Material& leaf = named(s, "leaf");
    CHECK(leaf.type == MLT_MAT_DIFFUSE_TRANSMISSION);
    CHECK(leaf.tex_reflectance == s.textures.spectrum_nodes.at("c") + 1);
    check_rgb(leaf.tint, 0.5f, 0.4f, 0.3f);
    CHECK(s.warnings.empty());
    CHECK_THROWS_WITH(
        load_text(world("Texture \"c\" \"spectrum\" \"checkerboard\"\n"
                        "Material \"diffusetransmission\" \"texture reflectance\" \"c\" "
                        "\"float scale\" 2\n")),
        Catch::Contains("\"float scale\"") &&
            Catch::Contains("is not supported with a textured reflectance"));
}

TEST_CASE("an edit can redefine a named material in place on a loaded scene", "[parser]") {
    // The parser state can be seeded from an existing SceneDesc (what edit files will need).
    SceneDesc s = load_text(world("MakeNamedMaterial \"Floor\" \"string type\" \"diffuse\"\n"
                                  "NamedMaterial \"Floor\"\n" +
                                  std::string(kTriangle)));
    const int floor = s.named_materials.at("Floor");
    const size_t count = s.materials.size();
    SceneParser edit(s, LoadOptions{});
    edit.enter_world();
    edit.allow_redefinitions(true);
    edit.parse_string("Texture \"c\" \"spectrum\" \"constant\" \"rgb value\" [ 0.1 0.2 0.3 ]\n"
                      "MakeNamedMaterial \"Floor\" \"string type\" \"diffuse\"\n"
                      "  \"texture reflectance\" \"c\"\n",
                      "edit.pbrt", "");
    edit.finish();
    CHECK(s.materials.size() == count);
    CHECK(s.named_materials.at("Floor") == floor);
    CHECK(s.meshes[0].material == floor);
    check_rgb(s.materials[floor].reflectance, 0.1f, 0.2f, 0.3f);
    CHECK(s.material_locs[floor].file == "edit.pbrt");

    // Without allow_redefinitions the same edit is an error naming the first definition.
    SceneParser strict(s, LoadOptions{});
    strict.enter_world();
    CHECK_THROWS_WITH(strict.parse_string("MakeNamedMaterial \"Floor\" \"string type\" "
                                          "\"interface\"\n",
                                          "edit.pbrt", ""),
                      Catch::Contains("edit.pbrt:1:19: error: named material \"Floor\" is defined "
                                      "twice (first at edit.pbrt:2:1)"));
}
