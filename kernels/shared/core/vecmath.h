// vecmath.h: small vector helpers shared by host and kernels (luminance, frames, reflection).
#ifndef MLTEDIT_VECMATH_H
#define MLTEDIT_VECMATH_H

#include "kernels/shared/core/compat.h"

// Rec.709 luminance, ALGORITHM.md §1.
MLT_FN float luminance(float3 c) {
    return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z;
}

MLT_FN float max_component(float3 c) {
    return fmax(c.x, fmax(c.y, c.z));
}

MLT_FN float3 load_float3(const MLT_GLOBAL float* p) {
    return make_float3(p[0], p[1], p[2]);
}

MLT_FN float3 load_float3_private(const float* p) {
    return make_float3(p[0], p[1], p[2]);
}

MLT_FN float sqr(float x) {
    return x * x;
}

MLT_FN float safe_sqrt(float x) {
    return sqrt(fmax(x, 0.0f));
}

// An orthonormal frame around n (Duff et al. 2017, "Building an orthonormal basis, revisited").
typedef struct {
    float3 s, t, n;
} Frame;

MLT_FN Frame frame_from_normal(float3 n) {
    float sign = n.z >= 0.0f ? 1.0f : -1.0f;
    float a = -1.0f / (sign + n.z);
    float b = n.x * n.y * a;
    Frame f;
    f.s = make_float3(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
    f.t = make_float3(b, sign + n.y * n.y * a, -n.y);
    f.n = n;
    return f;
}

MLT_FN float3 frame_to_local(Frame f, float3 v) {
    return make_float3(dot(v, f.s), dot(v, f.t), dot(v, f.n));
}

MLT_FN float3 frame_to_world(Frame f, float3 v) {
    return f.s * v.x + f.t * v.y + f.n * v.z;
}

#endif // MLTEDIT_VECMATH_H
