// mlt_chain.h: the pieces of a Kelemen PSSMLT chain (ALGORITHM.md §3) that are not path tracing:
// the small-step mutation, the target function I and the splat of a state, and 64-bit fixed-point
// splatting.
//
// Mutations are eager (every coordinate, every step; d is small) and symmetric, so the acceptance
// is a = min(1, I(u', r') / I(u, r)). Small steps use Kelemen's exponential perturbation between
// MltParams.s1 and s2, wrapped into [0, 1): by default 1/512 and 1/32, chosen by measurement of
// the final images (issue 11, README "Chains": against 1/1024 and 1/16, ours' relMSE fell 2-12 %
// on every bench case and PSSMLT's 3-8 %; 1/64 and 1/128 for s2 lost).
// Splats are expected values: the proposal with weight a (a + 1 for a large step under
// ALGORITHM.md §3.1), the current state with 1 - a, each as C(state) / I(state) times
// m = I / (I + lambda b') <= 1 (§3.1's balance heuristic between the chain and the large steps;
// m = 1 for plain Kelemen). Because I is a luminance of the splatted quantity, every component of
// C / I is bounded (by 1 / 0.0722 for I = Y(c), and twice that for the pair target); with the
// weights of one step summing to at most 2, a fixed point accumulator with a scale chosen by the
// host from the total weight cannot overflow; any component beyond MltParams.splat_bound per unit
// weight is clamped and counted all the same.
#ifndef MLTEDIT_MLT_CHAIN_H
#define MLTEDIT_MLT_CHAIN_H

#include "kernels/shared/integrator/path_sampler.h"
#include "kernels/shared/core/rng.h"
#include "kernels/shared/core/types.h"
#include "kernels/shared/core/vecmath.h"

// Kelemen et al. 2002: a step of size s2 * (s1 / s2)^u, up or down, wrapped into [0, 1). One
// 64-bit draw serves both choices: u is its top 24 bits, the direction its lowest bit (a full-
// avalanche mixer makes them independent). log2_ratio = log2(s2 / s1), hoisted by the caller.
// The move with the other direction bit undoes this one, so the proposal is symmetric whatever
// the law of the step size: that is all the acceptance a = min(1, I'/I) needs.
MLT_FN float mlt_mutate(float x, float s2, float log2_ratio, ulong bits) {
    float dv = s2 * exp2(-log2_ratio * u01_from_bits(bits));
    if ((bits & 1ul) != 0ul) {
        x += dv;
        if (x >= 1.0f) x -= 1.0f;
    } else {
        x -= dv;
        if (x < 0.0f) x += 1.0f;
    }
    // Rounding can land exactly on 1 (x - dv = -tiny, + 1); [0, 1) is the domain.
    return x < 1.0f ? x : 0.0f;
}

MLT_FN float3 abs3(float3 v) {
    return fabs(v);
}

// Raster dimensions (u0, u1) of bootstrap sample i: uniform within tile i mod (gw * gh) of a
// gw x gh grid over [0, 1)^2, from the sample's own dimensions 0 and 1. Every batch's pool covers
// each tile equally often, so it is a stratified estimate of mean(I) (b without the variance
// between pixels, which a visible light makes dominant) and, drawn from in proportion to I, still
// an exactly unbiased start (each stratum weighted by its area).
MLT_FN float2 mlt_stratified_raster(ulong key, uint i, uint gw, uint gh) {
    uint g = i % (gw * gh);
    float u0 = ((float)(g % gw) + hash_uniform(key, 0u)) / (float)gw;
    float u1 = ((float)(g / gw) + hash_uniform(key, 1u)) / (float)gh;
    const float below_one = 0.99999994f; // rounding may reach 1; the domain is [0, 1)
    return make_float2(fmin(u0, below_one), fmin(u1, below_one));
}

// Importance-sampled large steps (MltParams.large_by_importance): pixel_cdf[j] is the sum of the
// integer widths of pixels 0..j (host: importance_pixel_cdf), T = pixel_cdf[pixels - 1] their
// total. A large step picks pixel j with probability width_j / T: the first j with
// pixel_cdf[j] > t, t = floor(bits * T / 2^32) for 32 uniform bits.
MLT_FN uint mlt_sample_pixel(MLT_GLOBAL const uint* pixel_cdf, uint pixels, uint bits) {
    const uint t = (uint)(((ulong)bits * (ulong)pixel_cdf[pixels - 1u]) >> 32);
    uint lo = 0u, hi = pixels - 1u;
    while (lo < hi) {
        const uint mid = lo + (hi - lo) / 2u;
        if (pixel_cdf[mid] > t)
            hi = mid;
        else
            lo = mid + 1u;
    }
    return lo;
}

// q_j: the density of that choice over the raster, relative to uniform (its mean over the
// pixels is 1), width_j * pixels / T. Every width is at least 1, so q_j > 0 everywhere.
MLT_FN float mlt_pixel_density(MLT_GLOBAL const uint* pixel_cdf, uint pixels, uint j) {
    const uint below = j > 0u ? pixel_cdf[j - 1u] : 0u;
    return (float)(pixel_cdf[j] - below) * ((float)pixels / (float)pixel_cdf[pixels - 1u]);
}

