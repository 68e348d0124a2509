// test_bsdf_sampling.cpp: every non-delta BSDF samples directions with exactly the density that
// bsdf_eval reports (chi-square goodness of fit over the sphere, pbrt/Mitsuba style), the warps
// of sampling.h produce their stated densities, bsdf_sample and bsdf_eval agree sample by sample,
// and nothing returns NaN at grazing angles or at the ends of [0, 1).
//
// Each chi-square case draws 10^6 samples; the cases of one TEST_CASE form a family tested at
// significance 0.01 with Šidák's correction. The wrong-pdf cases show that the test has the power
// to reject the kind of mistakes it is meant to catch.
#include "tests/support/bsdf_cases.h"
#include "tests/support/sphere_chi2.h"
#include "tests/support/stats.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <random>
#include <sstream>
#include <thread>
#include <vector>

using namespace mltedit;
using namespace mltedit::test;
using stats::SphereChi2;
using stats::SphereGrid;

namespace {

constexpr long kSamples = 1000000;
constexpr double kAlpha = 0.01;

// The cases: several isotropic and anisotropic roughnesses and outgoing directions, normal to
// grazing and from the back side (conductors are two-sided; wo.z < 0 is inside a dielectric).
std::string case_name(const char* kind, float ax, float ay, float cos_o) {
    std::ostringstream s;
    s << kind << " alpha (" << ax << ", " << ay << ") cos_o " << cos_o;
    return s.str();
}

std::vector<BsdfCase> sampling_cases() {
    std::vector<BsdfCase> cases;
    const float phi_o = 0.7f; // off the tangent axes, so anisotropy shows
    for (float c : {0.9f, 0.2f, -0.6f})
        cases.push_back({case_name("diffuse", 0.0f, 0.0f, c),
                         diffuse_material(make_float3(0.5f, 0.6f, 0.7f)),
                         spherical_direction(c, phi_o)});
    const float alphas[][2] = {
        {0.05f, 0.05f}, {0.3f, 0.3f}, {0.8f, 0.8f}, {0.1f, 0.4f}, {0.6f, 0.15f}};
    for (const auto& a : alphas)
        for (float c : {1.0f, 0.6f, 0.03f, -0.5f})
            cases.push_back({case_name("conductor", a[0], a[1], c), copper_material(a[0], a[1]),
                             spherical_direction(c, phi_o)});
    const float dalphas[][2] = {{0.1f, 0.1f}, {0.35f, 0.35f}, {0.15f, 0.5f}};
    for (const auto& a : dalphas)
        for (float c : {0.9f, 0.4f, 0.08f, -0.9f, -0.5f, -0.1f})
            cases.push_back({case_name("dielectric eta 1.5", a[0], a[1], c),
                             dielectric_material(1.5f, a[0], a[1]), spherical_direction(c, phi_o)});
    // Interior less dense than the exterior (an air bubble in water).
    for (float c : {0.6f, -0.7f})
        cases.push_back({case_name("dielectric eta 0.75", 0.25f, 0.25f, c),
                         dielectric_material(0.75f, 0.25f, 0.25f), spherical_direction(c, phi_o)});
    // Layered materials (bsdf_coated.h): rough coats (two non-delta lobes), and smooth coats or
    // bases, whose delta samples fall into the "no direction" cell with their claimed mass.
    const float3 rho = make_float3(0.8f, 0.5f, 0.2f);
    const float calphas[][2] = {{0.0f, 0.0f}, {0.1f, 0.1f}, {0.4f, 0.4f}, {0.15f, 0.5f}};
    for (const auto& a : calphas)
        for (float c : {0.9f, 0.3f, -0.6f})
            cases.push_back({case_name("coated diffuse", a[0], a[1], c),
                             coated_diffuse_material(rho, 1.5f, a[0], a[1]),
                             spherical_direction(c, phi_o)});
    cases.push_back({case_name("plastic (tint 0.25, black base)", 0.3f, 0.3f, 0.5f),
                     coated_diffuse_material(make_float3(0.0f, 0.0f, 0.0f), 1.5f, 0.3f, 0.3f,
                                             make_float3(0.25f, 0.25f, 0.25f)),
                     spherical_direction(0.5f, phi_o)});
    const float coat_base[][2] = {{0.2f, 0.3f}, {0.5f, 0.1f}, {0.0f, 0.3f}, {0.3f, 0.0f}};
    for (const auto& a : coat_base)
        for (float c : {0.9f, 0.3f, -0.6f}) {
            std::ostringstream name;
            name << "coated conductor coat " << a[0] << " base " << a[1] << " cos_o " << c;
            cases.push_back(
                {name.str(), coated_copper_material(a[0], a[1]), spherical_direction(c, phi_o)});
        }
    cases.push_back(
        {"coated conductor eta 1.2 coat 0.25 base (0.1, 0.5) cos_o 0.5",
         coated_conductor_material(1.2f, 0.25f, 0.25f, 0.1f, 0.5f, make_float3(0.2f, 0.9f, 1.1f),
                                   make_float3(3.9f, 2.4f, 2.1f)),
         spherical_direction(0.5f, phi_o)});
    for (float c : {0.7f, -0.3f})
        cases.push_back({case_name("diffuse transmission", 0.0f, 0.0f, c),
                         diffuse_transmission_material(make_float3(0.3f, 0.5f, 0.2f),
                                                       make_float3(0.6f, 0.2f, 0.4f)),
                         spherical_direction(c, phi_o)});
    return cases;
}

stats::DirectionSampler bsdf_sampler(const Material& m, float3 wo, std::mt19937& rng) {
    return [&m, wo, &rng](float3* w) {
        BsdfSample s;
        float u_lobe = uniform01(rng);
        if (!bsdf_sample(&m, wo, u_lobe, uniform2(rng), &s)) return false;
        if (s.pdf.n > 0) return false; // a delta lobe: no density, counted with the failures
        *w = s.wi;
        return true;
    };
}

stats::DirectionPdf bsdf_pdf(const Material& m, float3 wo) {
    return [&m, wo](float3 wi) {
        DualRGB f;
        DualF pdf;
        bsdf_eval(&m, wo, wi, MLT_LOBE_NONE, 0.0f, &f, &pdf);
        return static_cast<double>(pdf.v);
    };
}

} // namespace

