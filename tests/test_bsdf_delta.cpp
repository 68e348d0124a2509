// test_bsdf_delta.cpp: the delta lobes (mirror, smooth conductor, smooth dielectric, interface)
// and their identities across materials (ALGORITHM.md §2, "Delta lobes").
//
// Directions are checked exactly where they are built exactly (reflection and pass-through are
// sign flips), refraction against Snell's law; weights against the Fresnel equations, which are
// themselves checked against closed forms. Cross-material matching goes through bsdf_eval with
// the lobe identity only, never a direction tolerance.
#include "tests/support/bsdf_cases.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <vector>

using namespace mltedit::test;

namespace {

struct Eval {
    DualRGB f;
    DualF pdf;
};

Eval eval(const Material& m, float3 wo, float3 wi, uint lobe, float lobe_eta) {
    Eval e;
    bsdf_eval(&m, wo, wi, lobe, lobe_eta, &e.f, &e.pdf);
    return e;
}

bool is_zero(const Eval& e) {
    return dual_rgb_is_zero(e.f) && e.pdf.v == 0.0f;
}

bool same_bits(float3 a, float3 b) {
    return a.x == b.x && a.y == b.y && a.z == b.z;
}

const float kCosines[] = {1.0f, 0.8f, 0.35f, 0.05f, -0.3f, -0.7f, -1.0f};

} // namespace

TEST_CASE("Fresnel equations against closed forms") {
    SECTION("dielectric: normal incidence ((eta - 1) / (eta + 1))^2 from either side") {
        for (float eta : {1.33f, 1.5f, 2.4f, 0.75f}) {
            float r0 = (eta - 1.0f) / (eta + 1.0f);
            CHECK(fr_dielectric(1.0f, eta) == Approx(r0 * r0).epsilon(1e-6));
            CHECK(fr_dielectric(-1.0f, eta) == Approx(r0 * r0).epsilon(1e-6));
        }
    }
    SECTION("dielectric: total internal reflection beyond the critical angle, grazing R = 1") {
        const float eta = 1.5f, cos_critical = std::sqrt(1.0f - 1.0f / (eta * eta));
        CHECK(fr_dielectric(-0.99f * cos_critical, eta) == 1.0f);
        CHECK(fr_dielectric(-0.2f, eta) == 1.0f);
        CHECK(fr_dielectric(-1.01f * cos_critical, eta) < 1.0f);
        CHECK(fr_dielectric(0.0f, eta) == Approx(1.0f));
    }
    SECTION("dielectric: transmittance is the same from both sides of a refraction (Stokes)") {
        const float eta = 1.5f;
        for (float c : {0.95f, 0.6f, 0.2f}) {
            float3 wo = spherical_direction(c, 0.0f), wt = make_float3(0, 0, 0);
            float etap;
            REQUIRE(refract_about(wo, make_float3(0, 0, 1), eta, &wt, &etap));
            CHECK(1.0f - fr_dielectric(wt.z, eta) ==
                  Approx(1.0f - fr_dielectric(c, eta)).epsilon(1e-5));
        }
    }
    SECTION(
        "conductor: k = 0 is a dielectric; normal incidence ((n-1)^2 + k^2) / ((n+1)^2 + k^2)") {
        for (float c : {1.0f, 0.7f, 0.3f, 0.02f})
            CHECK(fr_complex(c, 1.5f, 0.0f) == Approx(fr_dielectric(c, 1.5f)).epsilon(1e-5));
        for (float n : {0.2f, 1.1f, 2.5f})
            for (float k : {0.5f, 3.0f}) {
                float expected = ((n - 1) * (n - 1) + k * k) / ((n + 1) * (n + 1) + k * k);
                CHECK(fr_complex(1.0f, n, k) == Approx(expected).epsilon(1e-5));
            }
        for (float c : {1.0f, 0.5f, 0.01f, 0.0f})
            CHECK(fr_complex(c, 0.0f, 1.0f) == Approx(1.0f).epsilon(1e-6));
    }
    SECTION(
        "conductor: the real form agrees with pbrt-v4's complex FrComplex in double precision") {
        // pbrt-v4's FrComplex, in std::complex<double>: sin^2 t = sin^2 i / e^2, then the
        // complex moduli of r_parallel and r_perp.
        auto fr_complex_ref = [](double c, double eta, double k) {
            std::complex<double> e(eta, k);
            std::complex<double> sin2_t = (1.0 - c * c) / (e * e);
            std::complex<double> c_t = std::sqrt(1.0 - sin2_t);
            std::complex<double> r_parl = (e * c - c_t) / (e * c + c_t);
            std::complex<double> r_perp = (c - e * c_t) / (c + e * c_t);
            return 0.5 * (std::norm(r_parl) + std::norm(r_perp));
        };
        double worst = 0;
        for (float eta : {0.03f, 0.143f, 0.2f, 0.27f, 0.6f, 0.95f, 1.0f, 1.05f, 1.5f, 2.5f, 4.0f})
            for (float k : {0.0f, 1e-3f, 0.1f, 0.5f, 1.6f, 2.4f, 3.98f, 8.0f})
                for (int i = 0; i <= 64; ++i) {
                    float c = (float)i / 64.0f;
                    if (eta == 1.0f && k == 0.0f && c == 0.0f) continue; // no interface: 0 / 0
                    double ref = fr_complex_ref(c, eta, k);
                    float3 rgb =
                        fr_complex_rgb(c, make_float3(eta, eta, eta), make_float3(k, k, k));
                    INFO("eta " << eta << " k " << k << " cos " << c << " ref " << ref);
                    REQUIRE(std::isfinite(rgb.x));
                    CHECK(std::fabs(rgb.x - ref) <= 1e-6 + 2e-6 * ref);
                    CHECK(rgb.x == rgb.y); // every lane computes alike
                    CHECK(rgb.x == rgb.z);
                    if (ref >= 1e-3) worst = std::fmax(worst, std::fabs(rgb.x - ref) / ref);
                }
        INFO("worst relative error where F >= 1e-3: " << worst);
        // Float rounding through the cancellations near the Brewster angle: 1.9e-5 measured on
        // this grid.
        CHECK(worst < 3e-5);
        CHECK(fr_complex(1.0f, 0.0f, 0.0f) == 1.0f); // eta + i k == 0
        CHECK(fr_complex(0.0f, 1.0f, 0.0f) == 0.0f); // no interface at grazing
    }
}

