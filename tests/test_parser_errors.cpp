// test_parser_errors.cpp: a corpus of bad scenes, each with its message and exact location.
//
// Every case names the line and column of the token at fault, counted by hand from the text
// (columns are 1-based; "W\n" prefixes put the faulty directive on line 2).
#include "tests/support/scene_text.h"

#include <cstring>

using namespace mltedit;
using mltedit_test::load_text;
using mltedit_test::TempDir;

namespace {

struct BadScene {
    const char* text;
    const char* message; // a substring of what()
    int line, column;
};

#define W "WorldBegin\n"

const BadScene kCorpus[] = {
    // Lexer
    {W "Shape \"sphere", "unterminated string", 2, 7},
    {"Translate 1 2x 3", "malformed number '2x'", 1, 13},
    {"Translate 1 1.2.3 3", "malformed number '1.2.3'", 1, 13},
    {W "@", "unexpected character '@'", 2, 1},
    {"Translate 1e39 0 0", "out of range (not a finite 32-bit float)", 1, 11},
    {W "Shape \"sphere\" \"float radius\" [ nan ]", "nan is not allowed", 2, 33},
    {"Film \"rgb\" \"string filename\" \"a\\qb\"", "unknown escape sequence '\\q'", 1, 32},
    // Directives and structure
    {"Foo 1 2", "unknown directive 'Foo'", 1, 1},
    {"1 2 3", "expected a directive", 1, 1},
    {"TransformTimes 0 1", "TransformTimes is not supported by mltedit (no motion blur)", 1, 1},
    {"Shape \"sphere\"", "Shape is only allowed after WorldBegin", 1, 1},
    {W "Camera \"perspective\"", "Camera is not allowed after WorldBegin", 2, 1},
    {W "WorldBegin", "WorldBegin appears twice", 2, 1},
    {W "AttributeEnd", "AttributeEnd without a matching AttributeBegin", 2, 1},
    {W "AttributeBegin\n  Shape \"sphere\"\n", "AttributeBegin is never closed", 2, 1},
    {W "TransformBegin\nAttributeEnd", "does not match the TransformBegin at line 2, column 1", 3,
     1},
    // Object instancing
    {W "ObjectBegin \"a\"", "ObjectBegin \"a\" is never closed (missing ObjectEnd)", 2, 1},
    {W "ObjectBegin \"a\"\nObjectBegin \"b\"",
     "ObjectBegin inside the definition of object \"a\" (opened at line 2, column 1): object "
     "definitions cannot be nested",
     3, 1},
    {W "ObjectEnd", "ObjectEnd without a matching ObjectBegin", 2, 1},
    {W "AttributeBegin\nObjectEnd", "ObjectEnd without a matching ObjectBegin", 3, 1},
    {W "ObjectBegin \"a\"\nAttributeEnd", "AttributeEnd does not match the ObjectBegin at line 2",
     3, 1},
    {W "ObjectInstance \"ghost\"",
     "ObjectInstance names the unknown object \"ghost\" (defined objects: none)", 2, 16},
    {W "ObjectBegin \"a\"\nObjectEnd\nObjectInstance \"b\"",
     "unknown object \"b\" (defined objects: \"a\")", 4, 16},
    {W "ObjectBegin \"a\"\nObjectEnd\nObjectBegin \"a\"",
     "object \"a\" is defined twice (first at test.pbrt:2:1)", 4, 13},
    {W "ObjectBegin \"a\"\nObjectInstance \"a\"",
     "ObjectInstance inside the definition of object \"a\"", 3, 1},
    {W "ObjectBegin \"a\"\nAreaLightSource \"diffuse\"",
     "AreaLightSource inside the definition of object \"a\": area lights in object instances "
     "are not supported",
     3, 1},
    {W "AreaLightSource \"diffuse\"\nObjectBegin \"a\"\nShape \"sphere\"",
     "Shape inside the definition of object \"a\" with the AreaLightSource of test.pbrt:2:1 in "
     "force",
     4, 1},
    {W "ObjectBegin \"a\"\nShape \"sphere\"\nObjectEnd\nScale 1 2 1\nObjectInstance \"a\"",
     "its ObjectInstance has a non-uniform scale", 6, 1},
    {W "ObjectBegin \"a\"\nObjectEnd\nScale 0 1 1\nObjectInstance \"a\"",
     "the transform at ObjectInstance is singular", 5, 1},
    {"ObjectBegin \"a\"", "ObjectBegin is only allowed after WorldBegin", 1, 1},
    {"Include \"no/such/file.pbrt\"", "cannot open included file", 1, 9},
    // Only regular files: /dev/zero never ends, a directory reads as nothing (issue 13).
    {"Include \"/dev/zero\"", "cannot open included file '/dev/zero' (expected a readable "
                              "regular file)", 1, 9},
    {"Include \"/\"", "cannot open included file '/' (expected a readable regular file)", 1, 9},
    {"Rotate 30 0 0 0", "Rotate needs a non-zero axis", 1, 1},
    {"LookAt 1 1 1  1 1 1  0 1 0", "LookAt is degenerate", 1, 1},
    {"LookAt 1 2 3 4 5 6 7 8",
     "LookAt needs 9 numbers (eye, look-at point, up vector), found "
     "end of file",
     1, 23},
    {"Transform [ 1 0 0 0 1 ]", "Transform needs 16 numbers", 1, 23},
    {W "CoordSysTransform \"nowhere\"", "unknown coordinate system \"nowhere\"", 2, 19},
    {"Camera \"orthographic\"", "camera type \"orthographic\" is not supported", 1, 8},
    {"Camera \"perspective\" \"float fov\" 200", "must be below 180 degrees", 1, 22},
    {"ColorSpace \"aces2065-1\"", "ColorSpace \"aces2065-1\" is not supported", 1, 12},
    {"Film \"spectralgbuffer\"", "film type \"spectralgbuffer\" is not supported", 1, 6},
    // Parameter lists
    {"Film \"rgb\" \"floot xresolution\" 3", "unknown parameter type \"floot\"", 1, 12},
    {"Film \"rgb\" \"xresolution\" 3", "malformed parameter declaration", 1, 12},
    {"Film \"rgb\" \"integer xresolution\" [ 2.5 ]", "has a non-integer value 2.5", 1, 12},
    {"Film \"rgb\" \"integer xresolution\" [ 0 ]",
     "parameter \"integer xresolution\" of Film \"rgb\" must be positive (got 0)", 1, 12},
    {"Film \"rgb\" \"integer xresolution\" [ 64 ] \"integer xresolution\" 32",
     "parameter \"xresolution\" is given twice (first at line 1, column 12)", 1, 41},
    {"Film \"rgb\" \"float xresolution\" 64", "has type float, expected integer", 1, 12},
    {"Film \"rgb\" \"integer xresolution\" [ 1 2 ]", "needs 1 value, got 2", 1, 12},
    {"Film \"rgb\" \"integer xresolution\" [ ]", "has no values", 1, 12},
    {"Camera \"perspective\" \"float fov\" [ 45\nWorldBegin",
     "expected a value for parameter \"float fov\", found 'WorldBegin' (missing ']'?)", 2, 1},
    {"Film \"rgb\" \"string filename\" [ 3 ]", "expects strings, found number 3", 1, 32},
    {W "AreaLightSource \"diffuse\" \"bool twosided\" 1", "expects true or false", 2, 43},
    {W "Shape \"sphere\" \"float radius\" true", "does not take true or false", 2, 31},
    {W "Material \"diffuse\" \"rgb reflectance\" [ 0.5 0.5 ]", "needs exactly 3 values", 2, 20},
    {W "Shape \"sphere\" \"rgb radius\" [ 1 2 3 ]",
     "parameter \"rgb radius\" of Shape \"sphere\" has type rgb, expected float", 2, 16},
    // Shapes
    {W "Shape \"sphere\" \"float radius\" -1", "must be positive (got -1)", 2, 16},
    {W "Shape \"sphere\" \"float zmax\" 0.5", "partial spheres", 2, 1},
    {W "Scale 1 2 1\nShape \"sphere\"", "non-uniform scale", 3, 1},
    {W "Shape \"cone\"",
     "Shape \"cone\" is not supported (supported: trianglemesh, plymesh, "
     "objmesh, bilinearmesh, sphere, disk, cylinder)",
     2, 7},
    {W "Shape \"disk\" \"float innerradius\" 2", "must be below the radius 1 (got 2)", 2, 14},
    {W "Shape \"disk\" \"float phimax\" 0", "must lie in (0, 360] degrees (got 0)", 2, 14},
    {W "Shape \"cylinder\" \"float zmin\" 1 \"float zmax\" 1",
     "Shape \"cylinder\" needs zmin != zmax (both are 1)", 2, 1},
    {W "Shape \"cylinder\" \"float radius\" 0", "must be positive (got 0)", 2, 18},
    {W "Shape \"bilinearmesh\" \"integer indices\" [ 0 1 2 3 ]",
     "Shape \"bilinearmesh\" needs the parameter \"point3 P\"", 2, 1},
    {W "Shape \"bilinearmesh\" \"point3 P\" [ 0 0 0 1 0 0 0 1 0 ]",
     "needs \"integer indices\" (it has 3 vertices, not 4)", 2, 1},
    {W "Shape \"bilinearmesh\" \"point3 P\" [ 0 0 0 1 0 0 0 1 0 1 1 0 0 0 1 ] \"integer indices\" "
       "[ 0 1 2 ]",
     "needs a multiple of 4 values (p00 p10 p01 p11 per patch), got 3", 2, 67},
    {W "Shape \"bilinearmesh\" \"point3 P\" [ 0 0 0 1 0 0 0 1 0 1 1 0 ] \"integer indices\" [ 0 "
       "1 2 4 ]",
     "has index 4 (value 4 of 4) outside the 4 vertices", 2, 61},
    {W "Shape \"trianglemesh\" \"integer indices\" [ 0 1 2 ]", "needs the parameter \"point3 P\"",
     2, 1},
    {W "Shape \"trianglemesh\" \"point3 P\" [ 0 0 0 1 0 0 0 1 0 1 1 1 ]",
     "needs \"integer indices\"", 2, 1},
    {W "Shape \"trianglemesh\" \"point3 P\" [ 0 0 0 1 0 0 0 1 0 ] \"integer indices\" [ 0 1 5 ]",
     "has index 5 (value 3 of 3) outside the 3 vertices", 2, 55},
    {W "Shape \"trianglemesh\" \"point3 P\" [ 0 0 0 1 0 0 0 1 0 ] \"integer indices\" [ 0 1 ]",
     "needs a multiple of 3 values, got 2", 2, 55},
    {W "Shape \"trianglemesh\" \"point3 P\" [ 0 0 0 1 0 0 0 1 ]", "needs a multiple of 3 values", 2,
     22},
    {W "Shape \"trianglemesh\" \"point3 P\" [ 0 0 0 1 0 0 0 1 0 ] \"normal N\" [ 0 0 1 ]",
     "has 1 normals for 3 vertices", 2, 55},
    {W "Shape \"trianglemesh\" \"point3 P\" [ 0 0 0 1 0 0 0 1 0 ] \"point2 uv\" [ 0 0 1 1 ]",
     "has 2 coordinates for 3 vertices", 2, 55},
    {W "Shape \"plymesh\" \"string filename\" \"missing.ply\"", "missing.ply' does not exist", 2,
     17},
    {W "Shape \"plymesh\"", "needs the parameter \"string filename\"", 2, 1},
    {W "Scale 0 1 1\nShape \"trianglemesh\" \"point3 P\" [ 0 0 0 1 0 0 0 1 0 ]",
     "the current transform is singular", 3, 1},
    // Materials and textures
    {W "Material \"hair\"",
     "material type \"hair\" (Material "
     "\"hair\") is not supported; supported: diffuse, coateddiffuse, "
     "conductor, coatedconductor, dielectric, thindielectric, diffusetransmission, mix, interface",
     2, 10},
    {W "MakeNamedMaterial \"m\" \"string type\" \"measured\"", "material type \"measured\"", 2, 23},
    {W "MakeNamedMaterial \"m\" \"rgb reflectance\" [ 1 1 1 ]",
     "MakeNamedMaterial \"m\" needs the parameter \"string type\"", 2, 1},
    {W
     "MakeNamedMaterial \"m\" \"string type\" \"diffuse\"\nMakeNamedMaterial \"m\" \"string type\" "
     "\"diffuse\"",
     "named material \"m\" is defined twice (first at test.pbrt:2:1)", 3, 19},
    {W "NamedMaterial \"ghost\"", "unknown named material \"ghost\"", 2, 15},
    {W "Material \"diffuse\" \"rgb reflectance\" [ 0.5 -0.1 0.5 ]",
     "must not be negative (got 0.5 -0.1 0.5)", 2, 20},
    {W "Material \"dielectric\" \"float eta\" 0", "must be positive (got 0)", 2, 23},
    {W "Material \"conductor\" \"float roughness\" -0.1", "must not be negative (got -0.1)", 2, 22},
    {W "Material \"conductor\" \"rgb reflectance\" [ 1 1 1 ]",
     "is not supported (pbrt-v4's "
     "artist-friendly conductor)",
     2, 22},
    {W "Material \"conductor\" \"spectrum eta\" \"metal-Xx-eta\"",
     "names the spectrum \"metal-Xx-eta\", which mltedit does not know", 2, 22},
    {W "Material \"diffuse\" \"spectrum reflectance\" \"metal-Cu-eta\"",
     "which is not a "
     "reflectance",
     2, 20},
    {W "Material \"diffuse\" \"texture reflectance\" \"nope\"",
     "names the texture \"nope\", which is not a defined spectrum texture", 2, 20},
    {W "Texture \"t\" \"float\" \"fbm\"", "texture class \"fbm\" is not supported", 2, 21},
    {W "Texture \"t\" \"float\" \"imagemap\"", "needs the parameter \"string filename\"", 2, 21},
    {W "Texture \"t\" \"vector\" \"constant\"", "texture type \"vector\" is not supported", 2, 13},
    {W "Texture \"t\" \"float\" \"constant\" \"float value\" -1\n"
       "Material \"conductor\" \"texture roughness\" \"t\"",
     "uses texture \"t\" with value -1 -1 -1, which must be non-negative", 3, 22},
    // Lights and media
    {W "AreaLightSource \"diffuse\" \"rgb L\" [ 1 -1 1 ]", "must not be negative (got 1 -1 1)", 2,
     27},
    {W "AreaLightSource \"spot\"", "AreaLightSource \"spot\" is not supported", 2, 17},
    {W "LightSource \"projection\"",
     "LightSource \"projection\" is not supported (it needs an image of the emitted intensity", 2,
     13},
    {W "LightSource \"spot\" \"float coneangle\" 200", "must lie in (0, 180] degrees (got 200)", 2,
     20},
    {W "LightSource \"spot\" \"float conedelta\" 40",
     "must lie in [0, coneangle = 30] degrees (got 40)", 2, 20},
    {W "LightSource \"spot\" \"point3 from\" [ 1 1 1 ] \"point3 to\" [ 1 1 1 ]",
     "LightSource \"spot\" needs \"from\" and \"to\" to differ", 2, 1},
    {W "Scale 1 2 1\nLightSource \"spot\"", "LightSource \"spot\" under a non-uniform scale", 3, 1},
    {W "LightSource \"goniometric\"", "LightSource \"goniometric\" is not supported", 2, 13},
    {W "LightSource \"infinite\" \"string filename\" \"sky.exr\"",
     "the environment map 'sky.exr' does not exist", 2, 24},
    {W "LightSource \"infinite\" \"string filename\" \"sky.jpg\" \"rgb L\" [ 1 1 1 ]",
     "parameter \"rgb L\" of LightSource \"infinite\" cannot be given together with \"string "
     "filename\"",
     2, 52},
    {W "LightSource \"point\" \"float scale\" -2", "must not be negative (got -2)", 2, 21},
    {W "LightSource \"distant\" \"point3 from\" [ 1 1 1 ] \"point3 to\" [ 1 1 1 ]",
     "needs \"from\" and \"to\" to differ", 2, 1},
    {W "LightSource \"point\" \"blackbody I\" [ -5 ]", "needs a positive temperature", 2, 21},
    {W "Material \"diffuse\" \"blackbody reflectance\" [ 3000 ]", "cannot be a blackbody", 2, 20},
    {W "MakeNamedMedium \"fog\" \"string type\" \"homogeneous\"",
     "participating media are not "
     "supported",
     2, 1},
    {W "MediumInterface \"fog\" \"\"", "participating media are not supported", 2, 1},
    {W "MediumInterface \"\" \"fog\"", "MediumInterface: participating media are not supported", 2,
     1},
    {W "Shape \"sphere\" \"string interior\" \"fog\"",
     "parameter \"string interior\" of Shape \"sphere\": participating media are not supported", 2,
     16},
    {"Camera \"perspective\" \"string medium\" \"fog\"",
     "parameter \"string medium\" of Camera \"perspective\": participating media are not "
     "supported",
     1, 22},
};

} // namespace

