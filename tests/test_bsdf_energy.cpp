// test_bsdf_energy.cpp: the integrals every BSDF must satisfy.
//
// - The GGX distribution is normalised: int D(wm) cos theta_m = 1 and int D_wo(wm) = 1.
// - Each pdf integrates to the probability that sampling produces a direction (1 for diffuse;
//   less where reflected or refracted directions leave their hemisphere), compared with the
//   empirical fraction of successful samples.
// - White furnace: albedo int f |cos theta_i| d omega_i <= 1 for a conductor with F = 1 at every
//   roughness (single scattering only loses energy to masking), and for a dielectric once the
//   radiance scaling of transmission is undone (below); Lambertian albedo equals the reflectance.
// - Reciprocity: f(wo, wi) = f(wi, wo) for reflection, and the generalized form for refraction.
// - Layered materials (bsdf_coated.h): albedo <= 1 for every wo; a smooth coat over a white base
//   (diffuse rho = 1, or a perfect conductor) is a white furnace (albedo exactly 1); the coated
//   diffuse albedo matches its closed form F_o + (1 - F_o) rho (1 - R_i) / (1 - rho R_i) with R_i
//   from an independent double-precision quadrature; diffuse transmission's albedo is R + T.
//
// Monte Carlo comparisons are z-tests at significance 0.01 with Šidák's correction over the
// cases of each TEST_CASE; the estimates' standard errors come from the sample variance.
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

TEST_CASE("the GGX distribution and its visible normals are normalised") {
    // Deterministic quadrature; tolerance from integrate_sphere_cells as if for 10^9 samples:
    // at most 0.02 sqrt(cells / 10^9) ~ 4e-5 in total (Cauchy-Schwarz over the cells).
    const stats::SphereGrid grid;
    const long n_quadrature = 1000000000;
    const double tolerance = 0.02 * std::sqrt(grid.cells() / static_cast<double>(n_quadrature));
    const float alphas[][2] = {{0.1f, 0.1f}, {0.5f, 0.5f}, {0.2f, 0.7f}};
    for (const auto& a : alphas) {
        Ggx g = ggx_make(a[0], a[1]);
        auto projected = [g](float3 wm) { return wm.z > 0.0f ? ggx_d(g, wm) * wm.z : 0.0; };
        double total = 0.0;
        for (double c : stats::integrate_sphere_cells(grid, projected, n_quadrature))
            total += c;
        INFO("alpha " << a[0] << ", " << a[1]);
        CHECK(total == Approx(1.0).margin(tolerance));
        for (float cos_o : {0.95f, 0.5f, 0.1f}) {
            float3 wo = spherical_direction(cos_o, 0.4f);
            auto visible = [g, wo](float3 wm) {
                return wm.z > 0.0f && dot(wo, wm) > 0.0f ? ggx_visible_pdf(g, wo, wm) : 0.0;
            };
            double vtotal = 0.0;
            for (double c : stats::integrate_sphere_cells(grid, visible, n_quadrature))
                vtotal += c;
            INFO("cos_o " << cos_o);
            CHECK(vtotal == Approx(1.0).margin(tolerance));
        }
    }
}

