// named_spectra.cpp: the table behind lookup_named_spectrum (see named_spectra.h).
//
// Metal values (linear sRGB): Ag, Al, Au, Cu, MgO and TiO2 are the RGB fits of the measured
// complex indices used by Tungsten (src/core/bsdfs/ComplexIorData.hpp), which integrate the
// spectra against the CIE 1931 matching functions and convert XYZ to linear sRGB; CuZn (brass)
// is pbrt-v4's metal-CuZn curve integrated the same way. Tiny negative k fits of the dielectric
// oxides (MgO, TiO2) are clamped to zero.
//
// Glass values: the catalogue index n_d (587.6 nm) of each Schott glass behind pbrt-v4's names
// (its glass-F5, -F10 and -F11 are the dense flints SF5, SF10 and SF11).
#include "meshio/named_spectra.h"

namespace mltedit {

namespace {

struct NamedSpectrum {
    const char* name;
    float r, g, b;
};

const NamedSpectrum kSpectra[] = {
    {"metal-Ag-eta", 0.1552646489f, 0.1167232965f, 0.1383806959f},
    {"metal-Ag-k", 4.8283433224f, 3.1222459278f, 2.1469504455f},
    {"metal-Al-eta", 1.6574599595f, 0.8803689579f, 0.5212287346f},
    {"metal-Al-k", 9.2238691996f, 6.2695232477f, 4.8370012281f},
    {"metal-Au-eta", 0.1431189557f, 0.3749570432f, 1.4424785571f},
    {"metal-Au-k", 3.9831604247f, 2.3857207478f, 1.6032152899f},
    {"metal-Cu-eta", 0.2004376970f, 0.9240334304f, 1.1022119527f},
    {"metal-Cu-k", 3.9129485033f, 2.4528477015f, 2.1421879552f},
    {"metal-CuZn-eta", 0.5197690597f, 0.4885060235f, 1.0420098075f},
    {"metal-CuZn-k", 4.3305825766f, 2.5481059654f, 1.5918905964f},
    {"metal-MgO-eta", 2.0895885542f, 1.6507224525f, 1.5948759692f},
    {"metal-MgO-k", 0.0f, 0.0f, 0.0f},
    {"metal-TiO2-eta", 3.4566203131f, 2.8017076558f, 2.9051485020f},
    {"metal-TiO2-k", 0.0001026662f, 0.0f, 0.0006356902f},
    {"glass-BK7", 1.51680f, 1.51680f, 1.51680f},
    {"glass-BAF10", 1.67003f, 1.67003f, 1.67003f},
    {"glass-FK51A", 1.48656f, 1.48656f, 1.48656f},
    {"glass-LASF9", 1.85025f, 1.85025f, 1.85025f},
    {"glass-F5", 1.67270f, 1.67270f, 1.67270f},  // pbrt-v4 reads Schott SF5 for this name
    {"glass-F10", 1.72825f, 1.72825f, 1.72825f}, // SF10
    {"glass-F11", 1.78472f, 1.78472f, 1.78472f}, // SF11
};

} // namespace

bool lookup_named_spectrum(const std::string& name, float3& rgb) {
    for (const NamedSpectrum& s : kSpectra) {
        if (name == s.name) {
            rgb = make_float3(s.r, s.g, s.b);
            return true;
        }
    }
    return false;
}

bool is_named_glass(const std::string& name) {
    return name.rfind("glass-", 0) == 0;
}

std::string named_spectrum_list() {
    std::string out;
    for (const NamedSpectrum& s : kSpectra) {
        if (!out.empty()) out += ", ";
        out += s.name;
    }
    return out;
}

} // namespace mltedit
