// pssmlt.cl: Kelemen-style Metropolis chains in primary sample space, one chain per work-item,
// single-scene (state u) or two-scene (state (u, r)), ALGORITHM.md §3. No barriers, no local
// memory: chains are independent. Three kernels, run by host/render/pssmlt.cpp:
//   mlt_start  init = 0: I of bootstrap sample i of batch k (u and r from the stream (seed, k, i),
//              the raster dimensions stratified over the image), and its C^h, C^f when the pool
//              is splatted; init = 1: chain c starts at the bootstrap sample the host drew for
//              it, replayed exactly
//   mlt_pool_splat  the pool's samples into the films, once b' is fixed
//   mlt_step   `mutations` Metropolis steps per chain, splatting expected values and counting
//              the states each pixel holds (visits); mlt_step_lanes* the same for eight
//              single-scene chains per work-item, their paths traced in float8 lanes
#include "kernels/shared/integrator/mlt_chain.h"
#include "kernels/shared/integrator/path_lanes.h"

MLT_FN uint mlt_random_scene(float u) {
    return u < 0.5f ? 0u : 1u;
}

// The chains use Russian roulette iff their states carry its dimensions (MltParams.dims): then
// the first of them, else 0 (path_sampler.h).
MLT_FN uint mlt_rr_base(const MltParams* p, const SceneInfo* info) {
    const uint base = MLT_NUM_DIMS(info->max_depth);
    return p->dims > base ? base : 0u;
}

// The path of the state whose raster position is (u0, u1) and whose other samples come from
// `src`, traced with scene r.
MLT_FN PathResult mlt_evaluate(const SceneView* sc, const MltParams* p, const SampleSource* src,
                               float u0, float u1, uint r, uint* pixel) {
    *pixel = mlt_pixel(&sc->info, u0, u1);
    float2 raster = (float2)(u0 * (float)sc->info.width, u1 * (float)sc->info.height);
    return trace_path(sc, src, r, raster, mlt_rr_base(p, &sc->info));
}

MLT_FN float mlt_importance(const MltParams* p, __global const float* importance, uint pixel) {
    return p->target == MLT_TARGET_PAIR ? importance[pixel] : 1.0f;
}

// The large steps' density at `pixel` relative to uniform: q_j when they are drawn by
// importance, else 1.
MLT_FN float mlt_large_density(const MltParams* p, __global const uint* pixel_cdf, uint pixel) {
    return p->large_by_importance ? mlt_pixel_density(pixel_cdf, p->pixels, pixel) : 1.0f;
}

// I of a path result, 0 (and counted) when anything is not finite.
MLT_FN float mlt_checked_target(const MltParams* p, PathResult* pr, float imp, uint* nonfinite) {
    float I = mlt_target(p->target, pr, imp);
    if (!(isfinite(I) && finite3(pr->c[0]) && finite3(pr->c[1]))) {
        ++*nonfinite;
        pr->c[0] = pr->c[1] = (float3)(0.0f);
        return 0.0f;
    }
    return I;
}