TEST_CASE("mirror and smooth conductor: exact reflection weighted by Kr or F") {
    const Material mirror = mirror_material(make_float3(0.9f, 0.5f, 0.1f));
    const Material metal = copper_material(0.0f, 0.0f);
    for (float c : kCosines) {
        float3 wo = spherical_direction(c, 2.1f);
        INFO("cos_o " << c);
        for (const Material* m : {&mirror, &metal}) {
            BsdfSample s;
            REQUIRE(bsdf_sample(m, wo, 0.37f, make_float2(0.6f, 0.2f), &s));
            CHECK(same_bits(s.wi, make_float3(-wo.x, -wo.y, wo.z)));
            CHECK(s.lobe == MLT_LOBE_REFLECT);
            CHECK(s.f.n == 1);
            CHECK(s.pdf.n == 1);
            CHECK(s.pdf.v == 1.0f);
            float3 w = m == &mirror ? make_float3(0.9f, 0.5f, 0.1f)
                                    : fr_complex_rgb(std::fabs(c), make_float3(0.27f, 0.95f, 1.16f),
                                                     make_float3(3.61f, 2.58f, 2.40f));
            CHECK(s.f.v.x * std::fabs(s.wi.z) == Approx(w.x).epsilon(1e-6));
            CHECK(s.f.v.y * std::fabs(s.wi.z) == Approx(w.y).epsilon(1e-6));
            CHECK(s.f.v.z * std::fabs(s.wi.z) == Approx(w.z).epsilon(1e-6));
        }
    }
    // Copper at normal incidence: the closed form, channel by channel.
    BsdfSample s;
    REQUIRE(bsdf_sample(&metal, make_float3(0, 0, 1), 0.5f, make_float2(0.5f, 0.5f), &s));
    const float n[3] = {0.27f, 0.95f, 1.16f}, k[3] = {3.61f, 2.58f, 2.40f};
    const float got[3] = {s.f.v.x, s.f.v.y, s.f.v.z};
    for (int ch = 0; ch < 3; ++ch) {
        float r = ((n[ch] - 1) * (n[ch] - 1) + k[ch] * k[ch]) /
                  ((n[ch] + 1) * (n[ch] + 1) + k[ch] * k[ch]);
        CHECK(got[ch] == Approx(r).epsilon(1e-5));
    }
}