// Pixel index j(u) of raster position (u0 * width, u1 * height).
MLT_FN uint mlt_pixel(const SceneInfo* info, float u0, float u1) {
    uint x = (uint)(u0 * (float)info->width);
    uint y = (uint)(u1 * (float)info->height);
    x = x < info->width ? x : info->width - 1u;
    y = y < info->height ? y : info->height - 1u;
    return y * info->width + x;
}

// The target I of a path result (ALGORITHM.md §4). `importance` is the step-2 pixel factor
// Y(|D~_j|) + eps of the state's pixel (1 for the other targets).
MLT_FN float mlt_target(uint target, const PathResult* pr, float importance) {
    if (target == MLT_TARGET_LUMINANCE) return luminance(pr->c[0]);
    if (target == MLT_TARGET_DIFFERENCE) return luminance(abs3(pr->c[1] - pr->c[0]));
    return 0.5f * (luminance(pr->c[0]) + luminance(pr->c[1])) * importance;
}

MLT_FN int finite3(float3 v) {
    return isfinite(v.x) && isfinite(v.y) && isfinite(v.z);
}

// Clamps every component of a splat's value per unit weight to +-bound, counting each one
// clamped in *clamped. Finite values never need it (the bounds above); it keeps the fixed-point
// films from overflowing whatever a path returned. Per unit weight, not per splat: a pool splat's
// weight correction can be far above 1 under a time budget (mlt_pool_splat), and clamping its
// product would bias it.
MLT_FN float3 mlt_clamp3(float3 v, float bound, uint* clamped) {
    *clamped += (uint)(fabs(v.x) > bound) + (uint)(fabs(v.y) > bound) + (uint)(fabs(v.z) > bound);
    const float3 b = make_float3(bound, bound, bound);
    return fmin(fmax(v, -b), b);
}

#ifdef __OPENCL_C_VERSION__
// *p += v on a 64-bit fixed-point film entry, exact modulo 2^64 either way (issue 14):
// - with cl_khr_int64_base_atomics, one atom_add;
// - without it (the host builds with -DMLT_SPLIT_ATOMICS: rusticl, several GPUs), two 32-bit
//   atomic adds. The low word's add returns its old value, from which the carry out of it
//   follows (old + lo wraps iff old + lo < old); the high word gets hi + carry. Over any set of
//   adds in any order the low word wraps exactly floor((L0 + sum lo) / 2^32) times, so the high
//   word ends at H0 + sum hi + that count: the same 64 bits as the int64 path, hence the same
//   image. The two words are not updated together, so the entry is only read after the kernel
//   (the films are). The words' order is the device's byte order (__ENDIAN_LITTLE__).
MLT_FN void mlt_atomic_add64(__global long* p, long v) {
#ifdef MLT_SPLIT_ATOMICS
    __global uint* w = (__global uint*)p;
#ifdef __ENDIAN_LITTLE__
    __global uint* lo_word = w;
    __global uint* hi_word = w + 1;
#else
    __global uint* lo_word = w + 1;
    __global uint* hi_word = w;
#endif
    const ulong u = (ulong)v;
    const uint lo = (uint)u, hi = (uint)(u >> 32);
    const uint old = atomic_add(lo_word, lo);
    atomic_add(hi_word, hi + (old + lo < old ? 1u : 0u));
#else
    atom_add(p, v);
#endif
}

// The proposals of a step for every coordinate of a state, from the chain's stream. Each 64-bit
// draw serves two coordinates: in each group of eight coordinates from 8g, coordinate 8g + i
// (i < 4) takes bits 40..63 (its 24-bit uniform) and bit 0 (a small step's direction) of draw
// counter + 4g + i, and coordinate 8g + 4 + i takes bits 16..39 and bit 1 of the same draw.
// Disjoint bits of a full-avalanche mixer: independent coordinates. A group is computed four
// lanes wide; a last, partial group stores only its coordinates, and the counter moves past
// whole groups. Issue 12: half the hashes (their 64-bit multiplies have no AVX2 vector form)
// gave PSSMLT +2.7 % mutations/s on veach-mis (medians of 6 interleaved runs); exp2 is most of
// what remains. PoCL does not vectorise a work-item's own loops; eight-wide lanes measured slower
// than four (0.56 against 0.64 M mutations/s, medians), and slowed the path tracing around it:
// 512-bit 64-bit multiplies, which on this Xeon probably lower the core's clock
// (bench/results/throughput-issue12.md).
MLT_FN uint mlt_group_draws(uint dims) {
    return (dims + 7u) / 8u * 4u;
}

// The two halves of a group's draws: bits 40..63 and 16..39 as uniforms in [0, 1), 24 bits each
// (u01_from_bits4 reads the top 24; shifting by 24 brings bits 16..39 there).
MLT_FN float4 mlt_group_u(ulong4 z, int second) {
    return u01_from_bits4(second ? z << 24 : z);
}