// Splats the state (c_s, c_t, I) at `pixel` with weight w, as ALGORITHM.md §4 prescribes per
// target: c / I, (C^f - C^h) / I, or C^f / Q0 and C^h / Q0, each times m = I / (I + lambda b' q),
// the balance heuristic between the chain and the large steps of §3.1 (m = 1 when lambda_b = 0,
// plain Kelemen). q is the large steps' density at the state's pixel relative to uniform: 1, or
// q_j when they are drawn by importance (§3.1 with the large-step density lambda q instead of
// lambda: the chain gives the integral of pi C / (pi + lambda q), the large steps that of
// lambda q C / (pi + lambda q), together that of C). The bootstrap pool, when splatted, is a
// third technique of the same heuristic: n_b uniform samples per batch beside its M mutations add
// lambda_B = n_b / (|R| M) to the uniform density (lambda_boot = lambda_B b'), so m = I / (I +
// lambda b' q + lambda_B b') for every splat, the pool's included; the chain then gives the
// integral of pi C / (pi + ...), the large steps lambda q C / (...), the pool lambda_B C / (...),
// together that of C again (per batch, b' as in §3.1). With lambda_b > 0 the same splat times m
// again goes into film S, the first-order sensitivity to b' that the host's correction
// (b-hat_k / b' - 1) S multiplies (§3.1, step 2): d/db' of b' C / (I + lambda b' q) is
// C I / (I + lambda b' q)^2, the splat times m.
MLT_FN void mlt_splat_state(__global long* film_a, __global long* film_b, __global long* film_s,
                            __global long* moments, const MltParams* p, uint pixel, float3 c_s,
                            float3 c_t, float I, float imp, float q, float w, uint* clamped) {
    if (!(fabs(w) > 0.0f) || !(I > 0.0f)) return; // w < 0: mlt_pool_splat's correction
    const float m = p->lambda_b > 0.0f ? I / (I + p->lambda_b * q + p->lambda_boot) : 1.0f;
    const int pair = p->target == MLT_TARGET_PAIR;
    float3 x, y = (float3)(0.0f);
    if (p->target == MLT_TARGET_LUMINANCE) {
        x = c_s / I;
    } else if (p->target == MLT_TARGET_DIFFERENCE) {
        x = (c_t - c_s) / I;
    } else {
        float q0 = I / imp;
        x = c_t / q0;
        y = c_s / q0;
    }
    x = mlt_clamp3(x * m, p->splat_bound, clamped);
    y = mlt_clamp3(y * m, p->splat_bound, clamped);
    mlt_splat3(film_a, pixel, x, w, p);
    if (pair) mlt_splat3(film_b, pixel, y, w, p);
    if (p->lambda_b > 0.0f) {
        __global long* s = film_s + (size_t)pixel * (pair ? 6u : 3u);
        mlt_splat3(s, 0u, x * m, w, p);
        if (pair) mlt_splat3(s + 3, 0u, y * m, w, p);
    }
    if (p->per_sample) mlt_splat_moments(moments, pixel, x, y, w, p);
}

// One kernel for both uses of the bootstrap stream, so that the path sampler is compiled once
// for them (a device compiles each kernel on its own: Mesa's llvmpipe takes minutes per copy).
// init = 0: work-item id is bootstrap sample i of batch k: its I goes to target_out[id], its pixel
// to pixel_out[id] (for the large steps' pixel density and the variance of their I / q).
// init = 1: work-item id is chain c, which starts at pool sample start[c] of its batch: the same
// sample replayed exactly (the same stream), its u into u_cur and its state into states.
__kernel void mlt_start(MLT_SCENE_KERNEL_ARGS, MltParams p, uint init,
                        __global const float* importance, __global const uint* start,
                        __global float* target_out, __global uint* pixel_out,
                        __global float* pool_c, __global float* u_cur,
                        __global ChainState* states) {
    uint id = p.first + get_global_id(0);
    if (id >= p.last) return;
    SceneView sc = MLT_SCENE_VIEW();
    uint batch, i;
    if (init) {
        batch = id / p.chains_per_batch;
        i = start[id];
    } else {
        batch = id / p.bootstrap_per_batch;
        i = id % p.bootstrap_per_batch;
    }
    SampleSource src;
    src.stored = 0;
    src.key = rng_key(MLT_RNG_BOOTSTRAP, p.seed, batch, i);
    uint r = info.num_scenes == 2u ? mlt_random_scene(hash_uniform(src.key, p.dims)) : 0u;
    uint pixel, nonfinite = 0u;
    float2 raster = mlt_stratified_raster(src.key, i, p.strata_w, p.strata_h);
    PathResult pr = mlt_evaluate(&sc, &p, &src, raster.x, raster.y, r, &pixel);
    float I = mlt_checked_target(&p, &pr, mlt_importance(&p, importance, pixel), &nonfinite);
    if (!init) {
        target_out[id] = I;
        pixel_out[id] = pixel;
        if (p.pool_splat) {
            __global float* c = pool_c + (size_t)id * 6u;
            c[0] = pr.c[0].x, c[1] = pr.c[0].y, c[2] = pr.c[0].z;
            c[3] = pr.c[1].x, c[4] = pr.c[1].y, c[5] = pr.c[1].z;
        }
        return;
    }
    __global float* u = u_cur + (size_t)id * p.dims;
    u[0] = raster.x;
    u[1] = raster.y;
    for (uint d = 2; d < p.dims; ++d)
        u[d] = hash_uniform(src.key, d);
    ChainState st;
    st.target = I;
    st.c_s[0] = pr.c[0].x, st.c_s[1] = pr.c[0].y, st.c_s[2] = pr.c[0].z;
    st.c_t[0] = pr.c[1].x, st.c_t[1] = pr.c[1].y, st.c_t[2] = pr.c[1].z;
    st.pixel = pixel;
    st.scene = r;
    st.rng_counter = 0u;
    st.large_sum = st.large_comp = 0.0f;
    st.pending_w = 0.0f;
    st.pending_n = 0u;
    st.u_in_prop = 0u;
    st.pad = 0u;
    states[id] = st;
}