TEST_CASE("smooth dielectric: Fresnel-weighted reflection and refraction") {
    for (float eta : {1.5f, 0.75f}) {
        const Material m = dielectric_material(eta, 0.0f, 0.0f);
        for (float c : kCosines) {
            float3 wo = spherical_direction(c, 0.9f);
            float R = fr_dielectric(c, eta), T = 1.0f - R;
            float etap = c > 0.0f ? eta : 1.0f / eta;
            float sin2_t = (1.0f - c * c) / (etap * etap);
            INFO("eta " << eta << " cos_o " << c << " R " << R);
            // Lobe choice: u_lobe < R reflects. A midpoint grid of u finds the probability R.
            int reflected = 0;
            const int grid = 1000;
            for (int i = 0; i < grid; ++i) {
                BsdfSample s;
                REQUIRE(bsdf_sample(&m, wo, (i + 0.5f) / grid, make_float2(0.3f, 0.3f), &s));
                if (s.lobe == MLT_LOBE_REFLECT) {
                    ++reflected;
                    CHECK(same_bits(s.wi, make_float3(-wo.x, -wo.y, wo.z)));
                    CHECK(s.eta == 0.0f);
                    CHECK(s.pdf.v == Approx(R).epsilon(1e-6));
                    CHECK(s.f.v.x * std::fabs(s.wi.z) == Approx(R).epsilon(1e-6));
                    CHECK(bsdf_eta_scale(&m, wo, s.wi) == 1.0f); // no interface crossed
                } else {
                    REQUIRE(s.lobe == MLT_LOBE_REFRACT);
                    CHECK(s.eta == eta);
                    // Snell: opposite side, sin theta_t = sin theta_o / etap, azimuth reversed.
                    CHECK(s.wi.z * wo.z < 0.0f);
                    CHECK(std::fabs(length(s.wi) - 1.0f) < 1e-6f);
                    CHECK(1.0f - s.wi.z * s.wi.z == Approx(sin2_t).margin(1e-6));
                    CHECK(s.wi.x * wo.y - s.wi.y * wo.x == Approx(0.0f).margin(1e-6));
                    CHECK(s.wi.x * wo.x + s.wi.y * wo.y <= 0.0f);
                    CHECK(s.pdf.v == Approx(T).epsilon(1e-6));
                    // Radiance scaling: the weight is T / etap^2.
                    CHECK(s.f.v.x * std::fabs(s.wi.z) == Approx(T / (etap * etap)).epsilon(1e-5));
                    // Power is conserved: R + (T / etap^2) etap^2 = 1.
                    CHECK(R + s.f.v.x * std::fabs(s.wi.z) * etap * etap ==
                          Approx(1.0f).epsilon(1e-6));
                    // Russian roulette's eta scale undoes the radiance scaling: the sample's
                    // weight f |cos| / pdf times it is 1 from either side.
                    CHECK(bsdf_eta_scale(&m, wo, s.wi) == Approx(etap * etap).epsilon(1e-6));
                    CHECK(s.f.v.x * std::fabs(s.wi.z) / s.pdf.v * bsdf_eta_scale(&m, wo, s.wi) ==
                          Approx(1.0f).epsilon(1e-5));
                }
                CHECK(s.f.n == 1);
                CHECK(s.pdf.n == 1);
            }
            CHECK(std::fabs(reflected - R * grid) <= 1.0f);
        }
    }
}

