// dual.h: values with a count of delta factors, ALGORITHM.md §2 "Delta lobes".
//
// A BSDF value, pdf or contribution is represented as (n, v): n Dirac-delta factors times a finite
// v. Products add n and multiply v; sums keep the larger n (adding v on ties); v == 0 is zero
// whatever n is. A quotient g / p is v_g / v_p when the counts agree and 0 when g has fewer
// (g can never have more: every delta factor of a contribution comes with a delta pdf factor of
// the technique that sampled it).
#ifndef MLTEDIT_DUAL_H
#define MLTEDIT_DUAL_H

#include "kernels/shared/core/compat.h"

typedef struct {
    int n;
    float v;
} DualF;

typedef struct {
    int n;
    float3 v;
} DualRGB;

MLT_FN DualF dual_f(int n, float v) {
    DualF d;
    d.n = v == 0.0f ? 0 : n;
    d.v = v;
    return d;
}

MLT_FN DualRGB dual_rgb(int n, float3 v) {
    DualRGB d;
    d.n = (v.x == 0.0f && v.y == 0.0f && v.z == 0.0f) ? 0 : n;
    d.v = v;
    return d;
}

MLT_FN int dual_rgb_is_zero(DualRGB a) {
    return a.v.x == 0.0f && a.v.y == 0.0f && a.v.z == 0.0f;
}

MLT_FN DualF dual_mul(DualF a, DualF b) {
    return dual_f(a.n + b.n, a.v * b.v);
}

MLT_FN DualRGB dual_rgb_mul(DualRGB a, DualRGB b) {
    return dual_rgb(a.n + b.n, a.v * b.v);
}

MLT_FN DualRGB dual_rgb_scale(DualRGB a, float s) {
    return dual_rgb(a.n, a.v * s);
}

MLT_FN DualF dual_add(DualF a, DualF b) {
    if (a.v == 0.0f) return b;
    if (b.v == 0.0f) return a;
    if (a.n > b.n) return a;
    if (b.n > a.n) return b;
    return dual_f(a.n, a.v + b.v);
}

MLT_FN DualRGB dual_rgb_add(DualRGB a, DualRGB b) {
    if (dual_rgb_is_zero(a)) return b;
    if (dual_rgb_is_zero(b)) return a;
    if (a.n > b.n) return a;
    if (b.n > a.n) return b;
    return dual_rgb(a.n, a.v + b.v);
}

// g / p under the delta rule; 0 when p is zero.
MLT_FN float3 dual_rgb_div(DualRGB g, DualF p) {
    MLT_ASSERT(dual_rgb_is_zero(g) || p.v == 0.0f || g.n <= p.n);
    if (p.v == 0.0f || dual_rgb_is_zero(g) || g.n != p.n) return make_float3(0.0f, 0.0f, 0.0f);
    return g.v / p.v;
}

MLT_FN float dual_div(DualF g, DualF p) {
    MLT_ASSERT(g.v == 0.0f || p.v == 0.0f || g.n <= p.n);
    if (p.v == 0.0f || g.v == 0.0f || g.n != p.n) return 0.0f;
    return g.v / p.v;
}

#endif // MLTEDIT_DUAL_H