// Batch `batch`'s films: A, B (the pair target's second), S (with large-step weights) and the
// per-sample moments, each at its batch's offset or at the (unused) start of a 1-entry buffer.
typedef struct {
    __global long *a, *b, *s, *m;
} BatchFilms;

MLT_FN BatchFilms mlt_batch_films(const MltParams* p, uint batch, __global long* film_a,
                                  __global long* film_b, __global long* film_s,
                                  __global long* moments) {
    const size_t offset = (size_t)batch * p->pixels * 3u;
    const int pair = p->target == MLT_TARGET_PAIR;
    BatchFilms f;
    f.a = film_a + offset;
    f.b = film_b + (pair ? offset : 0u);
    f.s = film_s + (p->lambda_b > 0.0f ? offset * (pair ? 2u : 1u) : 0u);
    f.m = moments + (p->per_sample ? (size_t)batch * p->pixels * MLT_MOMENTS_PER_PIXEL : 0u);
    return f;
}

// The bootstrap pool's samples splatted as independent uniform samples, after b' is fixed: weight
// `weight` each, with the same balance-heuristic splat as the chains' (mlt_splat_state), so the
// pool is a third technique beside the chain and its large steps (ALGORITHM.md §3.1). `first`:
// the pool's own splat (weight 1); else one of the host's weight corrections, whose clamped
// splats were counted already.
__kernel void mlt_pool_splat(MltParams p, float weight, uint first,
                             __global const float* importance, __global const uint* pixel_cdf,
                             __global const float* targets, __global const uint* pool_pixels,
                             __global const float* pool_c, __global long* film_a,
                             __global long* film_b, __global long* film_s, __global long* moments,
                             __global uint* stats) {
    uint id = p.first + get_global_id(0);
    if (id >= p.last) return;
    const float I = targets[id];
    if (!(I > 0.0f)) return;
    uint batch = id / p.bootstrap_per_batch;
    const BatchFilms f = mlt_batch_films(&p, batch, film_a, film_b, film_s, moments);
    const uint pixel = pool_pixels[id];
    __global const float* c = pool_c + (size_t)id * 6u;
    const float3 cs = (float3)(c[0], c[1], c[2]), ct = (float3)(c[3], c[4], c[5]);
    const float q = mlt_large_density(&p, pixel_cdf, pixel);
    uint clamped = 0u;
    mlt_splat_state(f.a, f.b, f.s, f.m, &p, pixel, cs, ct, I, mlt_importance(&p, importance, pixel),
                    q, weight, &clamped);
    if (clamped && first) // resolve's corrections are not counted again
        atomic_add(stats + (size_t)batch * p.chains_per_batch * MLT_STAT_COUNT + MLT_STAT_CLAMPED,
                   clamped);
}

// The current state's deferred splat (mlt_step): weight w, and n visits of its pixel.
MLT_FN void mlt_flush_state(BatchFilms f, const MltParams* p, __global const float* importance,
                            __global uint* visits, const ChainState* st, float q, float w, uint n,
                            uint* clamped) {
    const float3 cs = (float3)(st->c_s[0], st->c_s[1], st->c_s[2]);
    const float3 ct = (float3)(st->c_t[0], st->c_t[1], st->c_t[2]);
    mlt_splat_state(f.a, f.b, f.s, f.m, p, st->pixel, cs, ct, st->target,
                    mlt_importance(p, importance, st->pixel), q, w, clamped);
    if (n > 0u) atomic_add(visits + st->pixel, n);
}