TEST_CASE("each bad scene fails with its message at its line and column", "[parser][errors]") {
    REQUIRE(sizeof(kCorpus) / sizeof(kCorpus[0]) >= 25);
    for (const BadScene& bad : kCorpus) {
        INFO("scene:\n" << bad.text);
        bool threw = false;
        try {
            load_text(bad.text);
        } catch (const SceneError& e) {
            threw = true;
            std::string what = e.what();
            INFO("what(): " << what);
            CHECK(e.loc.file == "test.pbrt");
            CHECK(e.loc.line == bad.line);
            CHECK(e.loc.column == bad.column);
            std::string prefix = "test.pbrt:" + std::to_string(bad.line) + ":" +
                                 std::to_string(bad.column) + ": error: ";
            CHECK(what.rfind(prefix, 0) == 0);
            CHECK(what.find(bad.message) != std::string::npos);
        }
        CHECK(threw);
    }
}

TEST_CASE("errors inside included files name the included file", "[parser][errors]") {
    TempDir dir;
    dir.write("inc/bad.pbrt", "# comment line\n  Shape \"cone\"\n");
    std::string main = dir.write("main.pbrt", "WorldBegin\nInclude \"inc/bad.pbrt\"\n");
    try {
        load_scene(main);
        FAIL("expected a SceneError");
    } catch (const SceneError& e) {
        CHECK(e.loc.file == dir.file("inc/bad.pbrt"));
        CHECK(e.loc.line == 2);
        CHECK(e.loc.column == 9);
        CHECK(std::string(e.what()).find("Shape \"cone\" is not supported") != std::string::npos);
    }
    CHECK_THROWS_AS(load_scene(dir.file("absent.pbrt")), SceneError);

    // A file including itself stops with an error, not a stack overflow.
    std::string loop = dir.write("loop.pbrt", "Include \"loop.pbrt\"\n");
    CHECK_THROWS_WITH(load_scene(loop), Catch::Contains("files deep"));
}