// A large step: every coordinate uniform.
MLT_FN void mlt_uniform_all(__global float* up, uint dims, Rng* r) {
    const uint base = r->counter;
    for (uint d = 0; d < dims; d += 8u) {
        const ulong4 z = hash_bits4(r->key, base + d / 2u);
        const float4 lo = mlt_group_u(z, 0), hi = mlt_group_u(z, 1);
        if (d + 8u <= dims) {
            vstore4(lo, 0, up + d);
            vstore4(hi, 0, up + d + 4u);
        } else {
            float v[8];
            vstore4(lo, 0, v);
            vstore4(hi, 0, v + 4);
            for (uint i = 0; d + i < dims; ++i)
                up[d + i] = v[i];
        }
    }
    r->counter = base + mlt_group_draws(dims);
}

// Kelemen's step (mlt_mutate) on four coordinates x from uniforms u and direction bits `up`.
MLT_FN float4 mlt_mutate4(float4 x, float4 u, int4 upward, float s2, float log2_ratio) {
    const float4 dv = s2 * exp2(-log2_ratio * u);
    x += select(-dv, dv, upward);
    x = select(x, x - 1.0f, x >= 1.0f); // only upward lanes can reach 1
    x = select(x, x + 1.0f, x < 0.0f);  // only downward lanes can fall below 0
    return select((float4)(0.0f), x, x < 1.0f);
}

// A small step: Kelemen's step of every coordinate, lane for lane the arithmetic of mlt_mutate.
MLT_FN void mlt_mutate_all(__global const float* uc, __global float* up, uint dims, Rng* r,
                           float s2, float log2_ratio) {
    const uint base = r->counter;
    for (uint d = 0; d < dims; d += 8u) {
        const ulong4 z = hash_bits4(r->key, base + d / 2u);
        const int4 up0 = convert_int4(z & 1ul) == 1, up1 = convert_int4(z & 2ul) == 2;
        if (d + 8u <= dims) {
            vstore4(mlt_mutate4(vload4(0, uc + d), mlt_group_u(z, 0), up0, s2, log2_ratio), 0,
                    up + d);
            vstore4(mlt_mutate4(vload4(0, uc + d + 4u), mlt_group_u(z, 1), up1, s2, log2_ratio), 0,
                    up + d + 4u);
        } else {
            float v[8];
            for (uint i = 0; i < 8u; ++i)
                v[i] = d + i < dims ? uc[d + i] : 0.0f;
            vstore4(mlt_mutate4(vload4(0, v), mlt_group_u(z, 0), up0, s2, log2_ratio), 0, v);
            vstore4(mlt_mutate4(vload4(0, v + 4), mlt_group_u(z, 1), up1, s2, log2_ratio), 0,
                    v + 4);
            for (uint i = 0; d + i < dims; ++i)
                up[d + i] = v[i];
        }
    }
    r->counter = base + mlt_group_draws(dims);
}

// Adds w * v to pixel `pixel` of a 3-channel fixed-point film, rounded to the nearest integer.
MLT_FN void mlt_splat3(__global long* film, uint pixel, float3 v, float w, const MltParams* p) {
    __global long* f = film + (size_t)pixel * 3u;
    const float s = p->fixed_scale;
    mlt_atomic_add64(f + 0, (long)rint(v.x * w * s));
    mlt_atomic_add64(f + 1, (long)rint(v.y * w * s));
    mlt_atomic_add64(f + 2, (long)rint(v.z * w * s));
}

// Adds the second moments of one splat (film-A value x, film-B value y, weight w) to the moments
// film: [w, w x^2, w y^2, w x y] per pixel (MLT_MOMENTS_PER_PIXEL longs). x and y come clamped
// (mlt_clamp3), so every term is bounded by |w| splat_bound^2.
MLT_FN void mlt_splat_moments(__global long* film, uint pixel, float3 x, float3 y, float w,
                              const MltParams* p) {
    __global long* f = film + (size_t)pixel * MLT_MOMENTS_PER_PIXEL;
    const float s = p->moment_scale;
    float3 xx = x * x * w, yy = y * y * w, xy = x * y * w;
    mlt_atomic_add64(f + 0, (long)rint(w * s));
    mlt_atomic_add64(f + 1, (long)rint(xx.x * s));
    mlt_atomic_add64(f + 2, (long)rint(xx.y * s));
    mlt_atomic_add64(f + 3, (long)rint(xx.z * s));
    mlt_atomic_add64(f + 4, (long)rint(yy.x * s));
    mlt_atomic_add64(f + 5, (long)rint(yy.y * s));
    mlt_atomic_add64(f + 6, (long)rint(yy.z * s));
    mlt_atomic_add64(f + 7, (long)rint(xy.x * s));
    mlt_atomic_add64(f + 8, (long)rint(xy.y * s));
    mlt_atomic_add64(f + 9, (long)rint(xy.z * s));
}
#endif

#endif // MLTEDIT_MLT_CHAIN_H