TEST_CASE("eta scale: etap^2 for refractions through dielectrics only, rough ones included") {
    // Entering then leaving the same glass multiplies to 1, so a path's eta scale is 1 again
    // once it is out; reflections, thin sheets (which shift the ray but keep its medium) and
    // other materials never scale.
    const float3 outside = spherical_direction(0.6f, 0.3f),
                 inside = spherical_direction(-0.8f, 2.0f);
    const Material rough = dielectric_material(1.5f, 0.3f, 0.3f);
    CHECK(bsdf_eta_scale(&rough, outside, inside) == Approx(2.25f).epsilon(1e-6));
    CHECK(bsdf_eta_scale(&rough, inside, outside) == Approx(1.0f / 2.25f).epsilon(1e-6));
    CHECK(bsdf_eta_scale(&rough, outside, inside) * bsdf_eta_scale(&rough, inside, outside) ==
          Approx(1.0f).epsilon(1e-6));
    CHECK(bsdf_eta_scale(&rough, outside, spherical_direction(0.2f, 1.0f)) == 1.0f);
    const Material no_interface = dielectric_material(1.0f, 0.0f, 0.0f);
    const Material thin = thin_dielectric_material(1.5f);
    const Material diffuse = diffuse_material(make_float3(0.5f, 0.5f, 0.5f));
    for (const Material* m : {&no_interface, &thin, &diffuse})
        CHECK(bsdf_eta_scale(m, outside, inside) == 1.0f);
    // Rough transmission: the mean of f |cos| / pdf times the eta scale is the energy the
    // interface passes, at most 1 from inside as from outside, while the raw weight from
    // inside is about etap^2 = 2.25 times that.
    for (float3 wo : {outside, inside}) {
        double scaled = 0.0, raw = 0.0;
        const int n = 64;
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                BsdfSample s;
                if (!bsdf_sample(&rough, wo, 0.999f, make_float2((i + 0.5f) / n, (j + 0.5f) / n),
                                 &s) ||
                    s.wi.z * wo.z >= 0.0f)
                    continue;
                const double w = s.f.v.x * std::fabs(s.wi.z) / s.pdf.v;
                raw += w / (n * n);
                scaled += w * bsdf_eta_scale(&rough, wo, s.wi) / (n * n);
            }
        INFO("wo.z " << wo.z << " raw " << raw << " scaled " << scaled);
        CHECK(scaled > 0.1);
        CHECK(scaled <= 1.0);
        if (wo.z < 0.0f) CHECK(raw > 1.5 * scaled);
    }
}

TEST_CASE("smooth dielectric: total internal reflection") {
    const Material m = dielectric_material(1.5f, 0.0f, 0.0f);
    const float3 wo = spherical_direction(-0.5f, 0.4f); // inside, beyond the critical angle (0.745)
    for (float u : {0.0f, 0.5f, 0x1.fffffep-1f}) {
        BsdfSample s;
        REQUIRE(bsdf_sample(&m, wo, u, make_float2(0.5f, 0.5f), &s));
        CHECK(s.lobe == MLT_LOBE_REFLECT);
        CHECK(s.pdf.v == 1.0f);
        CHECK(s.f.v.x * std::fabs(s.wi.z) == Approx(1.0f).epsilon(1e-6));
    }
    float3 wt_guess = make_float3(-wo.x, -wo.y, -wo.z);
    CHECK(is_zero(eval(m, wo, wt_guess, MLT_LOBE_REFRACT, 1.5f)));
}

TEST_CASE("interface: the ray passes unchanged") {
    const Material m = interface_material();
    for (float c : kCosines) {
        float3 wo = spherical_direction(c, 5.0f);
        BsdfSample s;
        REQUIRE(bsdf_sample(&m, wo, 0.9f, make_float2(0.1f, 0.8f), &s));
        CHECK(same_bits(s.wi, -wo));
        CHECK(s.lobe == MLT_LOBE_PASS);
        CHECK(s.f.n == 1);
        CHECK(s.f.v.x * std::fabs(s.wi.z) == Approx(1.0f).epsilon(1e-6));
        CHECK(s.pdf.n == 1);
        CHECK(s.pdf.v == 1.0f);
    }
}

TEST_CASE("which materials are delta") {
    const float below = 0.5f * MLT_SMOOTH_ALPHA;
    const Material diffuse = diffuse_material(make_float3(1, 1, 1));
    CHECK(bsdf_has_nondelta(&diffuse));
    CHECK(!bsdf_is_pure_delta(&diffuse));
    const Material cases_delta[] = {copper_material(0.0f, 0.0f),
                                    copper_material(below, below),
                                    dielectric_material(1.5f, 0.0f, 0.0f),
                                    dielectric_material(1.0f, 0.5f, 0.5f), // eta 1: no interface
                                    mirror_material(make_float3(1, 1, 1)),
                                    interface_material()};
    for (const Material& m : cases_delta) {
        INFO("type " << m.type << " alpha " << m.alpha_x << " eta " << m.eta);
        CHECK(bsdf_is_pure_delta(&m));
        CHECK(!bsdf_has_nondelta(&m));
    }
    // Smooth means max(alpha_x, alpha_y) below the threshold: one rough axis makes it rough.
    const Material cases_rough[] = {copper_material(MLT_SMOOTH_ALPHA, MLT_SMOOTH_ALPHA),
                                    copper_material(0.0f, 0.2f),
                                    dielectric_material(1.5f, 0.3f, below)};
    for (const Material& m : cases_rough) {
        INFO("type " << m.type << " alpha " << m.alpha_x << ", " << m.alpha_y);
        CHECK(bsdf_has_nondelta(&m));
        CHECK(!bsdf_is_pure_delta(&m));
    }
}

