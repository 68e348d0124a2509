// path_sampler.h: a primary-sample vector becomes a path and its contributions in one or two
// scenes (ALGORITHM.md §2). The same function serves single-scene rendering (num_scenes == 1) and
// the two-scene chains (num_scenes == 2); STYLE.md §6.
//
// Dimensions: 2 for the raster position (chosen by the caller), then a fixed block of 6 per bounce:
// [lobe, direction u, direction v, light choice, light u, light v], so that changing one vertex
// never shifts the meaning of the others. No Russian roulette.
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
#ifndef MLTEDIT_PATH_SAMPLER_H
#define MLTEDIT_PATH_SAMPLER_H

#include "bsdf.h"
#include "bsdf_mix.h"
#include "bvh_traverse.h"
#include "camera.h"
#include "dual.h"
#include "lights.h"
#include "rng.h"
#include "scene_view.h"
#include "surface.h"
#include "vecmath.h"

#define MLT_MAX_SCENES 2

// Where the primary samples come from: a stored vector (Markov chains) or a hash stream
// (independent samples).
typedef struct {
    const MLT_GLOBAL float* stored; // u[0 .. dims), or 0 to use `key`
    ulong key;
} SampleSource;

MLT_FN float sample_dim(const SampleSource* src, uint d) {
    return src->stored != 0 ? src->stored[d] : hash_uniform(src->key, d);
}

typedef struct {
    float3 c[MLT_MAX_SCENES]; // C^h_r (S) in c[0], C^f_r (T) in c[1]; radiance per sample
    uint rays;                // rays cast (closest hit and shadow), for throughput figures
} PathResult;

// Adds g[s] / denom for every scene s (ALGORITHM.md §2, C^g_r).
MLT_FN void path_add(PathResult* res, uint ns, const DualRGB* g, DualF denom) {
    for (uint s = 0; s < ns; ++s)
        res->c[s] += dual_rgb_div(g[s], denom);
}

MLT_FN Material path_material(const SceneView* sc, uint scene, uint id) {
    return scene == 0u ? sc->materials_s[id] : sc->materials_t[id];
}