TEST_CASE("BSDF sampling follows bsdf_eval's pdf (chi-square)") {
    const std::vector<BsdfCase> cases = sampling_cases();
    const double alpha = stats::sidak_alpha(kAlpha, static_cast<int>(cases.size()));
    const SphereGrid grid;
    // Cases run on all cores, each with its own seed, so the results do not depend on the
    // schedule; the assertions run afterwards on this thread (Catch2 is not thread-safe).
    std::vector<SphereChi2> results(cases.size());
    std::atomic<size_t> next{0};
    auto worker = [&] {
        for (size_t i = next++; i < cases.size(); i = next++) {
            std::mt19937 rng(20240611u + static_cast<unsigned>(i));
            results[i] = stats::sphere_chi2_test(grid, bsdf_sampler(cases[i].m, cases[i].wo, rng),
                                                 bsdf_pdf(cases[i].m, cases[i].wo), kSamples);
        }
    };
    std::vector<std::thread> pool(std::max(1u, std::thread::hardware_concurrency()));
    for (std::thread& t : pool)
        t = std::thread(worker);
    for (std::thread& t : pool)
        t.join();
    for (size_t i = 0; i < cases.size(); ++i) {
        const SphereChi2& r = results[i];
        INFO(cases[i].name << ": chi2 " << r.chi2.statistic << " dof " << r.chi2.dof << " p "
                           << r.chi2.p_value << " success " << r.success_fraction
                           << " pdf integral " << r.pdf_integral);
        CHECK(r.chi2.dof > 10); // enough cells survive pooling for the test to mean something
        CHECK(r.chi2.p_value >= alpha);
    }
}

