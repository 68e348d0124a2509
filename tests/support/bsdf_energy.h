// bsdf_energy.h: what the BSDF energy tests share: the significance level and sample count, a
// mean with its standard error, and the energy one BSDF sample carries.
#pragma once

#include "tests/support/bsdf_cases.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>

namespace mltedit::test {

inline constexpr double kAlpha = 0.01;
inline constexpr long kSamples = 200000;

// Mean and standard error of a sample.
struct Estimate {
    double mean = 0.0, stderr_ = 0.0;
};

template <class F> Estimate estimate(long n, F draw) {
    double sum = 0.0, sum2 = 0.0;
    for (long i = 0; i < n; ++i) {
        double x = draw();
        sum += x;
        sum2 += x * x;
    }
    Estimate e;
    e.mean = sum / n;
    e.stderr_ = std::sqrt(std::max(0.0, sum2 / n - e.mean * e.mean) / (n - 1));
    return e;
}

// Energy carried by one BSDF sample: f |cos theta_i| / pdf, with transmission's radiance
// scaling 1 / etap^2 undone (times etap^2), etap = eta if wo is outside and 1 / eta if inside.
// What remains is the fraction of incident power scattered, which cannot exceed 1.
inline double sample_energy(const Material& m, float3 wo, std::mt19937& rng) {
    BsdfSample s;
    float u_lobe = uniform01(rng);
    if (!bsdf_sample(&m, wo, u_lobe, uniform2(rng), &s)) return 0.0;
    double w = static_cast<double>(s.f.v.x) * std::fabs(s.wi.z) / s.pdf.v;
    if (m.type == MLT_MAT_DIELECTRIC && !same_hemisphere(wo, s.wi)) {
        double etap = wo.z > 0.0f ? m.eta : 1.0 / m.eta;
        w *= etap * etap;
    }
    return w;
}

inline std::string name(const char* kind, float ax, float ay, float cos_o) {
    std::ostringstream s;
    s << kind << " alpha (" << ax << ", " << ay << ") cos_o " << cos_o;
    return s.str();
}

} // namespace mltedit::test
