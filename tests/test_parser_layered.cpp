// test_parser_layered.cpp: the layered and composite materials (coateddiffuse, plastic, substrate,
// coatedconductor, thindielectric, diffusetransmission, mix) and their errors (split from
// test_parser_materials.cpp).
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

// The error message of loading `text`; fails the test when it loads.
std::string load_error(const std::string& text) {
    try {
        load_text(text);
    } catch (const SceneError& e) {
        return e.what();
    }
    FAIL("the scene loaded");
    return "";
}

} // namespace

TEST_CASE("coateddiffuse, plastic and substrate", "[parser]") {
    SceneDesc s = load_text(world(
        "MakeNamedMaterial \"d\" \"string type\" \"coateddiffuse\"\n"
        "MakeNamedMaterial \"p\" \"string type\" \"coateddiffuse\" \"rgb reflectance\" [ 0.2 0.3 "
        "0.4 ]\n"
        "  \"float uroughness\" 0.04 \"float vroughness\" 0.09 \"float eta\" 1.33\n"
        "  \"float thickness\" 0.1 \"integer maxdepth\" 4 \"integer nsamples\" 2 \"float g\" 0.2\n"
        "MakeNamedMaterial \"raw\" \"string type\" \"coateddiffuse\" \"float roughness\" 0.1\n"
        "  \"bool remaproughness\" false\n"
        "MakeNamedMaterial \"v3\" \"string type\" \"plastic\"\n"
        "MakeNamedMaterial \"v3b\" \"string type\" \"plastic\" \"rgb Kd\" [ 0.1 0.2 0.3 ] \"rgb "
        "Ks\" "
        "[ 0.5 0.5 0.5 ] \"float roughness\" 0.25\n"
        "MakeNamedMaterial \"sub\" \"string type\" \"substrate\" \"rgb Ks\" [ 0.04 0.02 0.04 ]\n"));
    const Material& d = named(s, "d");
    CHECK(d.type == MLT_MAT_COATED_DIFFUSE);
    check_rgb(d.reflectance, 0.5f, 0.5f, 0.5f);
    check_rgb(d.tint, 1, 1, 1);
    CHECK(d.eta == 1.5f);
    CHECK(d.alpha_x == 0);
    CHECK(d.coat_re == fr_dielectric_hemispherical(1.5f));
    const Material& p = named(s, "p");
    check_rgb(p.reflectance, 0.2f, 0.3f, 0.4f);
    CHECK(p.alpha_x == Approx(0.2f).epsilon(1e-6)); // sqrt: pbrt-v4's RoughnessToAlpha
    CHECK(p.alpha_y == Approx(0.3f).epsilon(1e-6));
    CHECK(p.eta == Approx(1.33f).epsilon(1e-6));
    CHECK(named(s, "raw").alpha_x == Approx(0.1f).epsilon(1e-6));
    const Material& v3 = named(s, "v3");
    CHECK(v3.type == MLT_MAT_COATED_DIFFUSE);
    check_rgb(v3.reflectance, 0.25f, 0.25f, 0.25f);
    check_rgb(v3.tint, 0.25f, 0.25f, 0.25f);
    CHECK(v3.alpha_x == Approx(std::sqrt(0.1f)).epsilon(1e-6));
    CHECK(v3.eta == 1.5f);
    check_rgb(named(s, "v3b").reflectance, 0.1f, 0.2f, 0.3f);
    check_rgb(named(s, "v3b").tint, 0.5f, 0.5f, 0.5f);
    CHECK(named(s, "v3b").alpha_y == Approx(0.5f).epsilon(1e-6));
    // Substrate: R0 = max(Ks) = 0.04 is eta 1.5, tinted by Ks / max(Ks).
    const Material& sub = named(s, "sub");
    CHECK(sub.type == MLT_MAT_COATED_DIFFUSE);
    check_rgb(sub.reflectance, 0.5f, 0.5f, 0.5f);
    CHECK(sub.eta == Approx(1.5f).epsilon(1e-5));
    check_rgb(sub.tint, 1, 0.5f, 1);
    CHECK(sub.alpha_x == Approx(std::sqrt(0.1f)).epsilon(1e-6));
    CHECK(s.warnings.empty());
}