TEST_CASE("cross-material lobe matching goes by identity") {
    const float3 wo = spherical_direction(0.6f, 1.2f);
    const float3 reflected = make_float3(-wo.x, -wo.y, wo.z);
    const Material diffuse = diffuse_material(make_float3(0.4f, 0.5f, 0.6f));
    const Material rough = copper_material(0.3f, 0.3f);
    const Material mirror = mirror_material(make_float3(0.8f, 0.8f, 0.8f));
    const Material metal = copper_material(0.0f, 0.0f);
    const Material glass = dielectric_material(1.5f, 0.0f, 0.0f);
    const Material water = dielectric_material(1.33f, 0.0f, 0.0f);
    const Material pass = interface_material();

    SECTION("a non-delta material sees REFLECT as an ordinary direction (n = 0)") {
        for (const Material* m : {&diffuse, &rough}) {
            Eval with_lobe = eval(*m, wo, reflected, MLT_LOBE_REFLECT, 0.0f);
            Eval without = eval(*m, wo, reflected, MLT_LOBE_NONE, 0.0f);
            CHECK(with_lobe.f.n == 0);
            CHECK(with_lobe.pdf.n == 0);
            CHECK(with_lobe.pdf.v > 0.0f);
            CHECK(same_bits(with_lobe.f.v, without.f.v));
            CHECK(with_lobe.pdf.v == without.pdf.v);
        }
        Eval d = eval(diffuse, wo, reflected, MLT_LOBE_REFLECT, 0.0f);
        CHECK(d.f.v.y == Approx(0.5f / 3.14159265f));
        CHECK(d.pdf.v == Approx(0.6f / 3.14159265f));
    }
    SECTION("every specular reflection lobe matches REFLECT") {
        for (const Material* m : {&mirror, &metal, &glass}) {
            Eval e = eval(*m, wo, reflected, MLT_LOBE_REFLECT, 0.0f);
            CHECK(e.f.n == 1);
            CHECK(e.pdf.n == 1);
        }
        CHECK(eval(glass, wo, reflected, MLT_LOBE_REFLECT, 0.0f).pdf.v ==
              Approx(fr_dielectric(wo.z, 1.5f)));
    }
    SECTION("REFRACT matches only the same eta, exactly") {
        BsdfSample s;
        REQUIRE(bsdf_sample(&glass, wo, 0.99f, make_float2(0.5f, 0.5f), &s));
        REQUIRE(s.lobe == MLT_LOBE_REFRACT);
        Eval same = eval(glass, wo, s.wi, MLT_LOBE_REFRACT, s.eta);
        CHECK(same.f.n == 1);
        CHECK(same.pdf.v == s.pdf.v);
        CHECK(is_zero(eval(water, wo, s.wi, MLT_LOBE_REFRACT, s.eta)));
        CHECK(is_zero(eval(glass, wo, s.wi, MLT_LOBE_REFRACT, std::nextafter(1.5f, 2.0f))));
        for (const Material* m : {&mirror, &metal, &pass, &diffuse})
            CHECK(eval(*m, wo, s.wi, MLT_LOBE_REFRACT, s.eta).f.n == 0);
    }
    SECTION("PASS matches the interface only") {
        CHECK(eval(pass, wo, -wo, MLT_LOBE_PASS, 0.0f).f.n == 1);
        for (const Material* m : {&mirror, &metal, &glass})
            CHECK(is_zero(eval(*m, wo, -wo, MLT_LOBE_PASS, 0.0f)));
        CHECK(is_zero(eval(pass, wo, reflected, MLT_LOBE_REFLECT, 0.0f)));
    }
    SECTION("MLT_LOBE_NONE finds nothing in a pure-delta material, even in its own direction") {
        for (const Material* m : {&mirror, &metal, &glass, &pass}) {
            CHECK(is_zero(eval(*m, wo, reflected, MLT_LOBE_NONE, 0.0f)));
            CHECK(is_zero(eval(*m, wo, -wo, MLT_LOBE_NONE, 0.0f)));
        }
    }
    SECTION("S diffuse, T mirror: each scene's delta count decides the quotient") {
        // A path traced with T's mirror: f_T / (p_T + p_S) is finite, h_S / (p_T + p_S) is 0.
        BsdfSample t;
        REQUIRE(bsdf_sample(&mirror, wo, 0.5f, make_float2(0.5f, 0.5f), &t));
        Eval s = eval(diffuse, wo, t.wi, t.lobe, t.eta);
        DualF sum = dual_add(t.pdf, s.pdf);
        float3 f_over_p = dual_rgb_div(t.f, sum);
        float3 h_over_p = dual_rgb_div(s.f, sum);
        CHECK(f_over_p.x * std::fabs(t.wi.z) == Approx(0.8f));
        CHECK(same_bits(h_over_p, make_float3(0, 0, 0)));
        // A path traced with S's diffuse lobe: the mirror has nothing there (f = 0, pdf = 0).
        BsdfSample d;
        REQUIRE(bsdf_sample(&diffuse, wo, 0.5f, make_float2(0.3f, 0.7f), &d));
        CHECK(d.lobe == MLT_LOBE_NONE);
        CHECK(is_zero(eval(mirror, wo, d.wi, d.lobe, d.eta)));
    }
}

