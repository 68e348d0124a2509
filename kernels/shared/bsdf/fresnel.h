// fresnel.h: the geometry and the Fresnel reflectance of a specular interface. pbrt-v4, "Specular
// Reflection and Transmission": reflect, refract, FrDielectric, FrComplex.
//
// Conventions as pbrt-v4: directions point away from the surface; eta is the relative index of
// refraction, interior over exterior; a negative cosine means the incident direction is inside,
// so the relative eta inverts (1 / eta) and the normal flips.
//
// Fresnel equations for an incident cosine c_i and the cosine c_t of the refracted direction
// (Snell: sin^2 t = sin^2 i / eta^2):
//   r_parallel = (eta c_i - c_t) / (eta c_i + c_t),  r_perp = (c_i - eta c_t) / (c_i + eta c_t),
//   F = (|r_parallel|^2 + |r_perp|^2) / 2   (unpolarised light).
// For a conductor eta is complex (eta + i k) and c_t is complex too; F uses the complex moduli.
#ifndef MLTEDIT_FRESNEL_H
#define MLTEDIT_FRESNEL_H

#include "kernels/shared/core/compat.h"

// Mirror reflection of w about the (unit) normal n: w and the result lie on the same side of n.
MLT_FN float3 reflect_about(float3 w, float3 n) {
    return -w + n * (2.0f * dot(w, n));
}

// Refraction of wi through the interface with unit normal n and relative IOR eta (the medium on
// n's side has index 1, the other side eta). wi may lie on either side of n. Returns 0 at total
// internal reflection; otherwise stores the transmitted direction and the relative IOR etap that
// applied (eta if wi is on n's side, 1 / eta if not).
MLT_FN int refract_about(float3 wi, float3 n, float eta, float3* wt, float* etap) {
    float cos_i = dot(n, wi);
    if (cos_i < 0.0f) {
        eta = 1.0f / eta;
        cos_i = -cos_i;
        n = -n;
    }
    float sin2_i = fmax(0.0f, 1.0f - cos_i * cos_i);
    float sin2_t = sin2_i / (eta * eta);
    if (sin2_t >= 1.0f) return 0;
    float cos_t = sqrt(fmax(0.0f, 1.0f - sin2_t));
    *wt = -wi / eta + n * (cos_i / eta - cos_t);
    *etap = eta;
    return 1;
}

// Fresnel reflectance of a dielectric interface; cos_theta_i < 0 means incidence from inside.
MLT_FN float fr_dielectric(float cos_theta_i, float eta) {
    float c_i = clamp(cos_theta_i, -1.0f, 1.0f);
    if (c_i < 0.0f) {
        eta = 1.0f / eta;
        c_i = -c_i;
    }
    float sin2_t = fmax(0.0f, 1.0f - c_i * c_i) / (eta * eta);
    if (sin2_t >= 1.0f) return 1.0f; // total internal reflection
    float c_t = sqrt(fmax(0.0f, 1.0f - sin2_t));
    float r_parl = (eta * c_i - c_t) / (eta * c_i + c_t);
    float r_perp = (c_i - eta * c_t) / (c_i + eta * c_t);
    return 0.5f * (r_parl * r_parl + r_perp * r_perp);
}

// The cosine-weighted hemispherical reflectance of a dielectric interface seen from outside,
//   R_e(eta) = int_0^1 F(c, eta) 2 c dc = int_0^1 F(sqrt(x), eta) dx     (x = c^2),
// the fraction of uniform (Lambertian) incident radiance that the interface reflects. Light
// arriving from inside sees 1 - R_i = (1 - R_e) / eta^2: F is the same on both sides of a
// refraction (Stokes) and Snell's law gives eta^2 c_t dc_t = c dc (pbrt-v3, "FresnelMoment1";
// d'Eon and Irving 2011). For eta < 1 every x < x_c = 1 - eta^2 is totally reflected (F = 1), and
// above it F depends on sqrt(x - x_c), so the substitution x = x_c + (1 - x_c) t^2 leaves a smooth
// integrand in t, integrated by Simpson's rule to about 1e-7. The host calls this once per
// material (Material.coat_re); it is here so that the tests use the very same numbers.
MLT_FN float fr_dielectric_hemispherical(float eta) {
    const int n = 128; // even
    float xc = fmax(0.0f, 1.0f - eta * eta);
    float sum = 0.0f;
    for (int i = 0; i <= n; ++i) {
        float t = (float)i / (float)n;
        float c = sqrt(xc + (1.0f - xc) * t * t);
        float w = (i == 0 || i == n) ? 1.0f : ((i & 1) ? 4.0f : 2.0f);
        sum += w * fr_dielectric(c, eta) * 2.0f * (1.0f - xc) * t;
    }
    return xc + sum / (3.0f * (float)n);
}

