// path_sampler.h: a primary-sample vector becomes a path and its contributions in one or two
// scenes (ALGORITHM.md §2). The same function serves single-scene rendering (num_scenes == 1) and
// the two-scene chains (num_scenes == 2); STYLE.md §6.
//
// Dimensions: 2 for the raster position (chosen by the caller), then a fixed block of 6 per bounce:
// [lobe, direction u, direction v, light choice, light u, light v], so that changing one vertex
// never shifts the meaning of the others. Russian roulette, where the caller turns it on, reads
// one more block after those, one dimension per bounce (MLT_NUM_DIMS(max_depth) + bounce), so it
// too never shifts another dimension, and a chain without it carries no unused dimensions.
//
// Russian roulette (pbrt-v4's rule, from the second scattering event on): the path goes on with
// probability min(1, t), t the largest component of the throughputs of all scenes (over the
// common scale of path_state.h, which is the throughput over its pdf with one scene) times the
// path's eta scale (bsdf_eta_scale: the radiance scaling of the refractions so far undone, as
// pbrt-v4's etaScale), and each survivor's throughputs are divided by it. One decision from a
// quantity both scenes share keeps S and T on the same path, so every C^g_r stays unbiased and
// their difference too; the shared denominators are untouched.
//
// Estimator. A path x_0 (camera) .. x_k (emitter) with directions w_i = x_i -> x_{i+1} has, per
// scene r', two techniques (ALGORITHM.md §2):
//   p_{r',bsdf} = prod_{i=1}^{k-1} pdf_{r'}(w_i)
//   p_{r',nee}  = prod_{i=1}^{k-2} pdf_{r'}(w_i) * p_light(x_k)   (0 if x_{k-1} is pure delta in
//   r')
// with p_light the light's solid-angle pdf at x_{k-1}, selection probability included. Tracing with
// scene r, every technique that r's tracer realises contributes
//   C^g_r += g(x) / sum_{r' < num_scenes, s'} p_{r',s'}(x),    g in {h, f},
// evaluated with the (n, v) rule of dual.h, so sum_r int C^g_r du = G_j for g = h and g = f. With
// one scene this is the balance heuristic over {bsdf, nee}; directly visible emitters get weight
// 1 / num_scenes per traced scene.
//
// The running state (T, P, P_prev per scene, stored over a common scale) and the contributions'
// denominators are path_state.h; the materials at a vertex, resolved for both scenes,
// path_vertex.h. Each bounce of trace_path reads: emission at the hit, next-event estimation,
// BSDF sampling, the state extended (and rescaled) by the sampled direction.
#ifndef MLTEDIT_PATH_SAMPLER_H
#define MLTEDIT_PATH_SAMPLER_H

#include "kernels/shared/bsdf/bsdf.h"
#include "kernels/shared/geometry/bvh_traverse.h"
#include "kernels/shared/geometry/camera.h"
#include "kernels/shared/core/dual.h"
#include "kernels/shared/light/lights.h"
#include "kernels/shared/integrator/path_state.h"
#include "kernels/shared/integrator/path_vertex.h"
#include "kernels/shared/core/rng.h"
#include "kernels/shared/geometry/scene_view.h"
#include "kernels/shared/geometry/surface.h"
#include "kernels/shared/core/vecmath.h"

// Where the primary samples come from: a stored vector (Markov chains) or a hash stream
// (independent samples).
typedef struct {
    const MLT_GLOBAL float* stored; // u[0 .. dims), or 0 to use `key`
    ulong key;
} SampleSource;

MLT_FN float sample_dim(const SampleSource* src, uint d) {
    return src->stored != 0 ? src->stored[d] : hash_uniform(src->key, d);
}

// A ray that escaped the scene along dir: the infinite light, reached by BSDF sampling.
MLT_FN void path_add_escaped(const SceneView* sc, PathResult* res, const PathState* st, uint ns,
                             float3 dir) {
    if (sc->info.infinite_light < 0) return;
    Light light = sc->lights[sc->info.infinite_light];
    DualF pl = dual_f(0, light_pdf_infinite(sc, &light, dir));
    DualRGB Le = dual_rgb(0, infinite_light_radiance(sc, &light, dir));
    path_add_emission(res, st, ns, Le, pl);
}

