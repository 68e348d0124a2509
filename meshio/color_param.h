// color_param.h: spectrum-valued parameters (reflectance, eta, k, L, I) reduced to linear sRGB.
//
// pbrt accepts a colour as "rgb" (pbrt-v3 "color"), a single "float" (grey), a "spectrum" given
// by name (named_spectra.h) or as (wavelength, value) pairs, or a "blackbody" temperature. All
// become an RGB triple here (spectrum_rgb.h explains the reductions).
#pragma once

#include "meshio/params.h"

namespace mltedit {

enum class ColorUse {
    Reflectance, // albedo-like: named metal spectra make no sense here
    Unbounded,   // eta, k: named spectra welcome
    Emission,    // L, I: blackbody welcome; spectra normalised to luminance 1 (pbrt-v4)
};

// The RGB value of `p`, which must be rgb, float, spectrum or (for emission) blackbody. Every
// component must lie in `range`. Throws SceneError at p.
float3 color_value(const ParamList& list, const Param& p, ColorUse use, Range range);

// The parameter called `name` as a colour, or `def` when absent.
float3 get_color(const ParamList& list, const std::string& name, float3 def, ColorUse use,
                 Range range);

} // namespace mltedit