TEST_CASE("truncated scenes never crash: they load or throw SceneError", "[parser][errors]") {
    std::string full = "Film \"rgb\" \"integer xresolution\" [ 16 ] \"string filename\" \"a\"\n"
                       "LookAt 0 0 -5 0 0 0 0 1 0\nCamera \"perspective\" \"float fov\" 40\n"
                       "WorldBegin\nAttributeBegin\n"
                       "AreaLightSource \"diffuse\" \"blackbody L\" [ 5000 ]\n"
                       "Translate 1 2 3 Rotate 10 0 1 0\n"
                       "Shape \"trianglemesh\" \"point3 P\" [ 0 0 0 1 0 0 0 1 0 ] "
                       "\"integer indices\" [ 0 1 2 ] \"point2 uv\" [ 0 0 1 0 0 1 ]\n"
                       "AttributeEnd\nTexture \"t\" \"spectrum\" \"constant\" \"rgb value\" [ "
                       ".5 .5 .5 ]\n"
                       "MakeNamedMaterial \"m\" \"string type\" \"conductor\" \"spectrum eta\" "
                       "\"metal-Ag-eta\" \"float roughness\" 0.1\n"
                       "NamedMaterial \"m\"\nShape \"sphere\" \"float radius\" 2\n";
    REQUIRE_NOTHROW(load_text(full));
    int loaded = 0, failed = 0;
    for (size_t cut = 0; cut < full.size(); ++cut) {
        try {
            load_text(full.substr(0, cut));
            ++loaded;
        } catch (const SceneError&) {
            ++failed;
        }
    }
    // Both outcomes occur (a cut between directives loads); no other exception escaped.
    CHECK(loaded > 0);
    CHECK(failed > 0);
}
