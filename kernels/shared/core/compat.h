// compat.h: the one qualifier layer that lets every header under kernels/shared/ compile both as
// OpenCL C 1.2 (inside the kernels) and as C++17 (on the host, where Catch2 tests the same code).
//
// Shared code uses OpenCL's spelling: float3 with operators, dot/cross/normalize/length, uint,
// ulong, fmin/fmax/clamp. On the host those names are supplied below. Address-space qualifiers are
// written MLT_GLOBAL / MLT_CONSTANT and vanish on the host.
#ifndef MLTEDIT_COMPAT_H
#define MLTEDIT_COMPAT_H

#ifdef __OPENCL_C_VERSION__
// ----------------------------------------------------------------------------- OpenCL C 1.2
#ifndef MLT_SPLIT_ATOMICS
#pragma OPENCL EXTENSION cl_khr_int64_base_atomics : enable
#endif
#define MLT_FN inline
#define MLT_GLOBAL __global
#define MLT_CONSTANT __constant
#define make_float3(x, y, z) ((float3)((x), (y), (z)))
#define make_float2(x, y) ((float2)((x), (y)))
#define MLT_INF INFINITY
#define MLT_ASSERT(c)
#define MLT_SPLAT4(s) ((float4)(s))                   // a float4 of four equal lanes
#define MLT_LANES4 ((float4)(0.0f, 1.0f, 2.0f, 3.0f)) // each lane's index

#else
// ----------------------------------------------------------------------------- C++17 host
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#define MLT_FN inline
#define MLT_GLOBAL
#define MLT_CONSTANT
#define MLT_INF std::numeric_limits<float>::infinity()
#define MLT_ASSERT(c) assert(c)
#define MLT_SPLAT4(s) splat4(s)
#define MLT_LANES4 (float4{0.0f, 1.0f, 2.0f, 3.0f})

typedef uint32_t uint;
typedef uint64_t ulong;

// Float overloads of the C math functions in the global namespace, as OpenCL has them.
using std::acos;
using std::atan2;
using std::ceil;
using std::cos;
using std::exp;
using std::exp2;
using std::fabs;
using std::floor;
using std::fma;
using std::fmax;
using std::fmin;
using std::isfinite;
using std::isinf;
using std::isnan;
using std::log;
using std::log2;
using std::pow;
using std::sin;
using std::sqrt;
using std::tan;

struct float2 {
    float x, y;
};
struct float3 {
    float x, y, z;
};
inline float2 make_float2(float x, float y) {
    return float2{x, y};
}
inline float3 make_float3(float x, float y, float z) {
    return float3{x, y, z};
}