// The chains' deferred splats (ChainState.pending_w, pending_n) into the films: sign 1 at the
// end of the run and before a snapshot reads the films, sign -1 after the snapshot, which leaves
// the films with the same bits as before it (rint(-x) = -rint(x), as for mlt_pool_splat's
// corrections). So where launches end, and whether snapshots are taken, changes no bit of the
// final films. `count`: the splats' clamped components go into the chain's counters (at the
// end of the run only; a snapshot's counts miss them).
__kernel void mlt_flush(MltParams p, float sign, uint count, __global const float* importance,
                        __global const uint* pixel_cdf, __global const ChainState* states,
                        __global long* film_a, __global long* film_b, __global long* film_s,
                        __global long* moments, __global uint* stats, __global uint* visits) {
    uint c = p.first + get_global_id(0);
    if (c >= p.last) return;
    const ChainState st = states[c];
    const BatchFilms f =
        mlt_batch_films(&p, c / p.chains_per_batch, film_a, film_b, film_s, moments);
    uint clamped = 0u;
    mlt_flush_state(f, &p, importance, visits, &st, mlt_large_density(&p, pixel_cdf, st.pixel),
                    sign * st.pending_w, 0u, &clamped);
    if (st.pending_n > 0u) {
        if (sign > 0.0f)
            atomic_add(visits + st.pixel, st.pending_n);
        else
            atomic_sub(visits + st.pixel, st.pending_n);
    }
    if (count) stats[(size_t)c * MLT_STAT_COUNT + MLT_STAT_CLAMPED] += clamped;
}

// One chain's working copy during a launch of mlt_step: its state, its two vectors, its stream,
// its counters, and the step in progress (propose, then accept or reject).
typedef struct {
    ChainState st;
    // The current state's vector and the proposal's, in the chain's slots of u_cur and u_prop
    // by ChainState.u_in_prop. Every step writes the whole proposal (mlt_mutate_all,
    // mlt_uniform_all), so an accepted one becomes the current vector where it lies.
    __global float* uc;
    __global float* up;
    Rng rng;
    BatchFilms f;
    uint count[MLT_STAT_COUNT];
    // The large steps' density at the current state's pixel, updated when the state changes.
    float q_x;
    // The current state's splat is deferred (issue 12): its value C / I times m is fixed while
    // the state stays, and a splat is linear in its weight, so the weights 1 - a of the steps it
    // survives (and, from the step that proposed it, its proposal weight) are summed in w_cur and
    // splatted once, when the state is replaced; n_cur counts its visits the same way. What is
    // pending when the launch ends stays in the chain's state for the next launch (mlt_flush
    // adds it when the films are read), so the films do not depend on where launches end. About
    // one splat per step instead of two: PSSMLT +2.4 % mutations/s on veach-mis (medians of 6
    // interleaved runs). The same films up to fixed-point rounding. Summing the fixed-point
    // amounts instead, bit for bit the films of one splat per state and step, measured 3.5 %
    // slower than splatting each at once.
    float w_cur;
    uint n_cur;
    // The step in progress: a large step?, the proposal's scene, whether it flips the scene.
    int large, flip;
    uint r;
} ChainStep;