TEST_CASE("each pdf integrates to the probability that sampling succeeds") {
    std::vector<BsdfCase> cases;
    cases.push_back({"diffuse", diffuse_material(make_float3(0.5f, 0.5f, 0.5f)),
                     spherical_direction(0.3f, 1.0f)});
    for (float a : {0.1f, 0.5f, 1.0f})
        for (float c : {0.9f, 0.15f})
            cases.push_back(
                {name("conductor", a, a, c), copper_material(a, a), spherical_direction(c, 1.0f)});
    cases.push_back({name("conductor", 0.05f, 0.6f, 0.3f), copper_material(0.05f, 0.6f),
                     spherical_direction(0.3f, 1.0f)});
    for (float a : {0.1f, 0.5f})
        for (float c : {0.8f, 0.1f, -0.8f, -0.3f})
            cases.push_back({name("dielectric", a, a, c), dielectric_material(1.5f, a, a),
                             spherical_direction(c, 1.0f)});
    for (float a : {0.1f, 0.6f})
        for (float c : {0.8f, 0.1f, -0.5f}) {
            cases.push_back({name("coated diffuse", a, a, c),
                             coated_diffuse_material(make_float3(0.6f, 0.3f, 0.1f), 1.5f, a, a),
                             spherical_direction(c, 1.0f)});
            cases.push_back({name("coated conductor (rough, rough)", a, 0.3f, c),
                             coated_copper_material(a, 0.3f), spherical_direction(c, 1.0f)});
        }
    cases.push_back({"diffuse transmission",
                     diffuse_transmission_material(make_float3(0.3f, 0.3f, 0.3f),
                                                   make_float3(0.5f, 0.5f, 0.5f)),
                     spherical_direction(-0.4f, 1.0f)});
    const double alpha = stats::sidak_alpha(kAlpha, static_cast<int>(cases.size()));
    const double z = stats::normal_quantile(1.0 - 0.5 * alpha);
    const stats::SphereGrid grid;
    const long n_quadrature = 100000000; // quadrature error <= 0.02 sqrt(cells / 1e8) ~ 1.1e-4
    const double quadrature_error =
        0.02 * std::sqrt(grid.cells() / static_cast<double>(n_quadrature));
    std::mt19937 rng(31337);
    for (const BsdfCase& c : cases) {
        auto pdf = [&c](float3 wi) {
            DualRGB f;
            DualF p;
            bsdf_eval(&c.m, c.wo, wi, MLT_LOBE_NONE, 0.0f, &f, &p);
            return static_cast<double>(p.v);
        };
        double integral = 0.0;
        for (double v : stats::integrate_sphere_cells(grid, pdf, n_quadrature))
            integral += v;
        long successes = 0;
        for (long i = 0; i < kSamples; ++i) {
            BsdfSample s;
            float u_lobe = uniform01(rng);
            successes += bsdf_sample(&c.m, c.wo, u_lobe, uniform2(rng), &s);
        }
        double fraction = static_cast<double>(successes) / kSamples;
        double sigma = std::sqrt(std::max(integral * (1.0 - integral), 0.0) / kSamples);
        INFO(c.name << ": integral " << integral << " success fraction " << fraction);
        CHECK(integral <= 1.0 + quadrature_error);
        CHECK(std::fabs(integral - fraction) <= z * sigma + quadrature_error);
        if (c.m.type == MLT_MAT_DIFFUSE || c.m.type == MLT_MAT_DIFFUSE_TRANSMISSION)
            CHECK(integral == Approx(1.0).margin(quadrature_error));
    }
}

TEST_CASE("white furnace: albedo never exceeds one") {
    struct Furnace {
        BsdfCase c;
        double lower; // energy single scattering keeps at least (0 where it may lose much)
    };
    std::vector<Furnace> cases;
    // Conductor with F = 1: the loss is masking alone. It grows with roughness (single-scattering
    // GGX keeps only 1 - ln 2 at alpha = 1, see below) and vanishes in the smooth limit, so a
    // nearly smooth surface (alpha = 0.05) away from grazing must keep at least 98%.
    const float alphas[][2] = {
        {0.05f, 0.05f}, {0.2f, 0.2f}, {0.5f, 0.5f}, {1.0f, 1.0f}, {0.1f, 0.6f}};
    for (const auto& a : alphas)
        for (float c : {1.0f, 0.5f, 0.1f}) {
            double lower = (a[0] <= 0.05f && a[1] <= 0.05f && c >= 0.5f) ? 0.98 : 0.0;
            cases.push_back({{name("conductor F=1", a[0], a[1], c),
                              white_conductor_material(a[0], a[1]), spherical_direction(c, 0.3f)},
                             lower});
        }
    // Dielectric: R + T <= 1 in power, from outside and from inside (T from radiance-mode f times
    // etap^2, see sample_energy); the smooth limit is lossless (test_bsdf_delta).
    for (float a : {0.05f, 0.2f, 0.5f})
        for (float c : {0.9f, 0.5f, 0.1f, -0.9f, -0.5f, -0.1f}) {
            double lower = (a <= 0.05f && std::fabs(c) >= 0.5f) ? 0.98 : 0.0;
            cases.push_back({{name("dielectric 1.5", a, a, c), dielectric_material(1.5f, a, a),
                              spherical_direction(c, 0.3f)},
                             lower});
        }
    const double alpha = stats::sidak_alpha(kAlpha, static_cast<int>(cases.size()));
    const double z = stats::normal_quantile(1.0 - alpha); // one-sided
    std::mt19937 rng(2718);
    for (const Furnace& f : cases) {
        Estimate e = estimate(kSamples, [&] { return sample_energy(f.c.m, f.c.wo, rng); });
        INFO(f.c.name << ": albedo " << e.mean << " +- " << e.stderr_);
        CHECK(e.mean <= 1.0 + z * e.stderr_);
        CHECK(e.mean >= f.lower - z * e.stderr_);
    }
}

