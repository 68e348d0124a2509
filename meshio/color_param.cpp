// color_param.cpp: colour-valued parameters (see color_param.h).
#include "meshio/color_param.h"

#include "meshio/named_spectra.h"
#include "meshio/spectrum_rgb.h"

#include <fmt/format.h>

#include <cmath>

namespace mltedit {

namespace {

float3 clamp_non_negative(float3 c) {
    return make_float3(std::fmax(c.x, 0.0f), std::fmax(c.y, 0.0f), std::fmax(c.z, 0.0f));
}

} // namespace

float3 color_value(const ParamList& list, const Param& p, ColorUse use, Range range) {
    float3 c = make_float3(0, 0, 0);
    bool from_user = true; // computed reductions are clamped instead of range-checked
    switch (p.type) {
    case ParamType::Rgb:
        c = make_float3(float(p.numbers[0]), float(p.numbers[1]), float(p.numbers[2]));
        break;
    case ParamType::Float:
        list.expect_count(p, 1);
        c = make_float3(float(p.numbers[0]), float(p.numbers[0]), float(p.numbers[0]));
        break;
    case ParamType::Blackbody: {
        if (use != ColorUse::Emission) list.fail(p, "cannot be a blackbody (only emission can)");
        float3 rgb = blackbody_rgb(p.numbers[0]);
        float s = p.numbers.size() > 1 ? float(p.numbers[1]) : 1.0f;
        if (s < 0) list.fail(p, fmt::format("has a negative scale {}", s));
        c = clamp_non_negative(rgb) * s;
        from_user = false;
        break;
    }
    case ParamType::Spectrum:
        if (!p.strings.empty()) {
            const std::string& name = p.strings[0];
            if (use == ColorUse::Emission && name == "stdillum-D65") {
                // pbrt-v4 normalises illuminants to luminance 1; D65 is sRGB's white.
                c = make_float3(1, 1, 1);
            } else if (!lookup_named_spectrum(name, c)) {
                list.fail(p, "names the spectrum \"" + name +
                                 "\", which mltedit does not know (spectrum files are not "
                                 "read); known: " +
                                 named_spectrum_list() + ", stdillum-D65 (emission only)");
            } else if (use == ColorUse::Reflectance) {
                list.fail(p,
                          "uses the named spectrum \"" + name + "\", which is not a reflectance");
            }
        } else if (use == ColorUse::Emission) {
            c = clamp_non_negative(emission_pairs_rgb(p.numbers));
            from_user = false;
        } else {
            c = reflectance_pairs_rgb(p.numbers);
            if (range != Range::Any) c = clamp_non_negative(c);
            from_user = false;
        }
        break;
    default:
        list.expect_type(
            p, {ParamType::Rgb, ParamType::Float, ParamType::Spectrum, ParamType::Blackbody});
    }
    if (from_user || range == Range::Positive) {
        for (float v : {c.x, c.y, c.z}) {
            if (range == Range::NonNegative && v < 0)
                list.fail(p, fmt::format("must not be negative (got {} {} {})", c.x, c.y, c.z));
            if (range == Range::Positive && !(v > 0))
                list.fail(p, fmt::format("must be positive (got {} {} {})", c.x, c.y, c.z));
        }
    }
    return c;
}

float3 get_color(const ParamList& list, const std::string& name, float3 def, ColorUse use,
                 Range range) {
    const Param* p = list.find(name);
    return p ? color_value(list, *p, use, range) : def;
}

} // namespace mltedit