TEST_CASE("coatedconductor: interface and conductor parameters, artist reflectance", "[parser]") {
    SceneDesc s = load_text(world(
        "MakeNamedMaterial \"d\" \"string type\" \"coatedconductor\"\n"
        "MakeNamedMaterial \"au\" \"string type\" \"coatedconductor\" \"float "
        "interface.roughness\" "
        "0.01\n"
        "  \"float interface.eta\" 1.4 \"spectrum conductor.eta\" \"metal-Au-eta\"\n"
        "  \"spectrum conductor.k\" \"metal-Au-k\" \"float conductor.uroughness\" 0.16\n"
        "  \"float conductor.vroughness\" 0.25\n"
        "MakeNamedMaterial \"r\" \"string type\" \"coatedconductor\" \"rgb reflectance\" [ 0.5 0.5 "
        "0.5 ]\n"));
    const Material& d = named(s, "d");
    CHECK(d.type == MLT_MAT_COATED_CONDUCTOR);
    CHECK(d.eta == 1.5f);
    CHECK(d.alpha_x == 0);
    CHECK(d.base_alpha_x == 0);
    check_rgb_6(d.cond_eta, 0.200438f, 0.924033f, 1.102212f); // copper
    const Material& au = named(s, "au");
    CHECK(au.eta == Approx(1.4f).epsilon(1e-6));
    CHECK(au.alpha_x == Approx(0.1f).epsilon(1e-6));
    CHECK(au.alpha_y == Approx(0.1f).epsilon(1e-6));
    CHECK(au.base_alpha_x == Approx(0.4f).epsilon(1e-6));
    CHECK(au.base_alpha_y == Approx(0.5f).epsilon(1e-6));
    check_rgb(au.cond_k, 3.9831604247f, 2.3857207478f, 1.6032152899f);
    // Artist mode: eta 1, k = 2 sqrt(r) / sqrt(1 - r) reflects r at normal incidence.
    const Material& r = named(s, "r");
    check_rgb(r.cond_eta, 1, 1, 1);
    CHECK(fr_complex(1.0f, r.cond_eta[0], r.cond_k[0]) == Approx(0.5f).epsilon(1e-5));
    CHECK(s.warnings.empty());
}

TEST_CASE("thindielectric, diffusetransmission and mix", "[parser]") {
    SceneDesc s = load_text(world(
        "MakeNamedMaterial \"t\" \"string type\" \"thindielectric\"\n"
        "MakeNamedMaterial \"t2\" \"string type\" \"thindielectric\" \"float eta\" 1.33\n"
        "MakeNamedMaterial \"dt\" \"string type\" \"diffusetransmission\"\n"
        "MakeNamedMaterial \"dt2\" \"string type\" \"diffusetransmission\" \"rgb reflectance\" [ "
        "0.2 0.4 0.6 ]\n"
        "  \"rgb transmittance\" [ 0.3 0.2 0.1 ] \"float scale\" 0.5\n"
        "MakeNamedMaterial \"m\" \"string type\" \"mix\" \"string materials\" [ \"t\" \"dt\" ]\n"
        "MakeNamedMaterial \"m2\" \"string type\" \"mix\" \"string materials\" [ \"m\" \"t2\" ]\n"
        "  \"float amount\" 0.25\n"));
    CHECK(named(s, "t").type == MLT_MAT_THIN_DIELECTRIC);
    CHECK(named(s, "t").eta == 1.5f);
    CHECK(named(s, "t2").eta == Approx(1.33f).epsilon(1e-6));
    const Material& dt = named(s, "dt");
    CHECK(dt.type == MLT_MAT_DIFFUSE_TRANSMISSION);
    check_rgb(dt.reflectance, 0.25f, 0.25f, 0.25f);
    check_rgb(dt.tint, 0.25f, 0.25f, 0.25f);
    check_rgb(named(s, "dt2").reflectance, 0.1f, 0.2f, 0.3f);
    check_rgb(named(s, "dt2").tint, 0.15f, 0.1f, 0.05f);
    const Material& m = named(s, "m");
    CHECK(m.type == MLT_MAT_MIX);
    CHECK(m.mix_a == uint(s.named_materials.at("t")));
    CHECK(m.mix_b == uint(s.named_materials.at("dt")));
    CHECK(m.mix_amount == 0.5f);
    CHECK(named(s, "m2").mix_a == uint(s.named_materials.at("m")));
    CHECK(named(s, "m2").mix_amount == 0.25f);
    CHECK(s.warnings.empty());
}