TEST_CASE("thin dielectric: R' = 2R / (1 + R) reflected, T' = 1 - R' passed straight on") {
    const Material m = thin_dielectric_material(1.5f);
    for (float c : kCosines) {
        float3 wo = spherical_direction(c, 0.4f);
        float R = fr_dielectric(std::fabs(c), 1.5f);
        float Rp = R + (1 - R) * (1 - R) * R / (1 - R * R); // the series, pbrt-v4's form
        INFO("cos_o " << c << " R " << R << " R' " << Rp);
        int reflected = 0;
        const int grid = 1000;
        for (int i = 0; i < grid; ++i) {
            BsdfSample s;
            REQUIRE(bsdf_sample(&m, wo, (i + 0.5f) / grid, make_float2(0.3f, 0.6f), &s));
            CHECK(s.f.n == 1);
            CHECK(s.pdf.n == 1);
            if (s.lobe == MLT_LOBE_REFLECT) {
                ++reflected;
                CHECK(same_bits(s.wi, make_float3(-wo.x, -wo.y, wo.z)));
                CHECK(s.pdf.v == Approx(Rp).epsilon(1e-5));
                CHECK(s.f.v.x * std::fabs(s.wi.z) == Approx(Rp).epsilon(1e-5));
            } else {
                REQUIRE(s.lobe == MLT_LOBE_PASS);
                CHECK(same_bits(s.wi, -wo));
                CHECK(s.pdf.v == Approx(1 - Rp).epsilon(1e-5));
                // No radiance scaling: the two refractions cancel.
                CHECK(s.f.v.x * std::fabs(s.wi.z) == Approx(1 - Rp).epsilon(1e-5));
            }
        }
        CHECK(std::fabs(reflected - Rp * grid) <= 1.0f);
    }
}

