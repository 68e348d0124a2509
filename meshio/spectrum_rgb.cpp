// spectrum_rgb.cpp: spectrum to linear sRGB (see spectrum_rgb.h).
#include "meshio/spectrum_rgb.h"

#include <cmath>
#include <functional>

namespace mltedit {

namespace {

struct Xyz {
    double x = 0, y = 0, z = 0;
};

// One lobe of the Wyman-Sloan-Shirley fit: a Gaussian with different widths left and right.
double lobe(double nm, double mu, double sigma_left, double sigma_right) {
    double t = (nm - mu) / (nm < mu ? sigma_left : sigma_right);
    return std::exp(-0.5 * t * t);
}

Xyz cie1931(double nm) {
    Xyz c;
    c.x = 1.056 * lobe(nm, 599.8, 37.9, 31.0) + 0.362 * lobe(nm, 442.0, 16.0, 26.7) -
          0.065 * lobe(nm, 501.1, 20.4, 26.2);
    c.y = 0.821 * lobe(nm, 568.8, 46.9, 40.5) + 0.286 * lobe(nm, 530.9, 16.3, 31.1);
    c.z = 1.217 * lobe(nm, 437.0, 11.8, 36.0) + 0.681 * lobe(nm, 459.0, 26.0, 13.8);
    return c;
}

// XYZ of a spectrum by the midpoint rule, 1 nm steps over pbrt's visible range.
Xyz integrate(const std::function<double(double)>& spectrum) {
    Xyz sum;
    for (double nm = 360.5; nm < 830.0; nm += 1.0) {
        double s = spectrum(nm);
        Xyz c = cie1931(nm);
        sum.x += s * c.x;
        sum.y += s * c.y;
        sum.z += s * c.z;
    }
    return sum;
}

// XYZ (D65 white) to linear sRGB, IEC 61966-2-1.
float3 xyz_to_srgb(Xyz c) {
    double r = 3.2404542 * c.x - 1.5371385 * c.y - 0.4985314 * c.z;
    double g = -0.9692660 * c.x + 1.8760108 * c.y + 0.0415560 * c.z;
    double b = 0.0556434 * c.x - 0.2040259 * c.y + 1.0572252 * c.z;
    return make_float3(float(r), float(g), float(b));
}

double pairs_linear(const std::vector<double>& pairs, double nm, bool zero_outside) {
    size_t n = pairs.size() / 2;
    if (n == 0) return 0;
    if (nm <= pairs[0]) return zero_outside && nm < pairs[0] ? 0 : pairs[1];
    if (nm >= pairs[2 * (n - 1)])
        return zero_outside && nm > pairs[2 * (n - 1)] ? 0 : pairs[2 * (n - 1) + 1];
    for (size_t i = 1; i < n; ++i) {
        double l0 = pairs[2 * (i - 1)], l1 = pairs[2 * i];
        if (nm <= l1) {
            double t = (nm - l0) / (l1 - l0);
            return pairs[2 * (i - 1) + 1] * (1 - t) + pairs[2 * i + 1] * t;
        }
    }
    return 0;
}

} // namespace

float3 blackbody_rgb(double kelvin) {
    // Planck's law; constant factors cancel in the luminance normalisation.
    const double c2 = 1.4387769e7; // h c / k_B in nm K
    Xyz c = integrate(
        [&](double nm) { return 1.0 / (std::pow(nm, 5) * std::expm1(c2 / (nm * kelvin))); });
    c.x /= c.y;
    c.z /= c.y;
    c.y = 1;
    return xyz_to_srgb(c);
}

float3 emission_pairs_rgb(const std::vector<double>& pairs) {
    Xyz c = integrate([&](double nm) { return pairs_linear(pairs, nm, true); });
    if (c.y <= 0) return make_float3(0, 0, 0);
    c.x /= c.y;
    c.z /= c.y;
    c.y = 1;
    return xyz_to_srgb(c);
}

float3 reflectance_pairs_rgb(const std::vector<double>& pairs) {
    float3 rgb = xyz_to_srgb(integrate([&](double nm) { return pairs_linear(pairs, nm, true); }));
    float3 white = xyz_to_srgb(integrate([](double) { return 1.0; }));
    return make_float3(rgb.x / white.x, rgb.y / white.y, rgb.z / white.z);
}

double pairs_value_at(const std::vector<double>& pairs, double nm) {
    return pairs_linear(pairs, nm, false);
}

} // namespace mltedit
