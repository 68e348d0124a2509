// test_edit.cpp: edit files and second scene files turning scene S into scene T (meshio/edit.h).
#include "meshio/edit.h"
#include "tests/support/scene_text.h"

#include <cmath>
#include <cstring>
#include <filesystem>

using namespace mltedit;
using mltedit_test::TempDir;

namespace {

const std::string kCornell = std::string(MLTEDIT_SOURCE_DIR) + "/scenes/cornell-box/scene.pbrt";
const std::string kCornellEdits = std::string(MLTEDIT_SOURCE_DIR) + "/scenes/cornell-box/edits/";
const char* kCornellNames =
    "LeftWall, RightWall, Floor, Ceiling, BackWall, ShortBox, TallBox, Light";

const Material& named(const SceneDesc& s, const std::string& name) {
    return s.materials.at(s.named_materials.at(name));
}

bool has_warning(const SceneDesc& s, const std::string& text) {
    for (const std::string& w : s.warnings)
        if (w.find(text) != std::string::npos) return true;
    return false;
}

// The message of the SceneError apply_edit throws; fails the test when it does not throw.
std::string edit_error(const SceneDesc& s, const std::string& path) {
    try {
        apply_edit(s, path);
    } catch (const SceneError& e) {
        return e.what();
    }
    FAIL("apply_edit(" << path << ") did not throw");
    return "";
}

// "path:line:column: error: " - the start of a SceneError at that place.
std::string at(const std::string& path, int line, int column) {
    return path + ":" + std::to_string(line) + ":" + std::to_string(column) + ": error: ";
}

// A small scene with a mesh, a sphere, an emitting sphere, a point light and a texture; each
// part can be replaced to make a T that differs in one respect.
struct SmallScene {
    std::string film = "16"; // x resolution
    std::string camera = "LookAt 0 0 -5  0 0 0  0 1 0\n";
    std::string fov = "45";
    std::string light = "LightSource \"point\" \"rgb I\" [ 1 1 1 ] \"point3 from\" [ 0 2 0 ]\n";
    std::string materials =
        "MakeNamedMaterial \"A\" \"string type\" \"diffuse\" \"rgb reflectance\" [ 0.5 0.5 0.5 ]\n"
        "MakeNamedMaterial \"B\" \"string type\" \"conductor\" \"float roughness\" [ 0.2 ]\n";
    std::string triangle = "0 0 0  1 0 0  0 1 0";
    std::string sphere_material = "B";
    std::string emission = "4 4 4";

    std::string text() const {
        return "Film \"rgb\" \"integer xresolution\" [ " + film +
               " ] \"integer yresolution\" [ 16 ]\n" + camera +
               "Camera \"perspective\" \"float fov\" [ " + fov + " ]\nWorldBegin\n" + light +
               "Texture \"grey\" \"spectrum\" \"constant\" \"rgb value\" [ 0.3 0.3 0.3 ]\n" +
               materials + "NamedMaterial \"A\"\nShape \"trianglemesh\" \"point3 P\" [ " +
               triangle + " ] \"integer indices\" [ 0 1 2 ]\nNamedMaterial \"" + sphere_material +
               "\"\nShape \"sphere\" \"float radius\" [ 0.5 ]\nAttributeBegin\n"
               "  AreaLightSource \"diffuse\" \"rgb L\" [ " +
               emission +
               " ]\n  Translate 0 3 0\n  Shape \"sphere\" \"float radius\" [ 0.25 ]\n"
               "AttributeEnd\n";
    }
};

} // namespace

