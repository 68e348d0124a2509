// path_state.h: what the path sampler (path_sampler.h) carries from vertex to vertex, per scene,
// and how it adds a contribution (ALGORITHM.md §2).
//
// Running state per scene s along the traced path: T[s] = prod f_s |cos| (throughput, dual),
// P[s] = prod_{i<=current} pdf_s(w_i), P_prev[s] = the same product without the last factor, and
// prev_delta[s] = "the previous vertex is pure delta in s".
//
// All three are stored divided by one common running scale (the same for every scene and
// technique), which cancels in every contribution g / denom: after each bounce they are divided
// by the largest new P[s].v, so max_s P[s].v = 1 and each stored T[s] is at most the raw ratio
// T[s] / P[s], the scene's own throughput over its pdf (with one scene, T is exactly the usual
// prod f |cos| / pdf and P = 1). The raw products do not fit a float: a near-specular rough lobe
// (GGX alpha 0.001, the coffee scene's coateddiffuse) has f and pdf of 1e5 to 1e7 per bounce at
// grazing angles, so after about 8 such bounces both overflow, and g / denom = inf / inf was NaN
// although the ratio itself is close to 1.
#ifndef MLTEDIT_PATH_STATE_H
#define MLTEDIT_PATH_STATE_H

#include "kernels/shared/core/dual.h"

#define MLT_MAX_SCENES 2

typedef struct {
    float3 c[MLT_MAX_SCENES]; // C^h_r (S) in c[0], C^f_r (T) in c[1]; radiance per sample
    uint rays;                // rays cast (closest hit and shadow), for throughput figures
} PathResult;

typedef struct {
    DualRGB T[MLT_MAX_SCENES];      // throughput prod f_s |cos|, over the common scale
    DualF P[MLT_MAX_SCENES];        // prod pdf_s(w_i) up to the current vertex, over the scale
    DualF P_prev[MLT_MAX_SCENES];   // the same product without its last factor
    int prev_delta[MLT_MAX_SCENES]; // the previous vertex is pure delta in s (no NEE there)
    float eta_scale; // product of bsdf_eta_scale along the traced path (Russian roulette only)
} PathState;

// Nothing gathered yet; the state at the camera vertex.
MLT_FN void path_start(PathResult* res, PathState* st) {
    res->rays = 0u;
    for (uint s = 0; s < MLT_MAX_SCENES; ++s) {
        res->c[s] = make_float3(0.0f, 0.0f, 0.0f);
        st->T[s] = dual_rgb(0, make_float3(1.0f, 1.0f, 1.0f));
        st->P[s] = dual_f(0, 1.0f);
        st->P_prev[s] = dual_f(0, 1.0f);
        st->prev_delta[s] =
            1; // the camera vertex does no NEE: directly seen lights have no nee technique
    }
    st->eta_scale = 1.0f;
}

// Adds g[s] / denom for every scene s (ALGORITHM.md §2, C^g_r).
MLT_FN void path_add(PathResult* res, uint ns, const DualRGB* g, DualF denom) {
    for (uint s = 0; s < ns; ++s)
        res->c[s] += dual_rgb_div(g[s], denom);
}

// Emitted radiance Le reached by BSDF sampling (or seen from the camera). pl is the light's
// solid-angle pdf at the previous vertex, selection included: every scene's bsdf technique
// (P[s]) and, where the previous vertex did NEE in s, its nee technique (P_prev[s] pl) could
// have produced this path.
MLT_FN void path_add_emission(PathResult* res, const PathState* st, uint ns, DualRGB Le, DualF pl) {
    DualRGB g[MLT_MAX_SCENES];
    DualF denom = dual_f(0, 0.0f);
    for (uint s = 0; s < ns; ++s) {
        g[s] = dual_rgb_mul(st->T[s], Le);
        denom = dual_add(denom, st->P[s]);
        if (!st->prev_delta[s]) denom = dual_add(denom, dual_mul(st->P_prev[s], pl));
    }
    path_add(res, ns, g, denom);
}

// Extends the state by the sampled direction: T[s] times f[s] |cos theta_i|, P[s] times pdf[s],
// then everything divided by the new common scale (the header comment), the largest new P[s].v.
// It is 0 only if every new product underflowed (two scenes whose pdfs differ by more than the
// float range); there is then nothing to normalise and the scale stays as it is. nondelta[s]:
// the vertex left behind has a non-delta part in s. Returns whether some throughput is nonzero.
MLT_FN int path_extend(PathState* st, uint ns, const DualRGB* f, const DualF* pdf, float cos_wi,
                       const int* nondelta) {
    DualF P_new[MLT_MAX_SCENES];
    float lambda = 0.0f;
    for (uint s = 0; s < ns; ++s) {
        P_new[s] = dual_mul(st->P[s], pdf[s]);
        lambda = fmax(lambda, P_new[s].v);
    }
    if (!(lambda > 0.0f)) lambda = 1.0f;
    int alive = 0;
    for (uint s = 0; s < ns; ++s) {
        DualRGB t = dual_rgb_scale(dual_rgb_mul(st->T[s], f[s]), cos_wi);
        st->T[s] = dual_rgb(t.n, t.v / lambda);
        st->P_prev[s] = dual_f(st->P[s].n, st->P[s].v / lambda);
        st->P[s] = dual_f(P_new[s].n, P_new[s].v / lambda);
        st->prev_delta[s] = !nondelta[s];
        alive |= !dual_rgb_is_zero(st->T[s]);
    }
    return alive;
}

#endif // MLTEDIT_PATH_STATE_H
