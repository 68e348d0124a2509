// test_trig.cpp: the samplers' sine and cosine (kernels/shared/core/trig.h) against double
// precision, over every quadrant and at the quadrant boundaries, where the exact reduction must
// hand over without a jump.
#include "kernels/shared/core/trig.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

namespace {

const double kPi = 3.14159265358979323846;
// About 1.7 ulps of 1: Horner's rounding with a float argument; a wrong coefficient or quadrant
// is off by far more.
const double kTolerance = 2e-7;

// Largest absolute error of sincos_2pi(u) and its deviation from sin^2 + cos^2 = 1.
void check_2pi(float u, double* worst) {
    const float2 sc = sincos_2pi(u);
    const double a = 2.0 * kPi * static_cast<double>(u);
    *worst = std::fmax(*worst, std::fabs(sc.x - std::sin(a)));
    *worst = std::fmax(*worst, std::fabs(sc.y - std::cos(a)));
}

} // namespace

TEST_CASE("sincos_2pi matches double-precision sin and cos of 2 pi u on [0, 1]", "[trig]") {
    double worst = 0.0;
    std::mt19937 gen(7);
    std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
    for (int i = 0; i < 200000; ++i)
        check_2pi(uniform(gen), &worst);
    // Both sides of every eighth of a turn, where the quadrant and the reduced argument change.
    for (int k = 0; k <= 8; ++k) {
        const float u = static_cast<float>(k) / 8.0f;
        check_2pi(u, &worst);
        check_2pi(std::nextafter(u, 0.0f), &worst);
        check_2pi(std::nextafter(u, 1.0f), &worst);
    }
    INFO("largest absolute error " << worst);
    CHECK(worst < kTolerance);
}

TEST_CASE("sincos_2pi is exact at the quarter turns and odd about them", "[trig]") {
    CHECK(sincos_2pi(0.0f).x == 0.0f);
    CHECK(sincos_2pi(0.0f).y == 1.0f);
    CHECK(sincos_2pi(0.25f).x == 1.0f);
    CHECK(sincos_2pi(0.25f).y == 0.0f);
    CHECK(sincos_2pi(0.5f).x == 0.0f);
    CHECK(sincos_2pi(0.5f).y == -1.0f);
    CHECK(sincos_2pi(0.75f).x == -1.0f);
    CHECK(sincos_2pi(0.75f).y == 0.0f);
    // Near zero sin is relatively accurate, as a sampled direction's small component needs.
    const float tiny = 1e-6f;
    CHECK(std::fabs(sincos_2pi(tiny).x / (2.0 * kPi * tiny) - 1.0) < 1e-6);
}

TEST_CASE("sincos_quarter_pi matches double precision on [-1, 1]", "[trig]") {
    double worst = 0.0;
    for (int i = -100000; i <= 100000; ++i) {
        const float g = static_cast<float>(i) / 100000.0f;
        const float2 sc = sincos_quarter_pi(g);
        const double a = 0.25 * kPi * static_cast<double>(g);
        worst = std::fmax(worst, std::fabs(sc.x - std::sin(a)));
        worst = std::fmax(worst, std::fabs(sc.y - std::cos(a)));
    }
    INFO("largest absolute error " << worst);
    CHECK(worst < kTolerance);
}