TEST_CASE("bundled Cornell box edits change exactly the material they name", "[edit]") {
    const SceneDesc s = load_scene(kCornell);
    REQUIRE(s.named_materials.size() == 8);

    SceneDesc gold = apply_edit(s, kCornellEdits + "tallbox-gold.pbrt");
    CHECK(edited_material_names(s, gold) == std::vector<std::string>{"TallBox"});
    CHECK(named(gold, "TallBox").type == MLT_MAT_CONDUCTOR);
    CHECK(named(gold, "TallBox").alpha_x == Approx(std::sqrt(0.1f)));
    CHECK(named(gold, "TallBox").cond_k[0] > 3.0f); // gold's k, not the default copper's

    SceneDesc glass = apply_edit(s, kCornellEdits + "shortbox-glass.pbrt");
    CHECK(edited_material_names(s, glass) == std::vector<std::string>{"ShortBox"});
    CHECK(named(glass, "ShortBox").type == MLT_MAT_DIELECTRIC);
    CHECK(named(glass, "ShortBox").eta == 1.5f);
    CHECK(named(glass, "ShortBox").alpha_x == 0);

    SceneDesc blue = apply_edit(s, kCornellEdits + "leftwall-blue.pbrt");
    CHECK(edited_material_names(s, blue) == std::vector<std::string>{"LeftWall"});
    CHECK(named(blue, "LeftWall").type == MLT_MAT_DIFFUSE);
    CHECK(named(blue, "LeftWall").reflectance[2] > named(blue, "LeftWall").reflectance[0]);

    SceneDesc mirror = apply_edit(s, kCornellEdits + "floor-mirror.pbrt");
    CHECK(edited_material_names(s, mirror) == std::vector<std::string>{"Floor"});
    CHECK(named(mirror, "Floor").type == MLT_MAT_CONDUCTOR);
    CHECK(named(mirror, "Floor").alpha_x < MLT_SMOOTH_ALPHA); // a delta lobe

    SceneDesc same = apply_edit(s, kCornellEdits + "no-change.pbrt");
    CHECK(edited_material_names(s, same).empty());
    CHECK(same.warnings.empty());

    // Indices are kept: T's geometry is S's, shape by shape.
    REQUIRE(gold.meshes.size() == s.meshes.size());
    for (size_t k = 0; k < s.meshes.size(); ++k)
        CHECK(gold.meshes[k].material == s.meshes[k].material);
    CHECK(gold.material_names == s.material_names);
}

TEST_CASE("an empty edit file and one with blocks and comments are valid", "[edit]") {
    const SceneDesc s = load_scene(kCornell);
    TempDir dir;
    SceneDesc t = apply_edit(s, dir.write("empty.pbrt", "# nothing\n"));
    CHECK(edited_material_names(s, t).empty());

    t = apply_edit(s, dir.write("block.pbrt", "AttributeBegin # a comment\n"
                                              "  MakeNamedMaterial \"Ceiling\" \"string type\" "
                                              "\"diffuse\" \"float reflectance\" 0.2\n"
                                              "AttributeEnd\n"));
    CHECK(edited_material_names(s, t) == std::vector<std::string>{"Ceiling"});

    CHECK_THAT(edit_error(s, dir.file("absent.pbrt")), Catch::Contains("cannot open edit file"));

    std::string open = dir.write("open.pbrt", "AttributeBegin\n");
    CHECK_THAT(edit_error(s, open),
               Catch::StartsWith(at(open, 1, 1)) && Catch::Contains("never closed"));
}

TEST_CASE("an unknown material is refused at its directive, listing the scene's names", "[edit]") {
    const SceneDesc s = load_scene(kCornell);
    TempDir dir;
    std::string path = dir.write("typo.pbrt", "# Tall box, misspelt.\n"
                                              "MakeNamedMaterial \"TallBox\" \"string type\" "
                                              "\"diffuse\"\n"
                                              "  MakeNamedMaterial \"Tallbox\"\n"
                                              "    \"string type\" [ \"diffuse\" ]\n");
    std::string message = edit_error(s, path);
    CHECK_THAT(message, Catch::StartsWith(at(path, 3, 3) + "MakeNamedMaterial \"Tallbox\""));
    CHECK_THAT(message, Catch::Contains(kCornellNames));
}

TEST_CASE("directives other than MakeNamedMaterial and Texture are refused", "[edit]") {
    const SceneDesc s = load_scene(kCornell);
    TempDir dir;
    const char* directives[] = {
        "Shape \"sphere\"", "LightSource \"point\"",   "Camera \"perspective\"",
        "Translate 1 0 0",  "NamedMaterial \"Floor\"", "Material \"diffuse\"",
        "WorldBegin",       "Include \"other.pbrt\"",  "TransformBegin",
    };
    for (const char* d : directives) {
        std::string path = dir.write("bad.pbrt", "MakeNamedMaterial \"Floor\" \"string type\" "
                                                 "\"diffuse\"\n\n    " +
                                                     std::string(d) + "\n");
        std::string name = std::string(d).substr(0, std::string(d).find(' '));
        INFO(d);
        CHECK_THAT(edit_error(s, path),
                   Catch::StartsWith(at(path, 3, 5) + "'" + name + "' is not allowed") &&
                       Catch::Contains("may only hold MakeNamedMaterial and Texture"));
    }
}