// Emission at x_i (the hit sp of primitive prim, seen along wo_light), reached by BSDF sampling
// from x_{i-1} = prev_p (or seen from the camera).
MLT_FN void path_add_hit_emission(const SceneView* sc, PathResult* res, const PathState* st,
                                  uint ns, const Primitive* prim, const SurfacePoint* sp,
                                  float3 wo_light, float3 prev_p) {
    if (prim->light < 0) return;
    Light light = sc->lights[prim->light];
    float3 Le = area_light_radiance(&light, sp->ng, wo_light);
    if (!(max_component(Le) > 0.0f)) return;
    DualF pl = dual_f(0, area_light_pdf(sc, &light, prev_p, sp->p, sp->ng));
    path_add_emission(res, st, ns, dual_rgb(0, Le), pl);
}

// Next-event estimation at sp (done iff the tracing scene's BSDF has a non-delta part there): a
// light sample from dimensions base + 3 .. 5, evaluated with both scenes' BSDFs. Its denominator
// holds every scene's bsdf technique and, where the scene's BSDF has a non-delta part, its nee
// technique.
MLT_FN void path_next_event(const SceneView* sc, const SampleSource* src, uint base,
                            const SurfacePoint* sp, Frame frame, float3 wo, const PathVertex* v,
                            const PathState* st, uint ns, PathResult* res) {
    float2 ul = make_float2(sample_dim(src, base + 4u), sample_dim(src, base + 5u));
    LightSample ls;
    int sampled = sample_light(sc, sp->p, sample_dim(src, base + 3u), ul, &ls);
    res->rays += (uint)sampled;
    if (!sampled || light_sample_occluded(sc, *sp, &ls)) return;
    float3 wi = frame_to_local(frame, ls.wi);
    DualRGB f[MLT_MAX_SCENES];
    DualF pdf[MLT_MAX_SCENES];
    bsdf_eval(&v->mat[0], wo, wi, MLT_LOBE_NONE, 0.0f, &f[0], &pdf[0]);
    if (v->same) {
        f[1] = f[0];
        pdf[1] = pdf[0];
    } else {
        bsdf_eval(&v->mat[1], wo, wi, MLT_LOBE_NONE, 0.0f, &f[1], &pdf[1]);
    }
    DualRGB g[MLT_MAX_SCENES];
    DualF denom = dual_f(0, 0.0f);
    float cos_wi = fabs(wi.z);
    for (uint s = 0; s < ns; ++s) {
        g[s] = dual_rgb_mul(dual_rgb_scale(dual_rgb_mul(st->T[s], f[s]), cos_wi), ls.Le);
        denom = dual_add(denom, dual_mul(st->P[s], pdf[s]));
        if (v->nondelta[s]) denom = dual_add(denom, dual_mul(st->P[s], ls.pdf));
    }
    path_add(res, ns, g, denom);
}

// BSDF sampling with scene r from dimensions base .. base + 2; every scene evaluates the sampled
// direction (f[s], pdf[s]). Returns 0 when no direction results: the path ends.
MLT_FN int path_sample_bsdf(const SampleSource* src, uint base, uint r, uint ns, float3 wo,
                            const PathVertex* v, BsdfSample* bs, DualRGB* f, DualF* pdf) {
    float2 ud = make_float2(sample_dim(src, base + 1u), sample_dim(src, base + 2u));
    if (!bsdf_sample(&v->mat[r], wo, sample_dim(src, base), ud, bs)) return 0;
    f[r] = bs->f;
    pdf[r] = bs->pdf;
    if (ns == 2u) {
        uint o = 1u - r;
        if (v->same) {
            f[o] = bs->f;
            pdf[o] = bs->pdf;
        } else {
            bsdf_eval(&v->mat[o], wo, bs->wi, bs->lobe, bs->eta, &f[o], &pdf[o]);
        }
    }
    return pdf[r].v != 0.0f;
}

