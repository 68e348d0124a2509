// spectrum_rgb.h: reducing spectra given in a scene (blackbody, wavelength/value pairs) to RGB.
//
// mltedit renders in linear sRGB. A spectrum is integrated against the CIE 1931 colour matching
// functions (the analytic multi-lobe fit of Wyman, Sloan and Shirley, JCGT 2013, accurate to
// about 1%) over 360-830 nm and converted from XYZ to linear sRGB.
//   - Emission (blackbody, or pairs for L / I): normalised to luminance Y = 1 before the light's
//     scale is applied, as pbrt-v4 does ("scale /= SpectrumToPhotometric(L)").
//   - Reflectance-like values (pairs for reflectance, eta, k): divided channel-wise by the RGB of
//     the constant spectrum 1, so a constant spectrum c maps to the grey (c, c, c).
#pragma once

#include "kernels/shared/core/compat.h"

#include <vector>

namespace mltedit {

// Linear sRGB of a blackbody at `kelvin`, luminance 1.
float3 blackbody_rgb(double kelvin);

// `pairs` = (wavelength in nm, value) pairs with increasing wavelengths (pbrt's sampled
// spectrum); piecewise linear in between and zero outside, as pbrt's PiecewiseLinearSpectrum.
float3 emission_pairs_rgb(const std::vector<double>& pairs);
float3 reflectance_pairs_rgb(const std::vector<double>& pairs);

// The piecewise linear spectrum at `nm`, clamped to the end values outside the given range.
double pairs_value_at(const std::vector<double>& pairs, double nm);

} // namespace mltedit
