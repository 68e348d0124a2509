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

// ------------------------------------------------------------------ complex arithmetic (FrComplex)
// OpenCL C reserves the word "complex", hence the prefix.
typedef struct {
    float re, im;
} CplxF;

MLT_FN CplxF cplx(float re, float im) {
    CplxF z;
    z.re = re;
    z.im = im;
    return z;
}
MLT_FN CplxF cplx_add(CplxF a, CplxF b) {
    return cplx(a.re + b.re, a.im + b.im);
}
MLT_FN CplxF cplx_sub(CplxF a, CplxF b) {
    return cplx(a.re - b.re, a.im - b.im);
}
MLT_FN CplxF cplx_mul(CplxF a, CplxF b) {
    return cplx(a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re);
}
MLT_FN CplxF cplx_scale(CplxF a, float s) {
    return cplx(a.re * s, a.im * s);
}
MLT_FN float cplx_norm(CplxF a) {
    return a.re * a.re + a.im * a.im;
} // |a|^2
// a / b; 0 when b == 0, so that the degenerate limits below stay finite (see fr_complex).
MLT_FN CplxF cplx_div(CplxF a, CplxF b) {
    float d = cplx_norm(b);
    if (d == 0.0f) return cplx(0.0f, 0.0f);
    return cplx((a.re * b.re + a.im * b.im) / d, (a.im * b.re - a.re * b.im) / d);
}
// Principal square root (non-negative real part), stable for either sign of the real part.
MLT_FN CplxF cplx_sqrt(CplxF z) {
    float n = sqrt(cplx_norm(z));
    if (n == 0.0f) return cplx(0.0f, 0.0f);
    float t1 = sqrt(0.5f * (n + fabs(z.re)));
    float t2 = 0.5f * z.im / t1;
    if (z.re >= 0.0f) return cplx(t1, t2);
    return cplx(fabs(t2), z.im >= 0.0f ? t1 : -t1);
}

// Fresnel reflectance of a conductor with complex relative IOR eta + i k; cos_theta_i is clamped
// to [0, 1] (conductors are opaque: light only arrives from outside). The two degenerate inputs
// stay finite: eta + i k == 0 gives 1 (the limit for |eta + i k| -> 0) and eta == 1, k == 0 at
// exact grazing gives 0 (no interface) instead of 0 / 0.
MLT_FN float fr_complex(float cos_theta_i, float eta, float k) {
    float c_i = clamp(cos_theta_i, 0.0f, 1.0f);
    CplxF e = cplx(eta, k);
    CplxF sin2_t = cplx_div(cplx(1.0f - c_i * c_i, 0.0f), cplx_mul(e, e));
    CplxF c_t = cplx_sqrt(cplx_sub(cplx(1.0f, 0.0f), sin2_t));
    CplxF e_ci = cplx_scale(e, c_i);
    CplxF r_parl = cplx_div(cplx_sub(e_ci, c_t), cplx_add(e_ci, c_t));
    CplxF e_ct = cplx_mul(e, c_t);
    CplxF ci = cplx(c_i, 0.0f);
    CplxF r_perp = cplx_div(cplx_sub(ci, e_ct), cplx_add(ci, e_ct));
    return 0.5f * (cplx_norm(r_parl) + cplx_norm(r_perp));
}

// fr_complex per RGB channel.
MLT_FN float3 fr_complex_rgb(float cos_theta_i, float3 eta, float3 k) {
    return make_float3(fr_complex(cos_theta_i, eta.x, k.x), fr_complex(cos_theta_i, eta.y, k.y),
                       fr_complex(cos_theta_i, eta.z, k.z));
}

#endif // MLTEDIT_FRESNEL_H