TEST_CASE("layered-material warnings: clamped reflectance, a medium, R + T > 1", "[parser]") {
    SceneDesc s = load_text(world(
        "MakeNamedMaterial \"a\" \"string type\" \"coateddiffuse\" \"rgb reflectance\" [ 2 0 0 ]\n"
        "MakeNamedMaterial \"b\" \"string type\" \"coateddiffuse\" \"rgb albedo\" [ 0.5 0.5 0.5 ]\n"
        "MakeNamedMaterial \"c\" \"string type\" \"diffusetransmission\" \"float reflectance\" "
        "0.7\n"
        "  \"float transmittance\" 0.7\n"));
    check_rgb(named(s, "a").reflectance, 1, 0, 0);
    CHECK(has_warning(s, "test.pbrt:2:53: warning: \"reflectance\" above 1"));
    CHECK(has_warning(s, "test.pbrt:3:53: warning: the scattering medium"));
    CHECK(has_warning(s, "test.pbrt:4:23: warning: reflectance + transmittance"));
    CHECK(s.warnings.size() == 3);
}

TEST_CASE("bad parameters of the new materials name file:line:column", "[parser]") {
    struct Bad {
        std::string body, message;
    };
    const Bad cases[] = {
        {"MakeNamedMaterial \"a\" \"string type\" \"coateddiffuse\" \"float eta\" -1\n",
         "test.pbrt:2:53: error: parameter \"float eta\""},
        {"MakeNamedMaterial \"a\" \"string type\" \"coateddiffuse\" \"float roughness\" -0.1\n",
         "test.pbrt:2:53: error: parameter \"float roughness\""},
        {"MakeNamedMaterial \"a\" \"string type\" \"coateddiffuse\" \"float g\" 1\n",
         "test.pbrt:2:53: error: parameter \"float g\" of MakeNamedMaterial \"a\" must lie in "
         "(-1, 1)"},
        {"MakeNamedMaterial \"a\" \"string type\" \"coateddiffuse\" \"float thickness\" -1\n",
         "test.pbrt:2:53: error: parameter \"float thickness\""},
        {"MakeNamedMaterial \"a\" \"string type\" \"coatedconductor\" \"rgb reflectance\" [ .5 .5 "
         ".5 ]\n  \"rgb conductor.eta\" [ 1 1 1 ]\n",
         "test.pbrt:2:55: error: parameter \"rgb reflectance\" of MakeNamedMaterial \"a\" cannot "
         "be given together with \"conductor.eta\""},
        {"MakeNamedMaterial \"a\" \"string type\" \"coatedconductor\" \"rgb conductor.k\" [ -1 1 "
         "1 ]\n",
         "test.pbrt:2:55: error: parameter \"rgb conductor.k\""},
        {"MakeNamedMaterial \"a\" \"string type\" \"thindielectric\" \"float eta\" 0\n",
         "test.pbrt:2:54: error: parameter \"float eta\""},
        {"MakeNamedMaterial \"a\" \"string type\" \"diffusetransmission\" \"float scale\" -2\n",
         "test.pbrt:2:59: error: parameter \"float scale\""},
        {"MakeNamedMaterial \"a\" \"string type\" \"mix\"\n",
         "test.pbrt:2:23: error: mix material (MakeNamedMaterial \"a\") needs the parameter "
         "\"string materials\""},
        {"MakeNamedMaterial \"a\" \"string type\" \"mix\" \"string materials\" \"x\"\n",
         "test.pbrt:2:43: error: parameter \"string materials\" of MakeNamedMaterial \"a\" must "
         "name two materials (got 1)"},
        {"MakeNamedMaterial \"a\" \"string type\" \"mix\" \"string materials\" [ \"x\" \"y\" ]\n",
         "test.pbrt:2:43: error: parameter \"string materials\" of MakeNamedMaterial \"a\" names "
         "the material \"x\", which is not defined"},
    };
    for (const Bad& b : cases) {
        INFO(b.body);
        CHECK_THAT(load_error(world(b.body)), Catch::Contains(b.message));
    }
}

TEST_CASE("an edit may not make a mix contain itself", "[parser]") {
    SceneDesc s = load_text(world(
        "MakeNamedMaterial \"a\" \"string type\" \"diffuse\"\n"
        "MakeNamedMaterial \"b\" \"string type\" \"diffuse\"\n"
        "MakeNamedMaterial \"m\" \"string type\" \"mix\" \"string materials\" [ \"a\" \"b\" ]\n"));
    SceneParser edit(s, LoadOptions{});
    edit.enter_world();
    edit.allow_redefinitions(true);
    CHECK_THROWS_WITH(edit.parse_string("MakeNamedMaterial \"a\" \"string type\" \"mix\" "
                                        "\"string materials\" [ \"m\" \"b\" ]\n",
                                        "edit.pbrt", ""),
                      Catch::Contains("edit.pbrt:1:23: error: mix material") &&
                          Catch::Contains("contains itself"));
}
