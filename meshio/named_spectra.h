// named_spectra.h: pbrt-v4's named spectra ("metal-Cu-eta", "glass-BK7", ...) as RGB constants.
//
// mltedit renders in RGB, so each measured spectrum is replaced by its usual RGB fit: metals by
// the CIE-weighted averages of the measured eta and k (the values Tungsten and Mitsuba ship),
// glasses by their refractive index at the sodium d line (587.6 nm), as one grey constant.
#pragma once

#include "kernels/shared/core/compat.h"

#include <string>

namespace mltedit {

// True and the RGB value when `name` is a spectrum mltedit knows.
bool lookup_named_spectrum(const std::string& name, float3& rgb);

// True for the glass-* names (spectra that are really one refractive index).
bool is_named_glass(const std::string& name);

// The known names, comma-separated, for error messages.
std::string named_spectrum_list();

} // namespace mltedit
