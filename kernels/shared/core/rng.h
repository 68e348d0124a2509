// rng.h: counter-based random numbers, so every stream is a pure function of its key.
//
// Independent-sample path tracing draws dimension d of sample s of pixel p as
// hash_uniform(key(seed, p, s), d): no state, so the image cannot depend on thread count or work
// order (STYLE.md §7). Markov chains use Rng, a (key, counter) pair whose key is
// key(seed, batch, chain) (ALGORITHM.md §3).
#ifndef MLTEDIT_RNG_H
#define MLTEDIT_RNG_H

#include "kernels/shared/core/compat.h"

// SplitMix64's finalizer (Steele, Lea & Flood 2014): a bijective 64-bit mixer with full avalanche.
MLT_FN ulong mix64(ulong z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9UL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebUL;
    return z ^ (z >> 31);
}

// Key of a stream named by three integers (e.g. seed, pixel, sample or seed, batch, chain).
MLT_FN ulong rng_key3(uint a, uint b, uint c) {
    ulong k = mix64((ulong)a * 0x9e3779b97f4a7c15UL + 0x632be59bd9b4e019UL);
    k = mix64(k ^ ((ulong)b * 0xc2b2ae3d27d4eb4fUL));
    return mix64(k ^ ((ulong)c * 0x165667b19e3779f9UL));
}

// Stream domains: the same (seed, a, b) names unrelated streams in different domains, so that
// e.g. a path-traced reference and a Metropolis render with the same seed are independent.
#define MLT_RNG_PATH_TRACE 1u // (seed, pixel, sample)
#define MLT_RNG_BOOTSTRAP 2u  // (seed, batch, bootstrap index)
#define MLT_RNG_CHAIN 3u      // (seed, batch, chain index within the batch)
#define MLT_RNG_START 4u      // (seed, batch, 0): the offset of the batch's systematic start draws

MLT_FN ulong rng_key(uint domain, uint seed, uint a, uint b) {
    return mix64(rng_key3(seed, a, b) ^ ((ulong)domain * 0xa0761d6478bd642fUL));
}

// The top 24 bits of x as a float in [0, 1): exactly representable, never 1.
MLT_FN float u01_from_bits(ulong x) {
    return (float)(uint)(x >> 40) * (1.0f / 16777216.0f);
}

// The 64 bits of dimension d of the stream `key`.
MLT_FN ulong hash_bits(ulong key, uint d) {
    return mix64(key ^ ((ulong)(d + 1u) * 0xd1b54a32d192ed03UL));
}

// Dimension d of the stream `key`.
MLT_FN float hash_uniform(ulong key, uint d) {
    return u01_from_bits(hash_bits(key, d));
}

#ifdef __OPENCL_C_VERSION__
// hash_bits(key, first + i) in lane i, for i = 0..3: the same arithmetic, the uint index wrapping
// as the scalar one does.
MLT_FN ulong4 hash_bits4(ulong key, uint first) {
    const uint4 d = (uint4)(first) + (uint4)(1u, 2u, 3u, 4u);
    ulong4 z = (ulong4)(key) ^ (convert_ulong4(d) * 0xd1b54a32d192ed03UL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9UL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebUL;
    return z ^ (z >> 31);
}

// u01_from_bits in each lane.
MLT_FN float4 u01_from_bits4(ulong4 x) {
    return convert_float4(convert_uint4(x >> 40)) * (1.0f / 16777216.0f);
}

// mix64, rng_key and hash_uniform in eight lanes (kernels/shared/integrator/path_lanes.h): the same
// arithmetic, so lane i's stream is the scalar rng_key(domain, seed, a[i], b[i]).
MLT_FN ulong8 mix64_8(ulong8 z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9UL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebUL;
    return z ^ (z >> 31);
}
MLT_FN ulong8 rng_key8(uint domain, uint seed, uint8 a, uint8 b) {
    const ulong8 k =
        mix64_8((ulong8)(mix64((ulong)seed * 0x9e3779b97f4a7c15UL + 0x632be59bd9b4e019UL)) ^
                (convert_ulong8(a) * 0xc2b2ae3d27d4eb4fUL));
    const ulong8 k2 = mix64_8(k ^ (convert_ulong8(b) * 0x165667b19e3779f9UL));
    return mix64_8(k2 ^ ((ulong)domain * 0xa0761d6478bd642fUL));
}
MLT_FN float8 hash_uniform8(ulong8 key, uint d) {
    const ulong8 z = mix64_8(key ^ ((ulong)(d + 1u) * 0xd1b54a32d192ed03UL));
    return convert_float8(convert_uint8(z >> 40)) * (1.0f / 16777216.0f);
}
#endif

// A sequential stream: the n-th draw is hash_uniform(key, n).
typedef struct {
    ulong key;
    uint counter;
    uint pad;
} Rng;

MLT_FN Rng rng_make(ulong key) {
    Rng r;
    r.key = key;
    r.counter = 0u;
    r.pad = 0u;
    return r;
}

MLT_FN float rng_next(Rng* r) {
    return hash_uniform(r->key, r->counter++);
}

// Draw n of the stream as 64 bits, without advancing it (the caller advances past what it used).
MLT_FN ulong rng_bits(const Rng* r, uint n) {
    return hash_bits(r->key, n);
}

#endif // MLTEDIT_RNG_H
