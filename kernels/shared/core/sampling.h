// sampling.h: warps from the unit square to disks, hemispheres, spheres, cones and triangles,
// with the matching solid-angle (or area) densities. pbrt-v4, "Sampling Multidimensional
// Functions" (appendix "Sampling Algorithms") and "Triangles" (sampling).
//
// Every function is deterministic and free of NaN for u in [0,1)^2: square roots are taken of
// clamped arguments and the only division (concentric disk) is guarded.
//
//   disk, polar:       r = sqrt(u0), phi = 2 pi u1 (area-preserving, distorts the square).
//   disk, concentric:  Shirley-Chiu: squares [-1,1]^2 to concentric rings, r = max(|x|,|y|), so
//                      strata stay compact (used by the cosine hemisphere).
//   cosine hemisphere: Malley's method: a uniform disk point lifted to z = sqrt(1 - r^2) has
//                      density cos(theta) / pi in solid angle.
//   uniform sphere:    z = 1 - 2 u0 uniform (Archimedes), phi = 2 pi u1; density 1 / (4 pi).
//   uniform cone:      cos(theta) uniform in [cos_theta_max, 1]; density 1 / (2 pi (1 - cos_max)).
//   uniform triangle:  Heitz 2019, "A Low-Distortion Map Between Triangle and Square": the
//                      square's lower and upper halves shear onto the triangle, area-preserving.
#ifndef MLTEDIT_SAMPLING_H
#define MLTEDIT_SAMPLING_H

#include "kernels/shared/core/compat.h"
#include "kernels/shared/core/trig.h"

MLT_FN float2 sample_uniform_disk_polar(float2 u) {
    float r = sqrt(u.x);
    float2 sc = sincos_2pi(u.y); // phi = 2 pi u1
    return make_float2(r * sc.y, r * sc.x);
}

MLT_FN float2 sample_uniform_disk_concentric(float2 u) {
    float ox = 2.0f * u.x - 1.0f;
    float oy = 2.0f * u.y - 1.0f;
    if (ox == 0.0f && oy == 0.0f) return make_float2(0.0f, 0.0f);
    // theta = (pi/4)(oy/ox), or pi/2 - (pi/4)(ox/oy), whose cos and sin are the sin and cos of
    // (pi/4)(ox/oy): either way an angle within pi/4 (trig.h).
    if (fabs(ox) > fabs(oy)) {
        float2 sc = sincos_quarter_pi(oy / ox);
        return make_float2(ox * sc.y, ox * sc.x);
    }
    float2 sc = sincos_quarter_pi(ox / oy);
    return make_float2(oy * sc.x, oy * sc.y);
}

#ifdef __OPENCL_C_VERSION__
// sample_uniform_disk_concentric in eight lanes (kernels/shared/integrator/path_lanes.h).
MLT_FN void sample_uniform_disk_concentric8(float8 u1, float8 u2, float8* x, float8* y) {
    const float8 ox = 2.0f * u1 - 1.0f, oy = 2.0f * u2 - 1.0f;
    const int8 wide = fabs(ox) > fabs(oy);
    float8 s, c;
    sincos_quarter_pi8(select(ox / oy, oy / ox, wide), &s, &c);
    const int8 centre = (ox == 0.0f) & (oy == 0.0f);
    *x = select(select(oy * s, ox * c, wide), (float8)(0.0f), centre);
    *y = select(select(oy * c, ox * s, wide), (float8)(0.0f), centre);
}
#endif

// Do two directions of the local frame (z = normal) lie strictly on the same side of the surface?
MLT_FN int same_hemisphere(float3 a, float3 b) {
    return a.z * b.z > 0.0f;
}

// A direction in the upper hemisphere (z >= 0) with density cosine_hemisphere_pdf(z).
MLT_FN float3 sample_cosine_hemisphere(float2 u) {
    float2 d = sample_uniform_disk_concentric(u);
    float z = sqrt(fmax(0.0f, 1.0f - d.x * d.x - d.y * d.y));
    return make_float3(d.x, d.y, z);
}

// Solid-angle density of sample_cosine_hemisphere; cos_theta may be negative (density zero).
MLT_FN float cosine_hemisphere_pdf(float cos_theta) {
    return fmax(cos_theta, 0.0f) * MLT_INV_PI;
}

MLT_FN float3 sample_uniform_sphere(float2 u) {
    float z = 1.0f - 2.0f * u.x;
    float r = sqrt(fmax(0.0f, 1.0f - z * z));
    float2 sc = sincos_2pi(u.y); // phi = 2 pi u1
    return make_float3(r * sc.y, r * sc.x, z);
}

MLT_FN float uniform_sphere_pdf(void) {
    return MLT_INV_4PI;
}

// A direction within angle theta_max of +z, cos_theta_max in [-1, 1).
MLT_FN float3 sample_uniform_cone(float2 u, float cos_theta_max) {
    float cos_theta = (1.0f - u.x) + u.x * cos_theta_max;
    float sin_theta = sqrt(fmax(0.0f, 1.0f - cos_theta * cos_theta));
    float2 sc = sincos_2pi(u.y); // phi = 2 pi u1
    return make_float3(sin_theta * sc.y, sin_theta * sc.x, cos_theta);
}

// Density of sample_uniform_cone. A cone of zero solid angle (cos_theta_max >= 1) is a delta
// direction, which has no finite density: 0 is returned and the caller must treat it as such.
MLT_FN float uniform_cone_pdf(float cos_theta_max) {
    float solid_angle = 2.0f * MLT_PI * (1.0f - cos_theta_max);
    return solid_angle > 0.0f ? 1.0f / solid_angle : 0.0f;
}

// Uniform barycentrics (b1, b2) of a triangle (p0, p1, p2): the point is
// p0 (1 - b1 - b2) + p1 b1 + p2 b2. Density 1 / area in area measure.
MLT_FN float2 sample_uniform_triangle(float2 u) {
    float b1, b2;
    if (u.x < u.y) {
        b1 = 0.5f * u.x;
        b2 = u.y - b1;
    } else {
        b2 = 0.5f * u.y;
        b1 = u.x - b2;
    }
    return make_float2(b1, b2);
}

#endif // MLTEDIT_SAMPLING_H
