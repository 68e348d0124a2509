// test_bsdf_finite.cpp: every material type, and each material of the coffee scene, gives finite
// values, pdfs and sample weights for adversarial inputs: wo exactly along the normal (either
// side), in the tangent plane, grazing by 1e-7 to 1e-2 on either side, tilted by 1e-6 off the
// normal, and random; lobe and direction numbers of 0, 1e-7, 0.5 and the largest float below 1,
// and random ones. A sample's weight f |cos theta_i| / pdf must be finite (what the path sampler
// multiplies the throughput by); evaluation at random and at mirror directions must give finite
// f and a finite, non-negative pdf.
#include "tests/support/bsdf_cases.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>
#include <vector>

using namespace mltedit;
using namespace mltedit::test;

namespace {

bool finite3(float3 v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

std::vector<NamedMaterial> sweep_materials() {
    std::vector<NamedMaterial> ms = coffee_materials();
    std::vector<NamedMaterial> more = {
        {"diffuse", diffuse_material(make_float3(0.5f, 0.6f, 0.7f))},
        {"copper alpha 0.001", copper_material(0.001f, 0.001f)},
        {"copper alpha (0.01, 0.8)", copper_material(0.01f, 0.8f)},
        {"copper smooth", copper_material(0.0f, 0.0f)},
        {"white conductor alpha 0.3", white_conductor_material(0.3f, 0.3f)},
        {"dielectric 1.5 alpha 0.001", dielectric_material(1.5f, 0.001f, 0.001f)},
        {"dielectric 1.5 alpha 0.3", dielectric_material(1.5f, 0.3f, 0.3f)},
        {"dielectric 0.75 alpha 0.2", dielectric_material(0.75f, 0.2f, 0.2f)},
        {"dielectric 0.75 smooth", dielectric_material(0.75f, 0.0f, 0.0f)},
        {"dielectric 1.0", dielectric_material(1.0f, 0.3f, 0.3f)},
        {"mirror", mirror_material(make_float3(0.9f, 0.8f, 0.7f))},
        {"interface", interface_material()},
        {"coated diffuse smooth, white", coated_diffuse_material(make_float3(1, 1, 1), 1.5f, 0, 0)},
        {"coated diffuse (0.002, 0.9)",
         coated_diffuse_material(make_float3(0.7f, 0.4f, 0.1f), 1.5f, 0.002f, 0.9f)},
        {"coated diffuse eta 1",
         coated_diffuse_material(make_float3(0.5f, 0.5f, 0.5f), 1.0f, 0.3f, 0.3f)},
        {"plastic, black base", coated_diffuse_material(make_float3(0, 0, 0), 1.5f, 0.3f, 0.3f,
                                                        make_float3(0.25f, 0.25f, 0.25f))},
        {"coated copper smooth/smooth", coated_copper_material(0.0f, 0.0f)},
        {"coated copper smooth/0.001", coated_copper_material(0.0f, 0.001f)},
        {"coated copper 0.001/smooth", coated_copper_material(0.001f, 0.0f)},
        {"coated copper 0.3/0.2", coated_copper_material(0.3f, 0.2f)},
        // Silver under a coat: eta / 1.5 is about 0.1, the metal sits in the coat's medium.
        {"coated silver 0.001/0.001",
         coated_conductor_material(1.5f, 0.001f, 0.001f, 0.001f, 0.001f, silver_eta(), silver_k())},
        {"coated silver smooth/0.2",
         coated_conductor_material(1.5f, 0.0f, 0.0f, 0.2f, 0.2f, silver_eta(), silver_k())},
        {"coated conductor eta 0.75",
         coated_conductor_material(0.75f, 0.3f, 0.3f, 0.3f, 0.3f, make_float3(1, 1, 1),
                                   make_float3(2, 2, 2))},
        {"coated white conductor 0.002", coated_white_conductor_material(0.002f, 0.002f)},
        {"thin dielectric 1.5", thin_dielectric_material(1.5f)},
        {"thin dielectric 1.0", thin_dielectric_material(1.0f)},
        {"diffuse transmission", diffuse_transmission_material(make_float3(0.2f, 0.5f, 0.8f),
                                                               make_float3(0.5f, 0.4f, 0.1f))},
        {"diffuse transmission, black",
         diffuse_transmission_material(make_float3(0, 0, 0), make_float3(0, 0, 0))}};
    ms.insert(ms.end(), more.begin(), more.end());
    return ms;
}

std::vector<float3> adversarial_wos(std::mt19937& rng) {
    std::vector<float3> wos = {make_float3(0, 0, 1), make_float3(0, 0, -1), make_float3(1, 0, 0),
                               make_float3(0, -1, 0), make_float3(0.6f, 0.8f, 0.0f)};
    for (float z : {1e-7f, 1e-5f, 1e-3f, 1e-2f})
        for (float sign : {1.0f, -1.0f})
            wos.push_back(spherical_direction(sign * z, 6.2831853f * uniform01(rng)));
    for (float sign : {1.0f, -1.0f})
        wos.push_back(normalize(make_float3(1e-6f, -2e-6f, sign)));
    for (int i = 0; i < 24; ++i)
        wos.push_back(sample_uniform_sphere(uniform2(rng)));
    return wos;
}

} // namespace

TEST_CASE("BSDFs give finite f, pdf and sample weights for adversarial wo and u", "[bsdf]") {
    const float below_one = 0x1.fffffep-1f;
    const float us[] = {0.0f, 1e-7f, 0.5f, below_one};
    std::mt19937 rng(2718);
    const std::vector<float3> wos = adversarial_wos(rng);
    for (const NamedMaterial& nm : sweep_materials()) {
        const Material& m = nm.m;
        long bad = 0;
        for (float3 wo : wos) {
            std::vector<float> u_lobe(std::begin(us), std::end(us));
            std::vector<float2> u_dir;
            for (float a : us)
                for (float b : us)
                    u_dir.push_back(make_float2(a, b));
            for (int i = 0; i < 64; ++i) {
                u_lobe.push_back(uniform01(rng));
                u_dir.push_back(uniform2(rng));
            }
            for (float ul : u_lobe) {
                for (float2 ud : u_dir) {
                    BsdfSample s;
                    int ok = bsdf_sample(&m, wo, ul, ud, &s);
                    float3 weight = make_float3(0, 0, 0);
                    if (ok) weight = s.f.v * (std::fabs(s.wi.z) / s.pdf.v);
                    bool good = finite3(s.wi) && finite3(s.f.v) && std::isfinite(s.pdf.v) &&
                                s.pdf.v >= 0.0f && (ok != 0) == (s.pdf.v > 0.0f) && finite3(weight);
                    if (!good && bad++ < 3) {
                        UNSCOPED_INFO(nm.name << ": wo (" << wo.x << ", " << wo.y << ", " << wo.z
                                              << ") u " << ul << " " << ud.x << " " << ud.y
                                              << " -> f " << s.f.v.x << " pdf " << s.pdf.v
                                              << " weight " << weight.x);
                    }
                }
            }
            // Evaluation: random directions, the mirror direction and the adversarial set.
            std::vector<float3> wis = wos;
            wis.push_back(make_float3(-wo.x, -wo.y, wo.z));
            wis.push_back(make_float3(-wo.x, -wo.y, -wo.z));
            for (int i = 0; i < 64; ++i)
                wis.push_back(sample_uniform_sphere(uniform2(rng)));
            for (float3 wi : wis) {
                for (uint lobe = MLT_LOBE_NONE; lobe <= MLT_LOBE_PASS; ++lobe) {
                    DualRGB f;
                    DualF pdf;
                    bsdf_eval(&m, wo, wi, lobe, m.eta, &f, &pdf);
                    bool good = finite3(f.v) && std::isfinite(pdf.v) && pdf.v >= 0.0f;
                    if (!good && bad++ < 3) {
                        UNSCOPED_INFO(nm.name << ": eval wo (" << wo.x << ", " << wo.y << ", "
                                              << wo.z << ") wi (" << wi.x << ", " << wi.y << ", "
                                              << wi.z << ") lobe " << lobe << " -> f " << f.v.x
                                              << " pdf " << pdf.v);
                    }
                }
            }
        }
        INFO(nm.name);
        CHECK(bad == 0);
    }
}