// Traces the path of `src` with scene r's BSDF sampling from raster position `raster`.
MLT_FN PathResult trace_path(const SceneView* sc, const SampleSource* src, uint r, float2 raster) {
    const uint ns = sc->info.num_scenes;
    PathResult res;
    res.rays = 0u;
    DualRGB T[MLT_MAX_SCENES];
    DualF P[MLT_MAX_SCENES], P_prev[MLT_MAX_SCENES];
    int prev_delta[MLT_MAX_SCENES];
    for (uint s = 0; s < MLT_MAX_SCENES; ++s) {
        res.c[s] = make_float3(0.0f, 0.0f, 0.0f);
        T[s] = dual_rgb(0, make_float3(1.0f, 1.0f, 1.0f));
        P[s] = dual_f(0, 1.0f);
        P_prev[s] = dual_f(0, 1.0f);
        prev_delta[s] =
            1; // the camera vertex does no NEE: directly seen lights have no nee technique
    }
    Ray ray = camera_ray(&sc->info, raster);
    float3 prev_p = ray.o; // x_{i-1}: where the current ray left from (before its offset)

    for (uint bounce = 0;; ++bounce) {
        Hit hit;
        ++res.rays;
        if (!scene_intersect(sc->nodes, sc->prims, sc->verts, sc->spheres, ray, &hit)) {
            // Escaped: the infinite light, reached by BSDF sampling.
            if (sc->info.infinite_light >= 0) {
                Light light = sc->lights[sc->info.infinite_light];
                DualF pl = dual_f(0, light_pdf_infinite(sc, &light, ray.d));
                DualRGB Le = dual_rgb(0, infinite_light_radiance(sc, &light, ray.d));
                DualRGB g[MLT_MAX_SCENES];
                DualF denom = dual_f(0, 0.0f);
                for (uint s = 0; s < ns; ++s) {
                    g[s] = dual_rgb_mul(T[s], Le);
                    denom = dual_add(denom, P[s]);
                    if (!prev_delta[s]) denom = dual_add(denom, dual_mul(P_prev[s], pl));
                }
                path_add(&res, ns, g, denom);
            }
            break;
        }
        SurfacePoint sp = surface_at(sc->prims, sc->verts, sc->spheres, ray, hit);
        Primitive prim = sc->prims[hit.prim];

        // Emission at x_i, reached by BSDF sampling from x_{i-1} (or seen from the camera).
        if (prim.light >= 0) {
            Light light = sc->lights[prim.light];
            float3 wo_light = -ray.d;
            float3 Le = area_light_radiance(&light, sp.ng, wo_light);
            if (max_component(Le) > 0.0f) {
                DualF pl = dual_f(0, area_light_pdf(sc, &light, prev_p, sp.p, sp.ng));
                DualRGB g[MLT_MAX_SCENES];
                DualF denom = dual_f(0, 0.0f);
                for (uint s = 0; s < ns; ++s) {
                    g[s] = dual_rgb_mul(T[s], dual_rgb(0, Le));
                    denom = dual_add(denom, P[s]);
                    if (!prev_delta[s]) denom = dual_add(denom, dual_mul(P_prev[s], pl));
                }
                path_add(&res, ns, g, denom);
            }
        }
        if (bounce >= sc->info.max_depth) break;

        // x_{bounce+1} scatters: this bounce's block of dimensions.
        const uint base = MLT_DIMS_CAMERA + MLT_DIMS_PER_BOUNCE * bounce;
        Frame frame = frame_from_normal(sp.ns);
        float3 wo = frame_to_local(frame, -ray.d);
        // A mix stands for one of its materials, chosen by a hash of the hit (bsdf_mix.h); the
        // two scenes resolve their own tables with the same numbers.
        Material mat[MLT_MAX_SCENES];
        const uint id_s = material_resolve(sc->materials_s, prim.material, sp.p, -ray.d);
        mat[0] = path_material(sc, 0u, id_s);
        // Unedited surfaces are identical in S and T: evaluate them once (ALGORITHM.md §2). A
        // material that is not a mix resolves to itself (id_s == prim.material) in both scenes.
        int same = ns == 1u || (id_s == prim.material && sc->edited[id_s] == 0u);
        if (!same) {
            const uint id_t = material_resolve(sc->materials_t, prim.material, sp.p, -ray.d);
            same = id_t == id_s && sc->edited[id_s] == 0u;
            mat[1] = same ? mat[0] : path_material(sc, 1u, id_t);
        } else {
            mat[1] = mat[0];
        }
        // --- textures (texture.h): textured parameters take their values at the hit's uv, each
        // scene from its own material. `same` materials are identical, textures included.
        material_apply_textures(&mat[0], &sc->tex, sp.uv);
        if (same)
            mat[1] = mat[0];
        else
            material_apply_textures(&mat[1], &sc->tex, sp.uv);
        // --- end textures
        int nondelta[MLT_MAX_SCENES];
        nondelta[0] = bsdf_has_nondelta(&mat[0]);
        nondelta[1] = same ? nondelta[0] : bsdf_has_nondelta(&mat[1]);

        // Next-event estimation, iff the tracing scene's BSDF has a non-delta part here.
        if (nondelta[r] && sc->info.num_lights > 0u) {
            float2 ul = make_float2(sample_dim(src, base + 4u), sample_dim(src, base + 5u));
            LightSample ls;
            int sampled = sample_light(sc, sp.p, sample_dim(src, base + 3u), ul, &ls);
            res.rays += (uint)sampled;
            if (sampled && !light_sample_occluded(sc, sp, &ls)) {
                float3 wi = frame_to_local(frame, ls.wi);
                DualRGB f[MLT_MAX_SCENES];
                DualF pdf[MLT_MAX_SCENES];
                bsdf_eval(&mat[0], wo, wi, MLT_LOBE_NONE, 0.0f, &f[0], &pdf[0]);
                if (same) {
                    f[1] = f[0];
                    pdf[1] = pdf[0];
                } else {
                    bsdf_eval(&mat[1], wo, wi, MLT_LOBE_NONE, 0.0f, &f[1], &pdf[1]);
                }
                DualRGB g[MLT_MAX_SCENES];
                DualF denom = dual_f(0, 0.0f);
                float cos_wi = fabs(wi.z);
                for (uint s = 0; s < ns; ++s) {
                    g[s] = dual_rgb_mul(dual_rgb_scale(dual_rgb_mul(T[s], f[s]), cos_wi), ls.Le);
                    denom = dual_add(denom, dual_mul(P[s], pdf[s]));
                    if (nondelta[s]) denom = dual_add(denom, dual_mul(P[s], ls.pdf));
                }
                path_add(&res, ns, g, denom);
            }
        }

        // BSDF sampling with scene r; both scenes evaluate the sampled direction.
        BsdfSample bs;
        float2 ud = make_float2(sample_dim(src, base + 1u), sample_dim(src, base + 2u));
        if (!bsdf_sample(&mat[r], wo, sample_dim(src, base), ud, &bs)) break;
        DualRGB f[MLT_MAX_SCENES];
        DualF pdf[MLT_MAX_SCENES];
        f[r] = bs.f;
        pdf[r] = bs.pdf;
        if (ns == 2u) {
            uint o = 1u - r;
            if (same) {
                f[o] = bs.f;
                pdf[o] = bs.pdf;
            } else {
                bsdf_eval(&mat[o], wo, bs.wi, bs.lobe, bs.eta, &f[o], &pdf[o]);
            }
        }
        if (pdf[r].v == 0.0f) break;
        float cos_wi = fabs(bs.wi.z);
        // The common scale (header comment): the largest new P[s].v. It is 0 only if every new
        // product underflowed (two scenes whose pdfs differ by more than the float range); there
        // is then nothing to normalise and the scale stays as it is.
        DualF P_new[MLT_MAX_SCENES];
        float lambda = 0.0f;
        for (uint s = 0; s < ns; ++s) {
            P_new[s] = dual_mul(P[s], pdf[s]);
            lambda = fmax(lambda, P_new[s].v);
        }
        if (!(lambda > 0.0f)) lambda = 1.0f;
        int alive = 0;
        for (uint s = 0; s < ns; ++s) {
            DualRGB t = dual_rgb_scale(dual_rgb_mul(T[s], f[s]), cos_wi);
            T[s] = dual_rgb(t.n, t.v / lambda);
            P_prev[s] = dual_f(P[s].n, P[s].v / lambda);
            P[s] = dual_f(P_new[s].n, P_new[s].v / lambda);
            prev_delta[s] = !nondelta[s];
            alive |= !dual_rgb_is_zero(T[s]);
        }
        // Terminate only when both throughputs are zero (ALGORITHM.md §2, tracing rules).
        if (!alive) break;
        float3 wi_world = frame_to_world(frame, bs.wi);
        prev_p = sp.p;
        ray.o = offset_ray_origin(sp.p, sp.ng, wi_world);
        ray.d = wi_world;
        ray.tmax = MLT_INF;
    }
    return res;
}

#endif // MLTEDIT_PATH_SAMPLER_H