TEST_CASE("the chi-square test rejects wrong pdfs") {
    // Three mistakes of the kind the test must catch, each tested at the corrected significance of
    // the family above (the stricter threshold), with the correct sampler.
    const double alpha = stats::sidak_alpha(kAlpha, static_cast<int>(sampling_cases().size()));
    const SphereGrid grid;
    std::mt19937 rng(7);
    SECTION("GGX pdf of a 10% rougher surface") {
        Material m = copper_material(0.3f, 0.3f), wrong = copper_material(0.33f, 0.33f);
        float3 wo = spherical_direction(0.6f, 0.7f);
        SphereChi2 r =
            stats::sphere_chi2_test(grid, bsdf_sampler(m, wo, rng), bsdf_pdf(wrong, wo), kSamples);
        INFO("p " << r.chi2.p_value);
        CHECK(r.chi2.p_value < alpha);
    }
    SECTION("diffuse sampled by cosine but claimed uniform over the hemisphere") {
        Material m = diffuse_material(make_float3(0.5f, 0.5f, 0.5f));
        float3 wo = spherical_direction(0.8f, 0.0f);
        auto uniform = [](float3 w) { return w.z > 0.0f ? 0.5 / 3.14159265358979 : 0.0; };
        SphereChi2 r = stats::sphere_chi2_test(grid, bsdf_sampler(m, wo, rng), uniform, kSamples);
        INFO("p " << r.chi2.p_value);
        CHECK(r.chi2.p_value < alpha);
    }
    SECTION("coated diffuse whose coat is claimed 10% rougher") {
        const float3 rho = make_float3(0.5f, 0.5f, 0.5f);
        Material m = coated_diffuse_material(rho, 1.5f, 0.2f, 0.2f),
                 wrong = coated_diffuse_material(rho, 1.5f, 0.22f, 0.22f);
        float3 wo = spherical_direction(0.3f, 0.7f);
        SphereChi2 r =
            stats::sphere_chi2_test(grid, bsdf_sampler(m, wo, rng), bsdf_pdf(wrong, wo), kSamples);
        INFO("p " << r.chi2.p_value);
        CHECK(r.chi2.p_value < alpha);
    }
    SECTION("coated conductor base without the exit refraction's Jacobian") {
        // Scaling the pdf by 1 / (eta^2 c_i' / c_i) removes the Jacobian from the base lobe (the
        // coat is smooth, so the whole non-delta pdf is the base's).
        Material m = coated_copper_material(0.0f, 0.3f);
        float3 wo = spherical_direction(0.8f, 0.7f);
        stats::DirectionPdf right = bsdf_pdf(m, wo);
        auto no_jacobian = [&](float3 w) {
            if (w.z <= 0.0f) return 0.0;
            double s2 = (1.0 - w.z * w.z) / 2.25, ci = std::sqrt(1.0 - s2);
            return right(w) * 2.25 * ci / w.z;
        };
        SphereChi2 r =
            stats::sphere_chi2_test(grid, bsdf_sampler(m, wo, rng), no_jacobian, kSamples);
        INFO("p " << r.chi2.p_value);
        CHECK(r.chi2.p_value < alpha);
    }
    SECTION("rough dielectric with R and T probabilities off by 5%") {
        Material m = dielectric_material(1.5f, 0.3f, 0.3f);
        float3 wo = spherical_direction(0.5f, 0.7f);
        stats::DirectionPdf right = bsdf_pdf(m, wo);
        auto skewed = [&](float3 w) { return right(w) * (w.z > 0.0f ? 1.05 : 0.95); };
        SphereChi2 r = stats::sphere_chi2_test(grid, bsdf_sampler(m, wo, rng), skewed, kSamples);
        INFO("p " << r.chi2.p_value);
        CHECK(r.chi2.p_value < alpha);
    }
}