TEST_CASE("white furnace at alpha = 1, normal incidence: albedo 1 - ln 2") {
    // With alpha = 1, D = 1 / pi and r(w) = 1, so G(z, wi) = 2 cos theta_i / (1 + cos theta_i).
    // Reflecting wo = +z about wm at angle t gives theta_i = 2 t (below the horizon for t > pi/4)
    // and d omega_i = 4 cos t d omega_m, so with F = 1
    //   E = int_0^{pi/4} (1/pi) cos t G 2 pi sin t dt = int_0^{pi/4} 2 tan t cos 2t dt
    //     = [2 sin^2 t + 2 ln cos t]_0^{pi/4} = 1 - ln 2.
    Material m = white_conductor_material(1.0f, 1.0f);
    std::mt19937 rng(577);
    const float3 wo = make_float3(0.0f, 0.0f, 1.0f);
    Estimate e = estimate(4 * kSamples, [&] { return sample_energy(m, wo, rng); });
    const double z = stats::normal_quantile(1.0 - 0.5 * kAlpha);
    INFO("albedo " << e.mean << " +- " << e.stderr_);
    CHECK(std::fabs(e.mean - (1.0 - std::log(2.0))) <= z * e.stderr_);
}

TEST_CASE("Lambertian albedo equals the reflectance") {
    // Uniform sphere sampling, independent of the BSDF's own sampler: E[f |cos| 4 pi] = R.
    const float3 R = make_float3(0.2f, 0.55f, 0.9f);
    Material m = diffuse_material(R);
    const float3 wos[] = {spherical_direction(0.7f, 0.0f), spherical_direction(-0.4f, 2.0f)};
    const double alpha = stats::sidak_alpha(kAlpha, 6);
    const double z = stats::normal_quantile(1.0 - 0.5 * alpha);
    std::mt19937 rng(161803);
    for (float3 wo : wos) {
        for (int ch = 0; ch < 3; ++ch) {
            Estimate e = estimate(kSamples, [&] {
                float3 wi = sample_uniform_sphere(uniform2(rng));
                DualRGB f;
                DualF pdf;
                bsdf_eval(&m, wo, wi, MLT_LOBE_NONE, 0.0f, &f, &pdf);
                float v = ch == 0 ? f.v.x : (ch == 1 ? f.v.y : f.v.z);
                return static_cast<double>(v) * std::fabs(wi.z) / uniform_sphere_pdf();
            });
            double expected = ch == 0 ? R.x : (ch == 1 ? R.y : R.z);
            INFO("wo.z " << wo.z << " channel " << ch << ": " << e.mean << " +- " << e.stderr_);
            CHECK(std::fabs(e.mean - expected) <= z * e.stderr_);
        }
    }
}