// Chain c's working copy at the start of a launch.
MLT_FN void mlt_chain_begin(ChainStep* cs, const MltParams* p, uint c, __global float* u_cur,
                            __global float* u_prop, __global const ChainState* states,
                            __global const uint* pixel_cdf, __global long* film_a,
                            __global long* film_b, __global long* film_s, __global long* moments) {
    const uint batch = c / p->chains_per_batch;
    cs->f = mlt_batch_films(p, batch, film_a, film_b, film_s, moments);
    cs->st = states[c];
    cs->uc = (cs->st.u_in_prop ? u_prop : u_cur) + (size_t)c * p->dims;
    cs->up = (cs->st.u_in_prop ? u_cur : u_prop) + (size_t)c * p->dims;
    cs->rng = rng_make(rng_key(MLT_RNG_CHAIN, p->seed, batch, c % p->chains_per_batch));
    cs->rng.counter = cs->st.rng_counter;
    for (uint k = 0; k < MLT_STAT_COUNT; ++k)
        cs->count[k] = 0u;
    cs->q_x = mlt_large_density(p, pixel_cdf, cs->st.pixel);
    cs->w_cur = p->splat ? cs->st.pending_w : 0.0f;
    cs->n_cur = p->splat ? cs->st.pending_n : 0u;
}

// A step's proposal: into cs->up, with its scene cs->r (ALGORITHM.md §3: a large step draws
// every coordinate afresh, a small one perturbs each by Kelemen's step).
MLT_FN void mlt_chain_propose(ChainStep* cs, const MltParams* p, const SceneInfo* info,
                              __global const uint* pixel_cdf, float log2_ratio) {
    Rng* rng = &cs->rng;
    __global float* up = cs->up;
    const int large = rng_next(rng) < p->p_large;
    if (large) {
        mlt_uniform_all(up, p->dims, rng);
        if (p->large_by_importance) {
            // The pixel from the importance (the mutation's spare draw), the raster
            // position uniform within it from u0 and u1.
            const uint bits = (uint)(rng_bits(rng, rng->counter) >> 32);
            ++rng->counter;
            const uint j = mlt_sample_pixel(pixel_cdf, p->pixels, bits);
            const float below_one = 0.99999994f;
            up[0] = fmin(((float)(j % info->width) + up[0]) / (float)info->width, below_one);
            up[1] = fmin(((float)(j / info->width) + up[1]) / (float)info->height, below_one);
        }
    } else {
        mlt_mutate_all(cs->uc, up, p->dims, rng, p->s2, log2_ratio);
    }
    uint r = cs->st.scene;
    int flip = 0;
    if (info->num_scenes == 2u) {
        if (large) {
            r = mlt_random_scene(rng_next(rng));
        } else if (rng_next(rng) < p->p_flip) {
            r = 1u - r;
            flip = 1;
        }
    }
    cs->large = large;
    cs->flip = flip;
    cs->r = r;
}

// The step's end, given the proposal's path pr at `pixel`: the acceptance, the expected-value
// splats and the move.
MLT_FN void mlt_chain_accept(ChainStep* cs, const MltParams* p, __global const float* importance,
                             __global const uint* pixel_cdf, __global uint* visits,
                             PathResult* pr, uint pixel) {
    ChainState* st = &cs->st;
    const int large = cs->large;
    const float imp = mlt_importance(p, importance, pixel);
    const float I = mlt_checked_target(p, pr, imp, &cs->count[MLT_STAT_NONFINITE]);
    cs->count[MLT_STAT_RAYS] += pr->rays;
    // The large steps' density at the proposal's pixel (q_x: at the current state's).
    const float q_y = mlt_large_density(p, pixel_cdf, pixel);
    // Small steps are symmetric: min(1, I' / I). A large step drawn with density q is an
    // independence proposal: min(1, I' q(x) / (I q(y))), the same when q = 1.
    const float ratio = large ? (I * cs->q_x) / (st->target * q_y) : I / st->target;
    const float a = st->target > 0.0f ? fmin(1.0f, ratio) : 1.0f;
    if (large) {
        // An independent sample of I / q, q its density relative to uniform, whose mean is
        // mean(I): into b-hat_k (ALGORITHM.md §3.1), summed in the chain's order
        // (deterministic), Kahan-compensated.
        const float yk = I / q_y - st->large_comp;
        const float t = st->large_sum + yk;
        st->large_comp = (t - st->large_sum) - yk;
        st->large_sum = t;
    }

    // Expected-value splats of both states (ALGORITHM.md §3); under §3.1 a large step's
    // proposal also counts as an independent sample: weight a + 1. The current state's share
    // 1 - a joins its deferred weight; the proposal's is splatted now if it is rejected, and
    // becomes the new state's deferred weight if it is accepted.
    const float wy = a + (large && p->lambda_b > 0.0f ? 1.0f : 0.0f);
    cs->w_cur += 1.0f - a;
    const int accept = rng_next(&cs->rng) < a;
    const uint kind = large ? MLT_STAT_LARGE_PROPOSED
                            : (cs->flip ? MLT_STAT_FLIP_PROPOSED : MLT_STAT_SMALL_PROPOSED);
    ++cs->count[kind];
    if (accept) {
        ++cs->count[kind + 1u];
        if (p->splat)
            mlt_flush_state(cs->f, p, importance, visits, st, cs->q_x, cs->w_cur, cs->n_cur,
                            &cs->count[MLT_STAT_CLAMPED]);
        __global float* held = cs->uc;
        cs->uc = cs->up;
        cs->up = held;
        st->u_in_prop ^= 1u;
        st->target = I;
        st->c_s[0] = pr->c[0].x, st->c_s[1] = pr->c[0].y, st->c_s[2] = pr->c[0].z;
        st->c_t[0] = pr->c[1].x, st->c_t[1] = pr->c[1].y, st->c_t[2] = pr->c[1].z;
        st->pixel = pixel;
        st->scene = cs->r;
        cs->q_x = q_y;
        cs->w_cur = wy;
        cs->n_cur = 0u;
    } else if (p->splat) {
        mlt_splat_state(cs->f.a, cs->f.b, cs->f.s, cs->f.m, p, pixel, pr->c[0], pr->c[1], I, imp,
                        q_y, wy, &cs->count[MLT_STAT_CLAMPED]);
    }
    // Where the chain is after this step: the per-pixel sample count of the image.
    ++cs->n_cur;
}

