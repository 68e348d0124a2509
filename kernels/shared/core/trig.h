// trig.h: sine and cosine of the angles the samplers draw, without a general argument reduction.
//
// Why: every sampled direction takes sin and cos of 2 pi u (or of an angle within pi/4), and
// PoCL's sin/cos run libclc's general argument reduction for any |x| > pi/4 (issue 12: 6.4 % of
// the Cornell box's path-tracing samples were in __pocl_argReductionS alone). Here the reduction
// is exact: 4u - rint(4u) is computed without rounding (Sterbenz), so the quadrant is chosen from
// u itself, and only an angle in [-pi/4, pi/4] is left for the polynomials.
//
// The polynomials are the Taylor series of sin and cos through x^9 and x^10: on |x| <= pi/4 the
// first omitted terms are below (pi/4)^11 / 11! = 2e-9 and (pi/4)^12 / 12! = 1e-10, far below a
// float's half ulp, so the error is Horner's rounding, about 1 ulp (tests/test_trig.cpp
// checks 2e-7 absolute against double precision).
#ifndef MLTEDIT_TRIG_H
#define MLTEDIT_TRIG_H

#include "kernels/shared/core/compat.h"

// (sin x, cos x) for x = (pi/4) g, g in [-1, 1].
MLT_FN float2 sincos_quarter_pi(float g) {
    const float x = 0.785398163397448f * g;
    const float z = x * x;
    const float s =
        x * (1.0f + z * (-1.0f / 6.0f +
                         z * (1.0f / 120.0f + z * (-1.0f / 5040.0f + z * (1.0f / 362880.0f)))));
    const float c =
        1.0f +
        z * (-0.5f + z * (1.0f / 24.0f +
                          z * (-1.0f / 720.0f + z * (1.0f / 40320.0f + z * (-1.0f / 3628800.0f)))));
    return make_float2(s, c);
}

// (sin, cos) of 2 pi u for the samplers' u in [0, 1] (the reduction stays exact for |u| < 2^20).
MLT_FN float2 sincos_2pi(float u) {
    const float t = 4.0f * u;       // exact
    const float q = rint(t);        // the nearest quadrant boundary
    const float g = 2.0f * (t - q); // exact: |t - q| <= 1/2, and t, q within a factor 2
    const float2 sc = sincos_quarter_pi(g);
    // 2 pi u = q pi/2 + (pi/4) g: rotate (sin, cos) by q quarter turns.
    const int k = ((int)q) & 3;
    if (k == 0) return sc;
    if (k == 1) return make_float2(sc.y, -sc.x);
    if (k == 2) return make_float2(-sc.x, -sc.y);
    return make_float2(-sc.y, sc.x);
}

#ifdef __OPENCL_C_VERSION__
// sincos_quarter_pi and sincos_2pi in eight lanes (kernels/shared/integrator/path_lanes.h): the
// same polynomials and quarter turns, the quadrant chosen by selects and sign flips instead of
// branches.
MLT_FN void sincos_quarter_pi8(float8 g, float8* s_out, float8* c_out) {
    const float8 x = 0.785398163397448f * g;
    const float8 z = x * x;
    *s_out = x * (1.0f + z * (-1.0f / 6.0f + z * (1.0f / 120.0f +
                                                  z * (-1.0f / 5040.0f + z * (1.0f / 362880.0f)))));
    *c_out =
        1.0f +
        z * (-0.5f + z * (1.0f / 24.0f +
                          z * (-1.0f / 720.0f + z * (1.0f / 40320.0f + z * (-1.0f / 3628800.0f)))));
}

MLT_FN void sincos_2pi8(float8 u, float8* s_out, float8* c_out) {
    const float8 t = 4.0f * u;
    const float8 q = rint(t);
    float8 s, c;
    sincos_quarter_pi8(2.0f * (t - q), &s, &c);
    // Quarter turn k: (s, c), (c, -s), (-s, -c), (-c, s).
    const int8 k = convert_int8(q) & 3;
    const int8 swap = (k & 1) != 0;
    const float8 ss = select(s, c, swap), cc = select(c, s, swap);
    *s_out = as_float8(as_int8(ss) ^ ((k & 2) << 30));
    *c_out = as_float8(as_int8(cc) ^ (((k + 1) & 2) << 30));
}
#endif

#endif // MLTEDIT_TRIG_H