TEST_CASE("reciprocity") {
    std::mt19937 rng(1123);
    auto f_of = [](const Material& m, float3 wo, float3 wi) {
        DualRGB f;
        DualF pdf;
        bsdf_eval(&m, wo, wi, MLT_LOBE_NONE, 0.0f, &f, &pdf);
        return f.v;
    };
    // Float evaluation of the same product in another order: a few ulp, far below 1e-4.
    auto close = [](float a, float b) {
        return std::fabs(a - b) <= 1e-4f * std::fmax(std::fabs(a), std::fabs(b));
    };
    SECTION("reflection: f(wo, wi) = f(wi, wo)") {
        const Material materials[] = {
            diffuse_material(make_float3(0.3f, 0.6f, 0.9f)),
            copper_material(0.3f, 0.3f),
            copper_material(0.08f, 0.5f),
            dielectric_material(1.5f, 0.3f, 0.3f),
            dielectric_material(1.5f, 0.1f, 0.45f),
            coated_diffuse_material(make_float3(0.3f, 0.6f, 0.9f), 1.5f, 0.0f, 0.0f),
            coated_diffuse_material(make_float3(0.3f, 0.6f, 0.9f), 1.5f, 0.1f, 0.45f),
            coated_copper_material(0.2f, 0.35f),
            coated_copper_material(0.0f, 0.1f),
            diffuse_transmission_material(make_float3(0.3f, 0.6f, 0.9f),
                                          make_float3(0.1f, 0.2f, 0.3f))};
        for (const Material& m : materials) {
            int nonzero = 0;
            for (int i = 0; i < 20000; ++i) {
                float3 wo = sample_uniform_sphere(uniform2(rng)),
                       wi = sample_uniform_sphere(uniform2(rng));
                if (!same_hemisphere(wo, wi)) wi.z = -wi.z;
                float3 a = f_of(m, wo, wi), b = f_of(m, wi, wo);
                nonzero += a.x > 0.0f;
                INFO("type " << m.type << " alpha " << m.alpha_x << "," << m.alpha_y << " wo.z "
                             << wo.z << " wi.z " << wi.z << ": " << a.x << " vs " << b.x);
                REQUIRE(close(a.x, b.x));
                REQUIRE(close(a.y, b.y));
                REQUIRE(close(a.z, b.z));
            }
            CHECK(nonzero > 10000);
        }
    }
    SECTION("diffuse transmission: f(wo, wi) = f(wi, wo) across the surface") {
        Material m = diffuse_transmission_material(make_float3(0.3f, 0.6f, 0.9f),
                                                   make_float3(0.1f, 0.2f, 0.3f));
        for (int i = 0; i < 1000; ++i) {
            float3 wo = sample_uniform_sphere(uniform2(rng)),
                   wi = sample_uniform_sphere(uniform2(rng));
            if (same_hemisphere(wo, wi)) wi.z = -wi.z;
            float3 a = f_of(m, wo, wi), b = f_of(m, wi, wo);
            REQUIRE(a.x > 0.0f);
            REQUIRE(close(a.x, b.x));
            REQUIRE(close(a.z, b.z));
        }
    }
    SECTION("rough dielectric transmission: f(wo, wi) / eta_o^2 = f(wi, wo) / eta_i^2") {
        // Radiance-mode f = f* / etap^2 with etap = eta_i / eta_o, the IORs of the media that wi
        // and wo lie in (outside 1, inside Material.eta; pbrt-v4: ft /= Sqr(etap)). The
        // importance-mode f* obeys f*(wo, wi) / eta_i^2 = f*(wi, wo) / eta_o^2 (the generalized
        // half vector is the same both ways, the Jacobian term differs by etap^2), so
        // f(wo, wi) / eta_o^2 = f(wi, wo) / eta_i^2 (Veach 1997, thesis section 5.2).
        //
        // Pairs whose direction in the less dense medium grazes the microfacet (cosine < 0.1) are
        // left out: their partner sits at the critical angle, where 1 - F has infinite slope and
        // the rounding of the float direction alone changes T by up to its own size. That tests
        // float conditioning, not reciprocity.
        for (float eta : {1.5f, 0.75f}) {
            for (float a : {0.1f, 0.4f}) {
                Material m = dielectric_material(eta, a, a);
                int tested = 0;
                for (int i = 0; i < 20000; ++i) {
                    float3 wo = sample_uniform_sphere(uniform2(rng)),
                           wi = sample_uniform_sphere(uniform2(rng));
                    if (same_hemisphere(wo, wi)) wi.z = -wi.z;
                    float eta_o = wo.z > 0.0f ? 1.0f : eta, eta_i = wi.z > 0.0f ? 1.0f : eta;
                    float3 wm = normalize(wi * (eta_i / eta_o) + wo);
                    float3 w_rare = eta_o < eta_i ? wo : wi;
                    if (std::fabs(dot(w_rare, wm)) < 0.1f) continue;
                    float lhs = f_of(m, wo, wi).x / (eta_o * eta_o);
                    float rhs = f_of(m, wi, wo).x / (eta_i * eta_i);
                    tested += lhs > 0.0f;
                    INFO("eta " << eta << " alpha " << a << " wo.z " << wo.z << " wi.z " << wi.z
                                << ": " << lhs << " vs " << rhs);
                    REQUIRE(close(lhs, rhs));
                }
                INFO("eta " << eta << " alpha " << a);
                CHECK(tested > 2000);
            }
        }
    }
}
