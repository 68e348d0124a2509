// test_bsdf_energy_layered.cpp: energy of the layered materials (coated diffuse, coated
// conductor, the coat's R_e) and of diffuse transmission (split from test_bsdf_energy.cpp,
// same quadrature and furnace helpers).
#include "tests/support/bsdf_cases.h"
#include "tests/support/bsdf_energy.h"
#include "tests/support/sphere_chi2.h"
#include "tests/support/stats.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <sstream>
#include <vector>

using namespace mltedit;
using namespace mltedit::test;

namespace {

// Fresnel reflectance of a dielectric in double precision, written out independently of
// fresnel.h (incidence from outside, eta > 1).
double fresnel_double(double c, double eta) {
    double s2 = (1 - c * c) / (eta * eta);
    double ct = std::sqrt(1 - s2);
    double rs = (c - eta * ct) / (c + eta * ct), rp = (eta * c - ct) / (eta * c + ct);
    return 0.5 * (rs * rs + rp * rp);
}

// R_e = int_0^1 F(c) 2c dc by the midpoint rule on 10^5 intervals.
double hemispherical_double(double eta) {
    const int n = 100000;
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
        double c = (i + 0.5) / n;
        sum += fresnel_double(c, eta) * 2 * c;
    }
    return sum / n;
}

} // namespace

TEST_CASE("the coat's hemispherical reflectance R_e against double-precision quadrature") {
    for (double eta : {1.1, 1.33, 1.5, 2.0, 3.0}) {
        INFO("eta " << eta);
        CHECK(fr_dielectric_hemispherical(static_cast<float>(eta)) ==
              Approx(hemispherical_double(eta)).margin(2e-6));
    }
    // Known value (e.g. Walton 1982): glass of eta 1.5 reflects 9.2% of diffuse light.
    CHECK(fr_dielectric_hemispherical(1.5f) == Approx(0.0918).margin(5e-4));
    CHECK(fr_dielectric_hemispherical(1.0f) == Approx(0.0).margin(1e-7));
    // eta < 1: everything beyond the critical angle is reflected, so R_e > 1 - eta^2; and
    // 1 - R_i = (1 - R_e) / eta^2 means R_e(eta) = 1 - eta^2 (1 - R_e(1 / eta)).
    CHECK(fr_dielectric_hemispherical(0.75f) ==
          Approx(1.0 - 0.75 * 0.75 * (1.0 - hemispherical_double(1.0 / 0.75))).margin(1e-5));
}