TEST_CASE("syntax errors, NaN and wrong parameter types report the edit file's location",
          "[edit]") {
    const SceneDesc s = load_scene(kCornell);
    TempDir dir;
    const std::string head = "MakeNamedMaterial \"Floor\" \"string type\" \"diffuse\"\n";

    std::string line = "  \"rgb reflectance\" [ 0.1 0.2 0.3 }";
    std::string path = dir.write("brace.pbrt", head + line + "\n");
    CHECK_THAT(edit_error(s, path), Catch::StartsWith(at(path, 2, int(line.find('}')) + 1)) &&
                                        Catch::Contains("unexpected character '}'"));

    path = dir.write("quote.pbrt", head + "  \"rgb reflectance [ 0.1 0.2 0.3 ]\n");
    CHECK_THAT(edit_error(s, path),
               Catch::StartsWith(at(path, 2, 3)) && Catch::Contains("unterminated string"));

    line = "  \"rgb reflectance\" [ 0.1 nan 0.3 ]";
    path = dir.write("nan.pbrt", head + line + "\n");
    CHECK_THAT(edit_error(s, path), Catch::StartsWith(at(path, 2, int(line.find("nan")) + 1)) &&
                                        Catch::Contains("nan is not allowed"));

    // A string where a colour is expected: the material's own check, at the parameter.
    path = dir.write("string.pbrt", head + "  \"string reflectance\" [ \"blue\" ]\n");
    CHECK_THAT(edit_error(s, path),
               Catch::StartsWith(at(path, 2, 3)) && Catch::Contains("string reflectance"));
    // A word where numbers are expected: the parameter list's check.
    line = "  \"float roughness\" [ \"rough\" ]";
    path = dir.write("word.pbrt",
                     "MakeNamedMaterial \"Floor\" \"string type\" \"conductor\"\n" + line + "\n");
    CHECK_THAT(edit_error(s, path),
               Catch::StartsWith(at(path, 2, int(line.find("\"rough\"")) + 1)) &&
                   Catch::Contains("expects numbers"));
}

TEST_CASE("bump, normal and displacement maps are refused", "[edit]") {
    const SceneDesc s = load_scene(kCornell);
    TempDir dir;
    for (const char* decl : {"\"texture displacement\" \"bumps\"", "\"string normalmap\" \"n.png\"",
                             "\"texture bumpmap\" \"bumps\""}) {
        INFO(decl);
        std::string path = dir.write("bump.pbrt", "MakeNamedMaterial \"Floor\"\n"
                                                  "  \"string type\" \"diffuse\"\n  " +
                                                      std::string(decl) + "\n");
        CHECK_THAT(edit_error(s, path),
                   Catch::StartsWith(at(path, 3, 3)) && Catch::Contains("changes the geometry"));
    }
}

TEST_CASE("a material redefined twice: the later definition wins, with a warning", "[edit]") {
    const SceneDesc s = load_scene(kCornell);
    TempDir dir;
    std::string path =
        dir.write("twice.pbrt", "MakeNamedMaterial \"Floor\" \"string type\" \"diffuse\" "
                                "\"float reflectance\" 0.1\n"
                                "MakeNamedMaterial \"Floor\" \"string type\" \"diffuse\" "
                                "\"float reflectance\" 0.3\n");
    SceneDesc t = apply_edit(s, path);
    CHECK(named(t, "Floor").reflectance[0] == 0.3f);
    CHECK(has_warning(t, path + ":2:1: warning: material \"Floor\" is redefined twice"));
    CHECK(edited_material_names(s, t) == std::vector<std::string>{"Floor"});
}