// ------------------------------------------------------------------ conductors (FrComplex)
// Fresnel reflectance of a conductor with complex relative IOR eta + i k, per RGB channel in one
// vector: pbrt-v4's FrComplex evaluated in real arithmetic (the form of pbrt-v3's FrConductor,
// after Lagarde, "Memo on Fresnel equations", 2013). With s^2 = 1 - c^2 and
//   t0 = eta^2 - k^2 - s^2,   a^2 + b^2 = sqrt(t0^2 + 4 eta^2 k^2),   a^2 = (a^2 + b^2 + t0) / 2,
//   R_s = (a^2 + b^2 + c^2 - 2 a c) / (a^2 + b^2 + c^2 + 2 a c),
//   R_p = R_s (c^2 (a^2 + b^2) + s^4 - 2 a c s^2) / (c^2 (a^2 + b^2) + s^4 + 2 a c s^2),
//   F = (R_s + R_p) / 2.
// Why not complex arithmetic: that form took seven divisions and two square roots per channel,
// one channel at a time, and was 8 % of bench_mlt's samples on veach-mis (its plates are
// conductors); this is two square roots and three divisions for all three channels
// (bench/results/throughput-issue12.md, 2026-12-25 later).
// a^2 + b^2 + t0 cancels where t0 < 0 (small eta, large k: most metals), so it is formed as
// 2 max(t0, 0) + 4 eta^2 k^2 / (a^2 + b^2 + |t0|), a sum of non-negative terms either way.
// cos_theta_i is clamped to [0, 1] (conductors are opaque: light only arrives from outside). The
// two degenerate inputs stay finite: eta + i k == 0 gives 1 (the limit for |eta + i k| -> 0) and
// eta == 1, k == 0 at exact grazing gives 0 (no interface) instead of 0 / 0.
MLT_FN float3 fr_complex_rgb(float cos_theta_i, float3 eta, float3 k) {
    const float tiny = 1.17549435e-38f; // FLT_MIN: only ever divides a zero numerator
    float c = clamp(cos_theta_i, 0.0f, 1.0f);
    float c2 = c * c, s2 = 1.0f - c2;
    float3 zero = make_float3(0.0f, 0.0f, 0.0f);
    float3 eta2 = eta * eta;
    float3 four_e2k2 = 4.0f * eta2 * (k * k);
    float3 t0 = eta2 - k * k - make_float3(s2, s2, s2);
    float3 a2b2 = sqrt(t0 * t0 + four_e2k2);
    float3 p = a2b2 + fabs(t0);
    float3 a =
        sqrt(0.5f * (2.0f * fmax(t0, zero) + four_e2k2 / fmax(p, make_float3(tiny, tiny, tiny))));
    float3 t1 = a2b2 + make_float3(c2, c2, c2);
    float3 t2 = (2.0f * c) * a;
    float3 rs = (t1 - t2) / fmax(t1 + t2, make_float3(tiny, tiny, tiny));
    float3 t3 = c2 * a2b2 + make_float3(s2 * s2, s2 * s2, s2 * s2);
    float3 t4 = s2 * t2;
    // R_p / R_s = 1 - 2 t4 / (t3 + t4): 1 where both vanish (eta + i k == 0 at normal incidence).
    float3 rp = rs * (make_float3(1.0f, 1.0f, 1.0f) -
                      2.0f * t4 / fmax(t3 + t4, make_float3(tiny, tiny, tiny)));
    return 0.5f * (rs + rp);
}

// One channel of fr_complex_rgb.
MLT_FN float fr_complex(float cos_theta_i, float eta, float k) {
    return fr_complex_rgb(cos_theta_i, make_float3(eta, eta, eta), make_float3(k, k, k)).x;
}

#endif // MLTEDIT_FRESNEL_H