TEST_CASE("layered materials: albedo <= 1, white furnace and the closed-form coated albedo") {
    struct Furnace {
        BsdfCase c;
        double lower, upper; // bounds of the albedo (channel 0)
    };
    std::vector<Furnace> cases;
    const float cosines[] = {1.0f, 0.6f, 0.2f, -0.7f};
    // Smooth coat over white bases: every inter-reflection is kept, so the albedo is 1.
    for (float c : cosines) {
        cases.push_back({{name("coated diffuse rho 1, smooth", 0, 0, c),
                          coated_diffuse_material(make_float3(1, 1, 1), 1.5f, 0, 0),
                          spherical_direction(c, 0.3f)},
                         1.0,
                         1.0});
        cases.push_back({{name("coated white conductor, smooth/smooth", 0, 0, c),
                          coated_white_conductor_material(0, 0), spherical_direction(c, 0.3f)},
                         1.0,
                         1.0});
    }
    // Closed form for a coloured base under a smooth coat (channel 0, rho = 0.6), R_i from the
    // double quadrature: a wrong normalisation of the base lobe fails here.
    const double eta = 1.5, ri = 1 - (1 - hemispherical_double(eta)) / (eta * eta);
    for (float c : cosines) {
        double F = fresnel_double(std::fabs(c), eta), rho = 0.6;
        double expected = F + (1 - F) * rho * (1 - ri) / (1 - rho * ri);
        cases.push_back({{name("coated diffuse rho 0.6, smooth", 0, 0, c),
                          coated_diffuse_material(make_float3(0.6f, 0.3f, 0.1f), 1.5f, 0, 0),
                          spherical_direction(c, 0.3f)},
                         expected,
                         expected});
    }
    // Rough coats and rough bases lose energy (masking, the Fresnel cap, the single pass of a
    // rough base) but never gain it.
    for (float a : {0.05f, 0.3f, 1.0f})
        for (float c : cosines) {
            cases.push_back({{name("coated diffuse rho 1", a, a, c),
                              coated_diffuse_material(make_float3(1, 1, 1), 1.5f, a, a),
                              spherical_direction(c, 0.3f)},
                             0.0,
                             1.0});
            cases.push_back({{name("coated white conductor rough coat, smooth base", a, a, c),
                              coated_white_conductor_material(a, 0), spherical_direction(c, 0.3f)},
                             0.0,
                             1.0});
            cases.push_back({{name("coated white conductor smooth coat, rough base", a, a, c),
                              coated_white_conductor_material(0, a), spherical_direction(c, 0.3f)},
                             0.0,
                             1.0});
            cases.push_back({{name("coated white conductor rough, rough", a, a, c),
                              coated_white_conductor_material(a, a), spherical_direction(c, 0.3f)},
                             0.0,
                             1.0});
        }
    // A nearly smooth coat over a white diffuse base keeps nearly everything away from grazing.
    cases.push_back({{name("coated diffuse rho 1", 0.01f, 0.01f, 0.8f),
                      coated_diffuse_material(make_float3(1, 1, 1), 1.5f, 0.01f, 0.01f),
                      spherical_direction(0.8f, 0.3f)},
                     0.98,
                     1.0});
    const double alpha = stats::sidak_alpha(kAlpha, static_cast<int>(cases.size()));
    const double z = stats::normal_quantile(1.0 - 0.5 * alpha);
    std::mt19937 rng(8128);
    for (const Furnace& f : cases) {
        Estimate e = estimate(kSamples, [&] { return sample_energy(f.c.m, f.c.wo, rng); });
        INFO(f.c.name << ": albedo " << e.mean << " +- " << e.stderr_ << ", expected [" << f.lower
                      << ", " << f.upper << "]");
        // Float evaluation adds ~1e-6 relative to an estimator whose error is z * stderr.
        CHECK(e.mean <= f.upper + z * e.stderr_ + 1e-5);
        CHECK(e.mean >= f.lower - z * e.stderr_ - 1e-5);
    }
}

TEST_CASE("diffuse transmission: albedo R + T, split by side") {
    const float3 R = make_float3(0.2f, 0.35f, 0.5f), T = make_float3(0.6f, 0.3f, 0.1f);
    Material m = diffuse_transmission_material(R, T);
    const float3 wo = spherical_direction(0.6f, 1.0f);
    const double alpha = stats::sidak_alpha(kAlpha, 6);
    const double z = stats::normal_quantile(1.0 - 0.5 * alpha);
    std::mt19937 rng(4711);
    for (int side = 0; side < 2; ++side)
        for (int ch = 0; ch < 3; ++ch) {
            Estimate e = estimate(4 * kSamples, [&] {
                float3 wi = sample_uniform_sphere(uniform2(rng));
                if ((wi.z > 0.0f) != (side == 0)) return 0.0;
                DualRGB f;
                DualF pdf;
                bsdf_eval(&m, wo, wi, MLT_LOBE_NONE, 0.0f, &f, &pdf);
                float v = ch == 0 ? f.v.x : (ch == 1 ? f.v.y : f.v.z);
                return static_cast<double>(v) * std::fabs(wi.z) / uniform_sphere_pdf();
            });
            const float3 expect3 = side == 0 ? R : T;
            double expected = ch == 0 ? expect3.x : (ch == 1 ? expect3.y : expect3.z);
            INFO("side " << side << " channel " << ch << ": " << e.mean << " +- " << e.stderr_);
            CHECK(std::fabs(e.mean - expected) <= z * e.stderr_);
        }
}