TEST_CASE("textures: defined in the edit file, or kept from the scene", "[edit]") {
    TempDir dir;
    const SceneDesc s = load_scene(dir.write("s.pbrt", SmallScene().text()));
    REQUIRE(s.textures.spectra.count("grey"));

    std::string path =
        dir.write("tex.pbrt", "Texture \"blue\" \"spectrum\" \"constant\" \"rgb value\" "
                              "[ 0.1 0.2 0.9 ]\n"
                              "Texture \"rough\" \"float\" \"constant\" \"float value\" 0.25\n"
                              "MakeNamedMaterial \"A\" \"string type\" \"diffuse\" "
                              "\"texture reflectance\" \"blue\"\n"
                              "MakeNamedMaterial \"B\" \"string type\" \"conductor\" "
                              "\"texture roughness\" \"rough\"\n");
    SceneDesc t = apply_edit(s, path);
    CHECK(named(t, "A").reflectance[2] == 0.9f);
    CHECK(named(t, "B").alpha_x == 0.5f); // sqrt(0.25)
    CHECK(t.textures.spectra.count("blue"));
    CHECK(edited_material_names(s, t) == std::vector<std::string>{"A", "B"});

    // S's own texture, used by a new definition.
    path = dir.write("scene-tex.pbrt", "MakeNamedMaterial \"A\" \"string type\" \"diffuse\" "
                                       "\"texture reflectance\" \"grey\"\n");
    t = apply_edit(s, path);
    CHECK(named(t, "A").reflectance[0] == 0.3f);

    // Redefining S's texture only affects the materials the edit redefines after it.
    path = dir.write("redefine.pbrt",
                     "Texture \"grey\" \"spectrum\" \"constant\" \"rgb value\" [ 0.6 0.6 0.6 ]\n"
                     "MakeNamedMaterial \"A\" \"string type\" \"diffuse\" "
                     "\"texture reflectance\" \"grey\"\n");
    t = apply_edit(s, path);
    CHECK(named(t, "A").reflectance[0] == 0.6f);
    CHECK(has_warning(t, path + ":1:1: warning: texture \"grey\" redefines the one of the scene"));

    // An undefined texture is the material's error, at the edit file's parameter.
    path = dir.write("no-tex.pbrt", "MakeNamedMaterial \"A\" \"string type\" \"diffuse\"\n"
                                    "  \"texture reflectance\" \"nowhere\"\n");
    CHECK_THAT(edit_error(s, path),
               Catch::StartsWith(at(path, 2, 3)) && Catch::Contains("\"nowhere\""));
}

TEST_CASE("a second scene file with the same geometry: materials matched by name", "[edit]") {
    TempDir dir;
    SmallScene parts;
    const SceneDesc s = load_scene(dir.write("s.pbrt", parts.text()));

    // B first, with a new roughness; A unchanged; an extra material no shape uses.
    parts.materials =
        "MakeNamedMaterial \"B\" \"string type\" \"conductor\" \"float roughness\" [ 0.36 ]\n"
        "MakeNamedMaterial \"Spare\" \"string type\" \"diffuse\"\n"
        "MakeNamedMaterial \"A\" \"string type\" \"diffuse\" \"rgb reflectance\" [ 0.5 0.5 0.5 ]\n";
    std::string path = dir.write("t.pbrt", parts.text());
    SceneDesc t = apply_edit(s, path);
    CHECK(t.material_names == s.material_names);
    CHECK(t.materials.size() == s.materials.size());
    CHECK(edited_material_names(s, t) == std::vector<std::string>{"B"});
    CHECK(named(t, "B").alpha_x == Approx(0.6f));
    CHECK(std::memcmp(&named(t, "A"), &named(s, "A"), sizeof(Material)) == 0);
    CHECK(has_warning(t, "material \"Spare\" is not in S and no shape uses it"));
    CHECK(t.meshes.size() == s.meshes.size());
    CHECK(t.spheres[0].material == s.spheres[0].material);

    // The same file again: nothing edited.
    CHECK(edited_material_names(s, apply_edit(s, dir.write("same.pbrt", SmallScene().text())))
              .empty());
}