// Chain c's state and counters back after the launch; what is still pending, mlt_flush adds
// when the films are read.
MLT_FN void mlt_chain_end(ChainStep* cs, const MltParams* p, uint c, __global ChainState* states,
                          __global uint* stats) {
    cs->st.pending_w = p->splat ? cs->w_cur : 0.0f;
    cs->st.pending_n = p->splat ? cs->n_cur : 0u;
    cs->st.rng_counter = cs->rng.counter;
    states[c] = cs->st;
    for (uint k = 0; k < MLT_STAT_COUNT; ++k)
        stats[(size_t)c * MLT_STAT_COUNT + k] += cs->count[k];
}

// The chain kernels' arguments after the scene's and MltParams.
#define MLT_STEP_ARGS                                                                              \
    __global const float *importance, __global const uint *pixel_cdf, __global float *u_cur,       \
        __global float *u_prop, __global ChainState *states, __global long *film_a,                \
        __global long *film_b, __global long *film_s, __global uint *stats,                        \
        __global uint *visits, __global long *moments

__kernel void mlt_step(MLT_SCENE_KERNEL_ARGS, MltParams p, MLT_STEP_ARGS) {
    uint c = p.first + get_global_id(0);
    if (c >= p.last) return;
    SceneView sc = MLT_SCENE_VIEW();
    ChainStep cs;
    mlt_chain_begin(&cs, &p, c, u_cur, u_prop, states, pixel_cdf, film_a, film_b, film_s, moments);
    const float log2_ratio = log2(p.s2 / p.s1);
    for (uint m = 0; m < p.mutations; ++m) {
        mlt_chain_propose(&cs, &p, &info, pixel_cdf, log2_ratio);
        SampleSource src;
        src.stored = cs.up;
        src.key = 0;
        uint pixel;
        PathResult pr = mlt_evaluate(&sc, &p, &src, cs.up[0], cs.up[1], cs.r, &pixel);
        mlt_chain_accept(&cs, &p, importance, pixel_cdf, visits, &pr, pixel);
    }
    mlt_chain_end(&cs, &p, c, states, stats);
}