TEST_CASE("sampling.h warps have their stated densities (chi-square)") {
    const int family = 5;
    const double alpha = stats::sidak_alpha(kAlpha, family);
    const SphereGrid grid;
    std::mt19937 rng(99);
    auto check = [&](const char* name, stats::DirectionSampler sample, stats::DirectionPdf pdf) {
        SphereChi2 r = stats::sphere_chi2_test(grid, sample, pdf, kSamples);
        INFO(name << ": chi2 " << r.chi2.statistic << " dof " << r.chi2.dof << " p "
                  << r.chi2.p_value);
        CHECK(r.chi2.p_value >= alpha);
    };
    check(
        "uniform sphere",
        [&](float3* w) {
            *w = sample_uniform_sphere(uniform2(rng));
            return true;
        },
        [](float3) { return static_cast<double>(uniform_sphere_pdf()); });
    check(
        "cosine hemisphere",
        [&](float3* w) {
            *w = sample_cosine_hemisphere(uniform2(rng));
            return true;
        },
        [](float3 w) { return static_cast<double>(cosine_hemisphere_pdf(w.z)); });
    // Cone rims on cell edges (theta = k pi / 40), where the quadrature handles the jump exactly.
    for (int k : {8, 24}) {
        const float cos_max = std::cos(k * 3.14159265358979f / grid.theta_res);
        check(
            "uniform cone",
            [&](float3* w) {
                *w = sample_uniform_cone(uniform2(rng), cos_max);
                return true;
            },
            [cos_max](float3 w) {
                return w.z >= cos_max ? static_cast<double>(uniform_cone_pdf(cos_max)) : 0.0;
            });
    }

    // Triangle: barycentrics binned on the unit square's n x n grid; cells with i + j < n - 1 lie
    // inside the triangle b1 + b2 <= 1 (area 1/n^2), cells with i + j = n - 1 are cut in half by
    // it.
    const int n = 40;
    std::vector<double> observed(n * n + 1, 0.0), expected(n * n + 1, 0.0);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            expected[i * n + j] =
                i + j < n - 1 ? 2.0 / (n * n) : (i + j == n - 1 ? 1.0 / (n * n) : 0.0);
    for (long s = 0; s < kSamples; ++s) {
        float2 b = sample_uniform_triangle(uniform2(rng));
        bool inside = b.x >= 0.0f && b.y >= 0.0f && b.x + b.y <= 1.0f;
        if (!inside) {
            ++observed.back(); // expected 0: any such sample rejects
            continue;
        }
        int i = std::min(static_cast<int>(b.x * n), n - 1),
            j = std::min(static_cast<int>(b.y * n), n - 1);
        ++observed[i * n + j];
    }
    for (double& e : expected)
        e *= kSamples;
    stats::Chi2Result r = stats::chi2_test(observed, expected);
    INFO("triangle: chi2 " << r.statistic << " dof " << r.dof << " p " << r.p_value);
    CHECK(observed.back() == 0.0);
    CHECK(r.p_value >= alpha);
}

TEST_CASE("bsdf_sample and bsdf_eval agree on every sample, for every material type") {
    std::vector<Material> materials = {
        diffuse_material(make_float3(0.2f, 0.5f, 0.8f)),
        copper_material(0.3f, 0.3f),
        copper_material(0.05f, 0.5f),
        copper_material(0.0f, 0.0f), // smooth
        dielectric_material(1.5f, 0.2f, 0.2f),
        dielectric_material(1.5f, 0.1f, 0.4f),
        dielectric_material(1.5f, 0.0f, 0.0f),  // smooth
        dielectric_material(1.0f, 0.3f, 0.3f),  // eta 1: no interface, a delta lobe
        dielectric_material(0.75f, 0.0f, 0.0f), // smooth, interior less dense
        mirror_material(make_float3(0.9f, 0.8f, 0.7f)),
        interface_material(),
        coated_diffuse_material(make_float3(0.7f, 0.4f, 0.1f), 1.5f, 0.0f, 0.0f), // delta + diffuse
        coated_diffuse_material(make_float3(0.7f, 0.4f, 0.1f), 1.5f, 0.2f, 0.45f),
        coated_copper_material(0.0f, 0.0f), // one delta lobe
        coated_copper_material(0.0f, 0.3f), // delta coat, rough base
        coated_copper_material(0.3f, 0.0f), // rough coat, delta base
        coated_copper_material(0.3f, 0.2f),
        thin_dielectric_material(1.5f),
        thin_dielectric_material(0.75f),
        diffuse_transmission_material(make_float3(0.2f, 0.5f, 0.8f), make_float3(0.5f, 0.4f, 0.1f)),
    };
    std::mt19937 rng(4242);
    for (const Material& m : materials) {
        const int delta = bsdf_is_pure_delta(&m);
        int successes = 0;
        for (int i = 0; i < 20000; ++i) {
            float3 wo = sample_uniform_sphere(uniform2(rng));
            if (i % 10 == 0)
                wo = spherical_direction(i % 20 == 0 ? 1e-3f : -1e-3f, 1.0f); // grazing
            BsdfSample s;
            float u_lobe = uniform01(rng);
            if (!bsdf_sample(&m, wo, u_lobe, uniform2(rng), &s)) {
                CHECK(s.pdf.v == 0.0f);
                continue;
            }
            ++successes;
            INFO("type " << m.type << " alpha " << m.alpha_x << " eta " << m.eta << " wo (" << wo.x
                         << ", " << wo.y << ", " << wo.z << ") lobe " << s.lobe);
            REQUIRE(std::isfinite(s.pdf.v));
            REQUIRE(s.pdf.v > 0.0f);
            CHECK(std::fabs(length(s.wi) - 1.0f) < 1e-5f);
            // A delta lobe is named and counted; a pure-delta material samples nothing else.
            CHECK(s.pdf.n == (s.lobe != MLT_LOBE_NONE ? 1 : 0));
            if (delta) CHECK(s.lobe != MLT_LOBE_NONE);
            CHECK(s.eta == (s.lobe == MLT_LOBE_REFRACT ? m.eta : 0.0f));
            DualRGB f;
            DualF pdf;
            bsdf_eval(&m, wo, s.wi, s.lobe, s.eta, &f, &pdf);
            CHECK(f.n == s.f.n);
            CHECK(pdf.n == s.pdf.n);
            CHECK(pdf.v == Approx(s.pdf.v).epsilon(1e-5));
            CHECK(f.v.x == Approx(s.f.v.x).epsilon(1e-5));
            CHECK(f.v.y == Approx(s.f.v.y).epsilon(1e-5));
            CHECK(f.v.z == Approx(s.f.v.z).epsilon(1e-5));
        }
        INFO("type " << m.type << " alpha " << m.alpha_x << " eta " << m.eta);
        CHECK(successes > 10000); // most samples produce a direction
    }
}