TEST_CASE("layered materials: delta lobes and their weights") {
    const float3 wo = spherical_direction(0.7f, 0.8f);
    const float3 reflected = make_float3(-wo.x, -wo.y, wo.z);
    const float F = fr_dielectric(0.7f, 1.5f);
    SECTION("smooth coat over diffuse: weight F_o, probability = its share of the albedo") {
        const Material m = coated_diffuse_material(make_float3(0.5f, 0.5f, 0.5f), 1.5f, 0, 0);
        CHECK(bsdf_has_nondelta(&m));
        Eval e = eval(m, wo, reflected, MLT_LOBE_REFLECT, 0.0f);
        REQUIRE(e.f.n == 1);
        CHECK(e.f.v.x * wo.z == Approx(F).epsilon(1e-6));
        float ri = 1 - (1 - fr_dielectric_hemispherical(1.5f)) / 2.25f;
        float base = (1 - F) * 0.5f * (1 - ri) / (1 - 0.5f * ri);
        CHECK(e.pdf.v == Approx(F / (F + base)).epsilon(1e-5));
        // The same direction without the lobe identity is the diffuse part alone (n = 0).
        Eval d = eval(m, wo, reflected, MLT_LOBE_NONE, 0.0f);
        CHECK(d.f.n == 0);
        CHECK(d.pdf.v == Approx((1 - e.pdf.v) * wo.z / 3.14159265f).epsilon(1e-5));
    }
    SECTION("smooth coat over smooth conductor: one lobe, F + T^2 R_c / (1 - F R_c)") {
        const float3 n = make_float3(0.27f, 0.95f, 1.16f), k = make_float3(3.61f, 2.58f, 2.40f);
        const Material m = coated_conductor_material(1.5f, 0, 0, 0, 0, n, k);
        CHECK(bsdf_is_pure_delta(&m));
        float sin_t = std::sqrt(1 - 0.49f) / 1.5f, cos_t = std::sqrt(1 - sin_t * sin_t);
        float Rc = fr_complex(cos_t, n.x / 1.5f, k.x / 1.5f);
        Eval e = eval(m, wo, reflected, MLT_LOBE_REFLECT, 0.0f);
        REQUIRE(e.f.n == 1);
        CHECK(e.pdf.v == 1.0f);
        CHECK(e.f.v.x * wo.z == Approx(F + (1 - F) * (1 - F) * Rc / (1 - F * Rc)).epsilon(1e-5));
        CHECK(is_zero(eval(m, wo, reflected, MLT_LOBE_NONE, 0.0f)));
    }
    SECTION("which parts are delta") {
        CHECK(bsdf_has_nondelta(&static_cast<const Material&>(coated_copper_material(0, 0.2f))));
        CHECK(bsdf_has_nondelta(&static_cast<const Material&>(coated_copper_material(0.2f, 0))));
        CHECK(bsdf_is_pure_delta(&static_cast<const Material&>(thin_dielectric_material(1.5f))));
        const Material dt =
            diffuse_transmission_material(make_float3(1, 1, 1), make_float3(0, 0, 0));
        CHECK(bsdf_has_nondelta(&dt));
    }
}

TEST_CASE("new materials match existing lobe identities") {
    const float3 wo = spherical_direction(0.6f, 1.2f);
    const Material pass = interface_material();
    const Material thin = thin_dielectric_material(1.5f);
    const Material mirror = mirror_material(make_float3(0.8f, 0.8f, 0.8f));
    const Material coated = coated_diffuse_material(make_float3(0.4f, 0.5f, 0.6f), 1.5f, 0, 0);
    const Material rough_coat =
        coated_diffuse_material(make_float3(0.4f, 0.5f, 0.6f), 1.5f, 0.3f, 0.3f);
    // PASS is shared by the interface and the thin slab, both ways.
    BsdfSample s;
    REQUIRE(bsdf_sample(&thin, wo, 0.99f, make_float2(0.5f, 0.5f), &s));
    REQUIRE(s.lobe == MLT_LOBE_PASS);
    CHECK(eval(pass, wo, s.wi, s.lobe, s.eta).f.n == 1);
    REQUIRE(bsdf_sample(&pass, wo, 0.5f, make_float2(0.5f, 0.5f), &s));
    CHECK(eval(thin, wo, s.wi, s.lobe, s.eta).f.n == 1);
    // A mirror-traced direction is the smooth coat's delta lobe (n = 1) and an ordinary direction
    // for a rough coat (n = 0, finite).
    REQUIRE(bsdf_sample(&mirror, wo, 0.5f, make_float2(0.5f, 0.5f), &s));
    CHECK(eval(coated, wo, s.wi, s.lobe, s.eta).f.n == 1);
    Eval r = eval(rough_coat, wo, s.wi, s.lobe, s.eta);
    CHECK(r.f.n == 0);
    CHECK(r.pdf.v > 0.0f);
    // The smooth coat's diffuse samples mean nothing to the mirror.
    REQUIRE(bsdf_sample(&coated, wo, 0.999f, make_float2(0.3f, 0.7f), &s));
    REQUIRE(s.lobe == MLT_LOBE_NONE);
    CHECK(is_zero(eval(mirror, wo, s.wi, s.lobe, s.eta)));
    CHECK(is_zero(eval(thin, wo, s.wi, s.lobe, s.eta)));
}