// Russian roulette after bounce `bounce` from dimension rr_dim: returns 0 when the path ends,
// else divides every throughput by the survival probability.
MLT_FN int path_roulette(const SampleSource* src, uint rr_dim, uint ns, PathState* st) {
    float t = 0.0f;
    for (uint s = 0; s < ns; ++s)
        t = fmax(t, max_component(st->T[s].v));
    t *= st->eta_scale;
    if (!(t < 1.0f)) return 1;
    if (!(sample_dim(src, rr_dim) < t)) return 0;
    for (uint s = 0; s < ns; ++s)
        st->T[s].v = st->T[s].v / t;
    return 1;
}

// rr_base of an independent-sample pass (PtPass.rr): the dimensions after the bounces' blocks.
MLT_FN uint pass_rr_base(uint rr, uint max_depth) {
    return rr ? MLT_NUM_DIMS(max_depth) : 0u;
}

// A pass's merged sum of squared deviations (Welford's M2), kept finite or +inf: past the float
// range (emitters of about 1e19 and brighter) the update computes inf - inf, and NaN variances
// reached the EXR (issue 13). +inf says "too large to store"; the host warns about it. Finite
// values are returned unchanged, so images are bit-identical where nothing overflows.
MLT_FN float3 saturate_moment(float3 m2) {
    return make_float3(isfinite(m2.x) ? m2.x : MLT_INF, isfinite(m2.y) ? m2.y : MLT_INF,
                       isfinite(m2.z) ? m2.z : MLT_INF);
}

// Traces the path of `src` with scene r's BSDF sampling from raster position `raster`. rr_base:
// the first Russian-roulette dimension (MLT_NUM_DIMS(max_depth)), or 0 for none.
MLT_FN PathResult trace_path(const SceneView* sc, const SampleSource* src, uint r, float2 raster,
                             uint rr_base) {
    const uint ns = sc->info.num_scenes;
    PathResult res;
    PathState st;
    path_start(&res, &st);
    Ray ray = camera_ray(&sc->info, raster);
    float3 prev_p = ray.o; // x_{i-1}: where the current ray left from (before its offset)

    for (uint bounce = 0;; ++bounce) {
        Hit hit;
        ++res.rays;
        if (!scene_intersect(sc->nodes, sc->packs, sc->prims, sc->spheres, ray, &hit)) {
            path_add_escaped(sc, &res, &st, ns, ray.d);
            break;
        }
        SurfacePoint sp = surface_at(sc->prims, sc->verts, sc->spheres, ray, hit);
        Primitive prim = sc->prims[hit.prim];
        path_add_hit_emission(sc, &res, &st, ns, &prim, &sp, -ray.d, prev_p);
        if (bounce >= sc->info.max_depth) break;

        // x_{bounce+1} scatters: this bounce's block of dimensions.
        const uint base = MLT_DIMS_CAMERA + MLT_DIMS_PER_BOUNCE * bounce;
        Frame frame = frame_from_normal(sp.ns);
        float3 wo = frame_to_local(frame, -ray.d);
        PathVertex v;
        path_resolve_materials(sc, ns, prim.material, &sp, -ray.d, &v);
        if (v.nondelta[r] && sc->info.num_lights > 0u)
            path_next_event(sc, src, base, &sp, frame, wo, &v, &st, ns, &res);
        BsdfSample bs;
        DualRGB f[MLT_MAX_SCENES];
        DualF pdf[MLT_MAX_SCENES];
        if (!path_sample_bsdf(src, base, r, ns, wo, &v, &bs, f, pdf)) break;
        // Terminate only when both throughputs are zero (ALGORITHM.md §2, tracing rules).
        if (!path_extend(&st, ns, f, pdf, fabs(bs.wi.z), v.nondelta)) break;
        // The eta scale follows the tracing scene's sampled refraction: any function of the path
        // traced serves roulette, and this one is the same for S and T.
        st.eta_scale *= bsdf_eta_scale(&v.mat[r], wo, bs.wi);
        if (rr_base != 0u && bounce >= 1u && !path_roulette(src, rr_base + bounce, ns, &st)) break;
        float3 wi_world = frame_to_world(frame, bs.wi);
        prev_p = sp.p;
        ray.o = offset_ray_origin(sp.p, sp.ng, wi_world);
        ray.d = wi_world;
        ray.tmax = MLT_INF;
    }
    return res;
}

#endif // MLTEDIT_PATH_SAMPLER_H