TEST_CASE("a second scene file that differs in more than materials is refused", "[edit]") {
    TempDir dir;
    const SceneDesc s = load_scene(dir.write("s.pbrt", SmallScene().text()));
    auto refused = [&](const SmallScene& parts) {
        return edit_error(s, dir.write("t.pbrt", parts.text()));
    };

    SmallScene moved_vertex;
    moved_vertex.triangle = "0 0 0  1 0.5 0  0 1 0";
    CHECK_THAT(refused(moved_vertex), Catch::Contains("vertex 1 of T's mesh 0 is (1 0.5 0)"));

    SmallScene more_vertices;
    more_vertices.triangle = "0 0 0  1 0 0  0 1 0  1 1 0";
    CHECK_THAT(refused(more_vertices),
               Catch::Contains("T's mesh 0 has 4 vertices, S's mesh 0 (" + s.path) &&
                   Catch::Contains(") has 3"));

    SmallScene camera;
    camera.camera = "LookAt 0 1 -5  0 0 0  0 1 0\n";
    CHECK_THAT(refused(camera), Catch::Contains("T's camera is at (0 1 -5)"));

    SmallScene turned;
    turned.camera = "LookAt 0 0 -5  0 0 0  1 1 0\n"; // rolled about the view axis
    CHECK_THAT(refused(turned), Catch::Contains("T's camera is oriented differently"));

    SmallScene zoomed;
    zoomed.fov = "30";
    CHECK_THAT(refused(zoomed), Catch::Contains("T's camera has a field of view of 30 degrees"));

    SmallScene film;
    film.film = "32";
    CHECK_THAT(refused(film), Catch::Contains("T's film is 32x16 pixels, S's is 16x16"));

    SmallScene light;
    light.light = "LightSource \"point\" \"rgb I\" [ 2 1 1 ] \"point3 from\" [ 0 2 0 ]\n";
    CHECK_THAT(refused(light), Catch::Contains("T's light 0 has L = (2 1 1)"));

    SmallScene no_light;
    no_light.light = "";
    CHECK_THAT(refused(no_light), Catch::Contains("T has 0 lights (LightSource), S has 1"));

    SmallScene emission;
    emission.emission = "4 4 5";
    CHECK_THAT(refused(emission), Catch::Contains("T's sphere 1 emits L = (4 4 5)"));

    SmallScene assignment;
    assignment.sphere_material = "A";
    CHECK_THAT(refused(assignment),
               Catch::Contains("T's sphere 0 uses material \"A\", S's sphere 0") &&
                   Catch::Contains("uses material \"B\""));

    SmallScene missing;
    missing.materials =
        "MakeNamedMaterial \"A\" \"string type\" \"diffuse\" \"rgb reflectance\" [ 0.5 0.5 0.5 ]\n"
        "MakeNamedMaterial \"C\" \"string type\" \"conductor\"\n";
    missing.sphere_material = "C";
    CHECK_THAT(refused(missing), Catch::Contains("T defines no material named \"B\""));

    SmallScene bump;
    bump.materials += "MakeNamedMaterial \"Bumpy\" \"string type\" \"diffuse\" "
                      "\"string normalmap\" \"n.png\"\n";
    CHECK_THAT(refused(bump),
               Catch::Contains("string normalmap") && Catch::Contains("changes the geometry"));
}

TEST_CASE("anonymous materials are matched by order and named by index", "[edit]") {
    TempDir dir;
    auto scene = [](const char* reflectance) {
        return std::string("WorldBegin\nMaterial \"diffuse\" \"float reflectance\" ") +
               reflectance + "\nShape \"sphere\"\n";
    };
    const SceneDesc s = load_scene(dir.write("s.pbrt", scene("0.5")));
    SceneDesc t = apply_edit(s, dir.write("t.pbrt", scene("0.7")));
    CHECK(edited_material_names(s, t) == std::vector<std::string>{"#0"});
    CHECK(t.materials[0].reflectance[0] == 0.7f);
}

TEST_CASE("veach-mis edit: the Glossy plate becomes rougher", "[edit]") {
    const std::string scene = std::string(MLTEDIT_SHARED_SCENES) + "/veach-mis/scene-v4.pbrt";
    if (!std::filesystem::exists(scene)) {
        WARN("skipped: " << scene << " is absent");
        return;
    }
    const SceneDesc s = load_scene(scene);
    SceneDesc t =
        apply_edit(s, std::string(MLTEDIT_SOURCE_DIR) + "/scenes/veach-mis/edit-glossy-rough.pbrt");
    CHECK(edited_material_names(s, t) == std::vector<std::string>{"Glossy"});
    CHECK(named(s, "Glossy").alpha_x == 0.05f);
    CHECK(named(t, "Glossy").alpha_x == 0.2f);
    CHECK(named(t, "Glossy").alpha_y == 0.2f);
    CHECK(std::memcmp(named(t, "Glossy").cond_eta, named(s, "Glossy").cond_eta,
                      sizeof(float) * 4) == 0);
}
