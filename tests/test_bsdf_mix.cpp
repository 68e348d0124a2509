// test_bsdf_mix.cpp: pbrt-v4's "mix" as resolved per hit (kernels/shared/bsdf/bsdf_mix.h): the
// hashed choice picks the second material with probability `amount`, is a pure function of
// (material, hit point, wo), and nested mixes multiply their probabilities.
#include "tests/support/bsdf_cases.h"
#include "tests/support/stats.h"

#include "kernels/shared/bsdf/bsdf_mix.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

using namespace mltedit;
using namespace mltedit::test;

TEST_CASE("mix: the second material with probability amount, nested mixes multiply") {
    // Table: 0 diffuse, 1 mirror, 2 mix(0, 1, 0.3), 3 mix(2, 1, 0.6).
    std::vector<Material> table = {diffuse_material(make_float3(0.5f, 0.5f, 0.5f)),
                                   mirror_material(make_float3(1, 1, 1)), mix_material(0, 1, 0.3f),
                                   mix_material(2, 1, 0.6f)};
    const long n = 200000;
    std::mt19937 rng(99);
    long second = 0, nested_diffuse = 0;
    for (long i = 0; i < n; ++i) {
        float3 p = make_float3(uniform01(rng) * 10 - 5, uniform01(rng), uniform01(rng) * 3);
        float3 wo = sample_uniform_sphere(uniform2(rng));
        uint id = material_resolve(table.data(), 2, p, wo);
        REQUIRE((id == 0 || id == 1));
        second += id == 1;
        // Deterministic: the same hit resolves the same way every time.
        REQUIRE(material_resolve(table.data(), 2, p, wo) == id);
        nested_diffuse += material_resolve(table.data(), 3, p, wo) == 0;
    }
    // Binomial z-tests at 0.01 (Šidák over the two).
    const double z = stats::normal_quantile(1.0 - 0.5 * stats::sidak_alpha(0.01, 2));
    auto check = [&](long count, double p, const char* what) {
        double sigma = std::sqrt(p * (1 - p) / n);
        INFO(what << ": " << double(count) / n << " expected " << p);
        CHECK(std::fabs(double(count) / n - p) <= z * sigma);
    };
    check(second, 0.3, "mix(0, 1, 0.3) chooses 1");
    check(nested_diffuse, 0.4 * 0.7, "mix(mix(0, 1, 0.3), 1, 0.6) reaches 0");
    // amount 0 and 1 are certain; a material that is not a mix resolves to itself.
    table[2].mix_amount = 0.0f;
    table[3].mix_amount = 1.0f;
    for (int i = 0; i < 1000; ++i) {
        float3 p = make_float3(uniform01(rng), uniform01(rng), uniform01(rng));
        float3 wo = sample_uniform_sphere(uniform2(rng));
        CHECK(material_resolve(table.data(), 2, p, wo) == 0);
        CHECK(material_resolve(table.data(), 3, p, wo) == 1);
        CHECK(material_resolve(table.data(), 0, p, wo) == 0);
    }
}

TEST_CASE("mix: a different amount in T changes the choice only where the hash falls between") {
    // S and T hash the same numbers: with amounts 0.3 (S) and 0.5 (T), every hit that chooses the
    // second material in S chooses it in T too.
    std::vector<Material> s = {diffuse_material(make_float3(0.5f, 0.5f, 0.5f)),
                               mirror_material(make_float3(1, 1, 1)), mix_material(0, 1, 0.3f)};
    std::vector<Material> t = s;
    t[2].mix_amount = 0.5f;
    std::mt19937 rng(5);
    int differ = 0;
    for (int i = 0; i < 20000; ++i) {
        float3 p = make_float3(uniform01(rng), uniform01(rng), uniform01(rng));
        float3 wo = sample_uniform_sphere(uniform2(rng));
        uint a = material_resolve(s.data(), 2, p, wo), b = material_resolve(t.data(), 2, p, wo);
        if (a == 1) REQUIRE(b == 1);
        differ += a != b;
    }
    CHECK(differ > 3000); // about 20%
    CHECK(differ < 5000);
}