TEST_CASE("no NaN or infinity at grazing angles, at u = 0 and u just below 1") {
    const float below_one = 0x1.fffffep-1f;
    const float us[] = {0.0f, 1e-7f, 0.5f, 0.999f, below_one};
    std::vector<float3> wos = {make_float3(0, 0, 1),
                               make_float3(0, 0, -1),
                               make_float3(1, 0, 0),
                               make_float3(0, -1, 0),
                               spherical_direction(1e-7f, 2.0f),
                               spherical_direction(-1e-7f, 4.0f),
                               spherical_direction(0.5f, 0.0f)};
    std::vector<Material> materials = {
        diffuse_material(make_float3(0.5f, 0.5f, 0.5f)),
        copper_material(0.01f, 0.8f),
        copper_material(0.0f, 0.0f),
        dielectric_material(1.5f, 0.002f, 0.002f),
        dielectric_material(1.5f, 0.9f, 0.9f),
        dielectric_material(1.5f, 0.0f, 0.0f),
        dielectric_material(0.75f, 0.3f, 0.3f),
        mirror_material(make_float3(1, 1, 1)),
        interface_material(),
        coated_diffuse_material(make_float3(1, 1, 1), 1.5f, 0, 0),
        coated_diffuse_material(make_float3(1, 1, 1), 1.5f, 0.002f, 0.9f),
        coated_diffuse_material(make_float3(0.5f, 0.5f, 0.5f), 1.0f, 0.3f, 0.3f),
        coated_copper_material(0, 0),
        coated_copper_material(0, 0.8f),
        coated_copper_material(0.9f, 0),
        coated_conductor_material(0.75f, 0.3f, 0.3f, 0.3f, 0.3f, make_float3(1, 1, 1),
                                  make_float3(2, 2, 2)),
        coated_white_conductor_material(0.002f, 0.002f),
        thin_dielectric_material(1.5f),
        thin_dielectric_material(1.0f),
        diffuse_transmission_material(make_float3(0, 0, 0), make_float3(0, 0, 0)),
        diffuse_transmission_material(make_float3(1, 1, 1), make_float3(0, 0, 0))};
    auto finite3 = [](float3 v) {
        return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
    };
    for (const Material& m : materials) {
        for (float3 wo : wos) {
            for (float a : us)
                for (float b : us)
                    for (float c : us) {
                        BsdfSample s;
                        int ok = bsdf_sample(&m, wo, a, make_float2(b, c), &s);
                        INFO("type " << m.type << " alpha " << m.alpha_x << " wo.z " << wo.z
                                     << " u " << a << " " << b << " " << c);
                        CHECK(finite3(s.wi));
                        CHECK(finite3(s.f.v));
                        CHECK(std::isfinite(s.pdf.v));
                        CHECK((ok != 0) == (s.pdf.v > 0.0f));
                    }
            for (float3 wi : wos) {
                DualRGB f;
                DualF pdf;
                for (uint lobe = MLT_LOBE_NONE; lobe <= MLT_LOBE_PASS; ++lobe) {
                    bsdf_eval(&m, wo, wi, lobe, m.eta, &f, &pdf);
                    CHECK(finite3(f.v));
                    CHECK(std::isfinite(pdf.v));
                    CHECK(pdf.v >= 0.0f);
                }
            }
        }
    }
}