inline float3 operator+(float3 a, float3 b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline float3 operator-(float3 a, float3 b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline float3 operator-(float3 a) {
    return {-a.x, -a.y, -a.z};
}
inline float3 operator*(float3 a, float3 b) {
    return {a.x * b.x, a.y * b.y, a.z * b.z};
}
inline float3 operator/(float3 a, float3 b) {
    return {a.x / b.x, a.y / b.y, a.z / b.z};
}
inline float3 operator*(float3 a, float s) {
    return {a.x * s, a.y * s, a.z * s};
}
inline float3 operator*(float s, float3 a) {
    return {a.x * s, a.y * s, a.z * s};
}
inline float3 operator/(float3 a, float s) {
    return {a.x / s, a.y / s, a.z / s};
}
inline float3& operator+=(float3& a, float3 b) {
    return a = a + b;
}
inline float3& operator-=(float3& a, float3 b) {
    return a = a - b;
}
inline float3& operator*=(float3& a, float3 b) {
    return a = a * b;
}
inline float3& operator*=(float3& a, float s) {
    return a = a * s;
}
inline float dot(float3 a, float3 b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline float3 cross(float3 a, float3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(float3 a) {
    return std::sqrt(dot(a, a));
}
inline float3 normalize(float3 a) {
    return a / length(a);
}
inline float3 fmin(float3 a, float3 b) {
    return {std::fmin(a.x, b.x), std::fmin(a.y, b.y), std::fmin(a.z, b.z)};
}
inline float3 fmax(float3 a, float3 b) {
    return {std::fmax(a.x, b.x), std::fmax(a.y, b.y), std::fmax(a.z, b.z)};
}
inline float3 fabs(float3 a) {
    return {std::fabs(a.x), std::fabs(a.y), std::fabs(a.z)};
}
inline float clamp(float x, float lo, float hi) {
    return std::fmin(std::fmax(x, lo), hi);
}
inline float3 sqrt(float3 a) {
    return {std::sqrt(a.x), std::sqrt(a.y), std::sqrt(a.z)};
}
inline float3 exp(float3 a) {
    return {std::exp(a.x), std::exp(a.y), std::exp(a.z)};
}
// float4 and int4: what the packed triangle test uses (intersect.h), lane by lane in the same order
// of operations as OpenCL's, so host tests see the kernels' rounding. Relational functions give
// OpenCL's vector truth (-1 or 0 per lane); select and any read a lane's most significant bit, as
// OpenCL's vector forms do.
struct float4 {
    float x, y, z, w;
};
struct int4 {
    int x, y, z, w;
};
template <typename F> inline float4 lanes4(float4 a, float4 b, F f) {
    return {f(a.x, b.x), f(a.y, b.y), f(a.z, b.z), f(a.w, b.w)};
}
template <typename F> inline int4 truth4(float4 a, float4 b, F f) {
    return {f(a.x, b.x) ? -1 : 0, f(a.y, b.y) ? -1 : 0, f(a.z, b.z) ? -1 : 0, f(a.w, b.w) ? -1 : 0};
}
inline float4 splat4(float s) {
    return {s, s, s, s};
}
inline float4 operator+(float4 a, float4 b) {
    return lanes4(a, b, [](float p, float q) { return p + q; });
}
inline float4 operator-(float4 a, float4 b) {
    return lanes4(a, b, [](float p, float q) { return p - q; });
}
inline float4 operator*(float4 a, float4 b) {
    return lanes4(a, b, [](float p, float q) { return p * q; });
}
inline float4 operator/(float4 a, float4 b) {
    return lanes4(a, b, [](float p, float q) { return p / q; });
}
inline float4 operator-(float4 a) {
    return {-a.x, -a.y, -a.z, -a.w};
}
inline float4 operator-(float4 a, float s) {
    return a - splat4(s);
}
inline float4 operator*(float4 a, float s) {
    return a * splat4(s);
}
inline float4 operator*(float s, float4 a) {
    return splat4(s) * a;
}
inline float4 operator/(float s, float4 a) {
    return splat4(s) / a;
}
inline float4 fmin(float4 a, float4 b) {
    return lanes4(a, b, [](float p, float q) { return std::fmin(p, q); });
}
inline float4 fmax(float4 a, float4 b) {
    return lanes4(a, b, [](float p, float q) { return std::fmax(p, q); });
}
inline float4 fmin(float4 a, float s) {
    return fmin(a, splat4(s));
}
inline float4 fmax(float4 a, float s) {
    return fmax(a, splat4(s));
}
inline float4 fma(float4 a, float4 b, float4 c) {
    return {std::fma(a.x, b.x, c.x), std::fma(a.y, b.y, c.y), std::fma(a.z, b.z, c.z),
            std::fma(a.w, b.w, c.w)};
}
inline int4 isequal(float4 a, float4 b) {
    return truth4(a, b, [](float p, float q) { return p == q; });
}
inline int4 isless(float4 a, float4 b) {
    return truth4(a, b, [](float p, float q) { return p < q; });
}
inline int4 islessequal(float4 a, float4 b) {
    return truth4(a, b, [](float p, float q) { return p <= q; });
}
inline int4 isgreater(float4 a, float4 b) {
    return truth4(a, b, [](float p, float q) { return p > q; });
}
inline int4 isgreaterequal(float4 a, float4 b) {
    return truth4(a, b, [](float p, float q) { return p >= q; });
}
inline int4 operator|(int4 a, int4 b) {
    return {a.x | b.x, a.y | b.y, a.z | b.z, a.w | b.w};
}
inline int4 operator&(int4 a, int4 b) {
    return {a.x & b.x, a.y & b.y, a.z & b.z, a.w & b.w};
}
inline int4 operator~(int4 a) {
    return {~a.x, ~a.y, ~a.z, ~a.w};
}
inline float4 select(float4 a, float4 b, int4 c) {
    return {c.x < 0 ? b.x : a.x, c.y < 0 ? b.y : a.y, c.z < 0 ? b.z : a.z, c.w < 0 ? b.w : a.w};
}
inline int any(int4 c) {
    return (c.x | c.y | c.z | c.w) < 0;
}
inline float4 vload4(size_t offset, const float* p) {
    p += 4 * offset;
    return {p[0], p[1], p[2], p[3]};
}
inline int4 vload4(size_t offset, const int* p) {
    p += 4 * offset;
    return {p[0], p[1], p[2], p[3]};
}
inline void vstore4(float4 v, size_t offset, float* p) {
    p += 4 * offset;
    p[0] = v.x;
    p[1] = v.y;
    p[2] = v.z;
    p[3] = v.w;
}
// float8: the 8-wide BVH's slab test, lane by lane as OpenCL's.
struct float8 {
    float s[8];
};
template <typename F> inline float8 lanes8(float8 a, float8 b, F f) {
    float8 r;
    for (int i = 0; i < 8; ++i)
        r.s[i] = f(a.s[i], b.s[i]);
    return r;
}
inline float8 splat8(float v) {
    float8 r;
    for (int i = 0; i < 8; ++i)
        r.s[i] = v;
    return r;
}
inline float8 operator-(float8 a, float v) {
    return lanes8(a, splat8(v), [](float p, float q) { return p - q; });
}
inline float8 operator*(float8 a, float v) {
    return lanes8(a, splat8(v), [](float p, float q) { return p * q; });
}
inline float8 fmin(float8 a, float8 b) {
    return lanes8(a, b, [](float p, float q) { return std::fmin(p, q); });
}
inline float8 fmax(float8 a, float8 b) {
    return lanes8(a, b, [](float p, float q) { return std::fmax(p, q); });
}
inline float8 fmin(float8 a, float v) {
    return fmin(a, splat8(v));
}
inline float8 fmax(float8 a, float v) {
    return fmax(a, splat8(v));
}
inline float8 vload8(size_t offset, const float* p) {
    float8 r;
    for (int i = 0; i < 8; ++i)
        r.s[i] = p[8 * offset + i];
    return r;
}
inline void vstore8(float8 v, size_t offset, float* p) {
    for (int i = 0; i < 8; ++i)
        p[8 * offset + i] = v.s[i];
}
inline int as_int(float f) {
    int i;
    static_assert(sizeof i == sizeof f, "float is 32 bits");
    __builtin_memcpy(&i, &f, sizeof f);
    return i;
}
inline float as_float(int i) {
    float f;
    __builtin_memcpy(&f, &i, sizeof f);
    return f;
}
inline uint as_uint(float f) {
    return (uint)as_int(f);
}
#endif

// Constants shared by both sides.
#define MLT_PI 3.14159265358979323846f
#define MLT_INV_PI 0.31830988618379067154f
#define MLT_INV_4PI 0.07957747154594766788f

#endif // MLTEDIT_COMPAT_H