// mlt_step for eight chains per work-item, chains 8 g .. 8 g + 7 after p.first (issue 12): each
// chain proposes and accepts on its own, exactly as in mlt_step, and the eight proposals' paths
// are traced together and shaded in float8 lanes (path_lanes.h's trace_chains8), as the path
// tracer's lanes trace a pixel's samples. One scene only (the luminance target: pssmlt; the
// two-scene chains of ours and rjn16-mlt keep mlt_step), for the scenes
// host/upload/lane_support.h admits; conductor, fallback, lights_any
// are its kernel's constants (render_pt_lanes*'s). The proposals' vectors are read where
// mlt_chain_propose wrote them; the same estimator as mlt_step, other bits (the lanes' arithmetic
// order). The work-item's rays are counted in its first chain's counters.
MLT_LANE_FN void mlt_step_lanes8(const SceneView* sc, const MltParams* p, const int conductor,
                                 const int fallback, const int lights_any,
                                 __global const float* importance, __global const uint* pixel_cdf,
                                 __global float* u_cur, __global float* u_prop,
                                 __global ChainState* states, __global long* film_a,
                                 __global long* film_b, __global long* film_s,
                                 __global uint* stats, __global uint* visits,
                                 __global long* moments) {
    const uint c0 = p->first + MLT_LANES * get_global_id(0);
    if (c0 >= p->last) return;
    const uint n = min(MLT_LANES, p->last - c0);
    ChainStep cs[MLT_LANES];
    for (uint j = 0; j < n; ++j)
        mlt_chain_begin(&cs[j], p, c0 + j, u_cur, u_prop, states, pixel_cdf, film_a, film_b,
                        film_s, moments);
    const float log2_ratio = log2(p->s2 / p->s1);
    const uint rr_base = mlt_rr_base(p, &sc->info);
    const uint alive = (1u << n) - 1u;
    for (uint m = 0; m < p->mutations; ++m) {
        const MLT_GLOBAL float* u[MLT_LANES];
        for (uint j = 0; j < MLT_LANES; ++j) {
            if (j < n) mlt_chain_propose(&cs[j], p, &sc->info, pixel_cdf, log2_ratio);
            u[j] = cs[j < n ? j : 0u].up; // idle lanes read lane 0's vector (trace_chains8)
        }
        float vr[MLT_LANES], vg[MLT_LANES], vb[MLT_LANES];
        uint rays = 0u;
        trace_chains8(sc, u, alive, rr_base, conductor, fallback, lights_any, vr, vg, vb, &rays);
        for (uint j = 0; j < n; ++j) {
            PathResult pr;
            pr.c[0] = (float3)(vr[j], vg[j], vb[j]);
            pr.c[1] = (float3)(0.0f);
            pr.rays = j == 0u ? rays : 0u;
            const uint pixel = mlt_pixel(&sc->info, u[j][0], u[j][1]);
            mlt_chain_accept(&cs[j], p, importance, pixel_cdf, visits, &pr, pixel);
        }
    }
    for (uint j = 0; j < n; ++j)
        mlt_chain_end(&cs[j], p, c0 + j, states, stats);
}

#define MLT_STEP_LANES_CALL(conductor, fallback, lights_any)                                       \
    SceneView sc = MLT_SCENE_VIEW();                                                               \
    mlt_step_lanes8(&sc, &p, conductor, fallback, lights_any, importance, pixel_cdf, u_cur,        \
                    u_prop, states, film_a, film_b, film_s, stats, visits, moments)

__kernel void mlt_step_lanes(MLT_SCENE_KERNEL_ARGS, MltParams p, MLT_STEP_ARGS) {
    MLT_STEP_LANES_CALL(0, 0, 0);
}

__kernel void mlt_step_lanes_conductor(MLT_SCENE_KERNEL_ARGS, MltParams p, MLT_STEP_ARGS) {
    MLT_STEP_LANES_CALL(1, 0, 0);
}

__kernel void mlt_step_lanes_mixed(MLT_SCENE_KERNEL_ARGS, MltParams p, MLT_STEP_ARGS) {
    MLT_STEP_LANES_CALL(1, 1, 0);
}

__kernel void mlt_step_lanes_any(MLT_SCENE_KERNEL_ARGS, MltParams p, MLT_STEP_ARGS) {
    MLT_STEP_LANES_CALL(1, 1, 1);
}
