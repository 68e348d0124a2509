// path_lanes.h: eight independent-sample paths traced together, their vertices shaded in float8
// lanes (issue 12). PoCL does not vectorise the megakernel across work-items (its remarks:
// "instruction return type cannot be vectorized", the float3 code already being 2-wide SLP), so
// the SIMD across rays is written out: each ray is traced lane by lane with the product's
// traversal, and each bounce's shading (emission, next-event estimation, BSDF sampling, Russian
// roulette) runs once for all eight lanes. bench/results/throughput-issue12.md, session 19, has
// the probe that measured it.
//
// The estimator is trace_path's with one scene (path_sampler.h; ALGORITHM.md §2): next-event
// estimation and BSDF sampling weighted by the balance heuristic, the same primary-sample
// dimensions per bounce, the same roulette rule and dimensions. With one scene path_state.h's
// normalised state is the usual one: T = prod f |cos| / pdf, P = 1, P_prev = 1 / pdf_prev, so
//   emission reached by BSDF sampling:  T Le pdf_prev / (pdf_prev + pl),
//   next-event estimation:              T f |cos| Le / (pl + pdf_bsdf),
// with pl the light's solid-angle pdf, selection included. The lanes compute the same values in
// another order, so images agree in distribution (tests/test_pt_lanes.cpp), not in bits.
//
// STYLE.md §6 asks for one path sampler for one and two scenes. The lane-wide code is a second
// one, for one scene and a subset of the features; everything else it hands to trace_path's own
// functions (lanes_fallback). It serves the path tracer (trace_paths8: a pixel's samples) and
// the single-scene chains (trace_chains8: eight chains' proposals, kernels/pssmlt.cl); it stays
// beside trace_path until the lanes cover the two-scene dual evaluation (issue 12's plan,
// bench/results/throughput-issue12.md). test_pt_lanes holds it to trace_path's paths, and
// test_pssmlt the chains in lanes to path tracing.
//
// What is lane-wide: triangles without shading normals or with their face's
// (MLT_PRIM_FLAT_NORMALS), untextured diffuse materials and isotropic rough conductors
// (Material::lane_class), next-event estimation of triangle area lights. The lanes need one
// scene and a light (host/upload/lane_support.h; render_path_traced runs render_pt otherwise).
// Four kernels (path_tracer.cl), by three constants this header's functions take:
// - conductor: the rough conductor's lanes are compiled in (render_pt_lanes_conductor). In the
//   probe, code for a type the scene lacked cost the diffuse-only Cornell box 17 % even behind a
//   uniform branch;
// - fallback: the vertices on any other material or shape are shaded by the scalar path
//   sampler, one lane at a time (render_pt_lanes_mixed);
// - lights_any: every lane's light sample is drawn by sample_light, for lights other than
//   triangles, and escaped rays meet the infinite light in the fallback (render_pt_lanes_any).
#ifndef MLTEDIT_PATH_LANES_H
#define MLTEDIT_PATH_LANES_H

#include "kernels/shared/bsdf/bsdf_lanes.h"
#include "kernels/shared/integrator/path_sampler.h"
#include "kernels/shared/geometry/bvh_traverse.h"
#include "kernels/shared/geometry/camera.h"
#include "kernels/shared/light/lights.h"
#include "kernels/shared/core/rng.h"
#include "kernels/shared/geometry/scene_view.h"
#include "kernels/shared/geometry/surface.h"

// Always inlined, so that a kernel's constant `conductor` removes the conductor's code where
// it is 0.
#define MLT_LANE_FN inline __attribute__((always_inline))

#define MLT_LANE_ALIVE 1u  // the lane's path goes on: its next ray is traced
#define MLT_LANE_SHADOW 2u // the lane has a shadow ray to trace, and its contribution

// What crosses between the lane-by-lane traversal and the lane-wide shading: private arrays,
// read and written as float8 by vload8 / vstore8 (OpenCL C 1.2 has no run-time lane index).
typedef struct {
    float ox[MLT_LANES], oy[MLT_LANES], oz[MLT_LANES]; // the next ray
    float dx[MLT_LANES], dy[MLT_LANES], dz[MLT_LANES];
    float t[MLT_LANES], b1[MLT_LANES], b2[MLT_LANES];     // its hit
    uint prim[MLT_LANES];                                 // the hit primitive, or ~0u: it escaped
    float sox[MLT_LANES], soy[MLT_LANES], soz[MLT_LANES]; // the shadow ray: origin,
    float sdx[MLT_LANES], sdy[MLT_LANES], sdz[MLT_LANES]; // unit direction,
    float stmax[MLT_LANES];                               // length,
    float sr[MLT_LANES], sg[MLT_LANES], sb[MLT_LANES];    // and what it adds if unoccluded
    uint flags[MLT_LANES];                                // MLT_LANE_*
    float ppx[MLT_LANES], ppy[MLT_LANES], ppz[MLT_LANES]; // x_{i-1}: where the ray left from
    ulong key[MLT_LANES];                                 // each lane's hash stream,
    const MLT_GLOBAL float* stored[MLT_LANES]; // or its chain's sample vector (0: the stream)
} PathLanes;

// The running state of eight paths (one scene: path_lanes.h's header comment).
typedef struct {
    float8 tr, tg, tb; // throughput T
    float8 lr, lg, lb; // radiance gathered
    float8 pdf; // the BSDF pdf of the last sampled direction; 0 at the camera or after a delta
                // lobe, where emission has weight 1 (path_state.h's prev_delta)
    float8 eta; // the eta scale of the refractions so far (Russian roulette; path_sampler.h)
} LaneState;

// Gathers of a field per lane: index vector v (uint8), E(k) the scalar expression for index k.
#define MLT_G8F(E, v)                                                                              \
    ((float8)(E(v.s0), E(v.s1), E(v.s2), E(v.s3), E(v.s4), E(v.s5), E(v.s6), E(v.s7)))
#define MLT_G8U(E, v)                                                                              \
    ((uint8)(E(v.s0), E(v.s1), E(v.s2), E(v.s3), E(v.s4), E(v.s5), E(v.s6), E(v.s7)))
#define MLT_G8I(E, v)                                                                              \
    ((int8)(E(v.s0), E(v.s1), E(v.s2), E(v.s3), E(v.s4), E(v.s5), E(v.s6), E(v.s7)))
#define MLT_L8(a) vload8(0, a)

// Dimension d of the eight lanes' primary samples: the chains' stored vectors where `chained`
// (a kernel constant: trace_chains8), else the hash streams (trace_paths8).
MLT_LANE_FN float8 lanes_dim(const PathLanes* pl, ulong8 key, const int chained, uint d) {
    if (!chained) return hash_uniform8(key, d);
    return (float8)(pl->stored[0][d], pl->stored[1][d], pl->stored[2][d], pl->stored[3][d],
                    pl->stored[4][d], pl->stored[5][d], pl->stored[6][d], pl->stored[7][d]);
}

// The same for lane j alone, as SampleSource's sample_dim reads it.
MLT_FN float lane_dim(const PathLanes* pl, uint j, uint d) {
    return pl->stored[j] != 0 ? pl->stored[j][d] : hash_uniform(pl->key[j], d);
}

// Closest hits of the alive lanes' rays, one lane at a time (the product's traversal).
MLT_FN void lanes_extend(const SceneView* sc, PathLanes* pl, uint* rays) {
    for (uint j = 0; j < MLT_LANES; ++j) {
        if (!(pl->flags[j] & MLT_LANE_ALIVE)) continue;
        Ray r;
        r.o = make_float3(pl->ox[j], pl->oy[j], pl->oz[j]);
        r.d = make_float3(pl->dx[j], pl->dy[j], pl->dz[j]);
        r.tmax = MLT_INF;
        Hit h;
        ++*rays;
        if (scene_intersect(sc->nodes, sc->packs, sc->prims, sc->spheres, r, &h)) {
            pl->prim[j] = h.prim;
            pl->t[j] = h.t;
            pl->b1[j] = h.b1;
            pl->b2[j] = h.b2;
        } else {
            pl->prim[j] = 0xffffffffu;
        }
    }
}

// The pending shadow rays; an unoccluded one adds its contribution to the lane's radiance.
MLT_FN void lanes_shadow(const SceneView* sc, PathLanes* pl, LaneState* st, uint* rays) {
    float lr[MLT_LANES], lg[MLT_LANES], lb[MLT_LANES];
    vstore8(st->lr, 0, lr);
    vstore8(st->lg, 0, lg);
    vstore8(st->lb, 0, lb);
    for (uint j = 0; j < MLT_LANES; ++j) {
        if (!(pl->flags[j] & MLT_LANE_SHADOW)) continue;
        Ray r;
        r.o = make_float3(pl->sox[j], pl->soy[j], pl->soz[j]);
        r.d = make_float3(pl->sdx[j], pl->sdy[j], pl->sdz[j]);
        r.tmax = pl->stmax[j];
        ++*rays;
        if (!scene_occluded(sc->nodes, sc->packs, sc->prims, sc->spheres, r)) {
            lr[j] += pl->sr[j];
            lg[j] += pl->sg[j];
            lb[j] += pl->sb[j];
        }
    }
    st->lr = vload8(0, lr);
    st->lg = vload8(0, lg);
    st->lb = vload8(0, lb);
}

// The lanes in `fb` shaded one at a time by the scalar path sampler: trace_path's loop body
// (path_sampler.h) with one scene, for the materials and shapes the lane-wide code does not
// cover (MLT_LANE_CLASS_NONE, spheres, interpolated shading normals). Each lane's state enters
// and leaves in the lanes' form: T, the last pdf (0 for weight 1: path_state.h's prev_delta,
// or a delta lobe sampled, whose pdf has more delta factors than the nee technique's), the eta
// scale. With one scene the normalised PathState is P = 1, P_prev = 1 / pdf, so it is rebuilt
// with no delta factors: every g / denom of one scene has as many in g as in denom. Such a lane
// traces its own shadow ray and writes its next ray, x_i and its flags (no MLT_LANE_SHADOW).
MLT_FN void lanes_fallback(const SceneView* sc, uint bounce, uint rr_base, int8 fb, PathLanes* pl,
                           LaneState* st, uint* rays) {
    int lanes[MLT_LANES];
    float tr[MLT_LANES], tg[MLT_LANES], tb[MLT_LANES], lr[MLT_LANES], lg[MLT_LANES], lb[MLT_LANES],
        pdf[MLT_LANES], eta[MLT_LANES];
    vstore8(fb, 0, lanes);
    vstore8(st->tr, 0, tr);
    vstore8(st->tg, 0, tg);
    vstore8(st->tb, 0, tb);
    vstore8(st->lr, 0, lr);
    vstore8(st->lg, 0, lg);
    vstore8(st->lb, 0, lb);
    vstore8(st->pdf, 0, pdf);
    vstore8(st->eta, 0, eta);
    for (uint j = 0; j < MLT_LANES; ++j) {
        if (!lanes[j]) continue;
        Ray ray;
        ray.o = make_float3(pl->ox[j], pl->oy[j], pl->oz[j]);
        ray.d = make_float3(pl->dx[j], pl->dy[j], pl->dz[j]);
        ray.tmax = MLT_INF;
        Hit hit;
        hit.t = pl->t[j];
        hit.prim = pl->prim[j];
        hit.b1 = pl->b1[j];
        hit.b2 = pl->b2[j];
        PathResult res;
        PathState ps;
        path_start(&res, &ps);
        ps.T[0] = dual_rgb(0, make_float3(tr[j], tg[j], tb[j]));
        ps.prev_delta[0] = !(pdf[j] > 0.0f);
        ps.P_prev[0] = dual_f(0, ps.prev_delta[0] ? 1.0f : 1.0f / pdf[j]);
        ps.eta_scale = eta[j];
        SampleSource src;
        src.stored = pl->stored[j];
        src.key = pl->key[j];
        if (hit.prim == 0xffffffffu) {
            path_add_escaped(sc, &res, &ps, 1u, ray.d);
            lr[j] += res.c[0].x;
            lg[j] += res.c[0].y;
            lb[j] += res.c[0].z;
            pl->flags[j] = 0u;
            continue;
        }
        const SurfacePoint sp = surface_at(sc->prims, sc->verts, sc->spheres, ray, hit);
        const Primitive prim = sc->prims[hit.prim];
        path_add_hit_emission(sc, &res, &ps, 1u, &prim, &sp, -ray.d,
                              make_float3(pl->ppx[j], pl->ppy[j], pl->ppz[j]));
        uint flags = 0u;
        if (bounce < sc->info.max_depth) {
            const uint base = MLT_DIMS_CAMERA + MLT_DIMS_PER_BOUNCE * bounce;
            const Frame frame = frame_from_normal(sp.ns);
            const float3 wo = frame_to_local(frame, -ray.d);
            PathVertex v;
            path_resolve_materials(sc, 1u, prim.material, &sp, -ray.d, &v);
            if (v.nondelta[0] && sc->info.num_lights > 0u)
                path_next_event(sc, &src, base, &sp, frame, wo, &v, &ps, 1u, &res);
            BsdfSample bs;
            DualRGB f[MLT_MAX_SCENES];
            DualF bpdf[MLT_MAX_SCENES];
            if (path_sample_bsdf(&src, base, 0u, 1u, wo, &v, &bs, f, bpdf) &&
                path_extend(&ps, 1u, f, bpdf, fabs(bs.wi.z), v.nondelta)) {
                ps.eta_scale *= bsdf_eta_scale(&v.mat[0], wo, bs.wi);
                if (!(rr_base != 0u && bounce >= 1u) ||
                    path_roulette(&src, rr_base + bounce, 1u, &ps)) {
                    const float3 wi_world = frame_to_world(frame, bs.wi);
                    const float3 o = offset_ray_origin(sp.p, sp.ng, wi_world);
                    pl->ox[j] = o.x;
                    pl->oy[j] = o.y;
                    pl->oz[j] = o.z;
                    pl->dx[j] = wi_world.x;
                    pl->dy[j] = wi_world.y;
                    pl->dz[j] = wi_world.z;
                    pl->ppx[j] = sp.p.x;
                    pl->ppy[j] = sp.p.y;
                    pl->ppz[j] = sp.p.z;
                    tr[j] = ps.T[0].v.x;
                    tg[j] = ps.T[0].v.y;
                    tb[j] = ps.T[0].v.z;
                    pdf[j] = bpdf[0].n > 0 ? 0.0f : bpdf[0].v;
                    eta[j] = ps.eta_scale;
                    flags = MLT_LANE_ALIVE;
                }
            }
        }
        lr[j] += res.c[0].x;
        lg[j] += res.c[0].y;
        lb[j] += res.c[0].z;
        *rays += res.rays; // its shadow ray; the closest hit was counted by lanes_extend
        pl->flags[j] = flags;
    }
    st->tr = vload8(0, tr);
    st->tg = vload8(0, tg);
    st->tb = vload8(0, tb);
    st->lr = vload8(0, lr);
    st->lg = vload8(0, lg);
    st->lb = vload8(0, lb);
    st->pdf = vload8(0, pdf);
    st->eta = vload8(0, eta);
}

// One bounce's shading of all eight lanes: emission at the hit, then (below max_depth) a light
// sample, a BSDF sample and roulette. key: each lane's hash stream (chained: the stored vectors
// instead, lanes_dim); rr_base as trace_path's. chained, conductor, fallback, lights_any:
// constants of the kernel (the chains' samples; the conductor's lanes; lanes_fallback for the
// vertices the lane-wide code does not cover; sample_light for every lane's light sample).
MLT_LANE_FN void lanes_shade(const SceneView* sc, ulong8 key, uint bounce, uint rr_base,
                             const int chained, const int conductor, const int fallback,
                             const int lights_any, PathLanes* pl, LaneState* st, uint* rays) {
    const MLT_GLOBAL Primitive* prims = sc->prims;
    const MLT_GLOBAL Vertex* verts = sc->verts;
    const MLT_GLOBAL Light* lights = sc->lights;
    const MLT_GLOBAL Material* materials = sc->materials_s;
    const uint8 fl = vload8(0, pl->flags);
    const uint8 ph_raw = vload8(0, pl->prim);
    const int8 alive = convert_int8((fl & MLT_LANE_ALIVE) != 0u);
    const int8 hit = alive & convert_int8(ph_raw != 0xffffffffu);
    // Loaded before lanes_fallback writes its lanes' next rays.
    const float8 dx = MLT_L8(pl->dx), dy = MLT_L8(pl->dy), dz = MLT_L8(pl->dz);
    const float8 t = MLT_L8(pl->t), b1 = MLT_L8(pl->b1), b2 = MLT_L8(pl->b2);
    const float8 b0 = 1.0f - b1 - b2;
    // The lanes shaded lane-wide (lw) and by the fallback (fb). Without the fallback the scene
    // has nothing else (host/upload/lane_support.h): every hit is lane-wide, and lanes without
    // one read primitive 0, a triangle, so every gather stays in bounds and the masks drop it.
    int8 lw = hit, fb = (int8)(0);
    uint8 ph = select(ph_raw, (uint8)(0u), convert_uint8(hit == 0));
    if (fallback) {
#define MLT_PLANE_(k)                                                                              \
    ((MLT_PRIM_LANE_FLAT(prims[k].kind, prims[k].flags) &&                                         \
      materials[prims[k].material].lane_class != MLT_LANE_CLASS_NONE)                              \
         ? 1u                                                                                      \
         : 0u)
        lw = hit & convert_int8(MLT_G8U(MLT_PLANE_, ph) != 0u);
        fb = hit & ~lw;
        // An escaped ray meets the infinite light: the fallback adds it (path_add_escaped).
        if (lights_any && sc->info.infinite_light >= 0) fb |= alive & ~hit;
        if (any(fb)) lanes_fallback(sc, bounce, rr_base, fb, pl, st, rays);
        const uint8 fb_flags = select((uint8)(0u), vload8(0, pl->flags), convert_uint8(fb));
        if (!any(lw)) {
            vstore8(fb_flags, 0, pl->flags);
            return;
        }
        // Primitive 0 may be a sphere here: the other lanes gather a lane-wide lane's.
        int lwa[MLT_LANES];
        vstore8(lw, 0, lwa);
        uint safe = 0u;
        for (uint j = MLT_LANES; j-- > 0u;)
            if (lwa[j]) safe = pl->prim[j];
        ph = select((uint8)(safe), ph_raw, convert_uint8(lw));
        vstore8(fb_flags, 0, pl->flags);
    }

    // The hit point and its geometric normal (flipped as surface_at_triangle flips it).
#define MLT_PV_(k, v, c) verts[prims[k].v].p[c]
#define MLT_P0X_(k) MLT_PV_(k, v0, 0)
#define MLT_P0Y_(k) MLT_PV_(k, v0, 1)
#define MLT_P0Z_(k) MLT_PV_(k, v0, 2)
#define MLT_P1X_(k) MLT_PV_(k, v1, 0)
#define MLT_P1Y_(k) MLT_PV_(k, v1, 1)
#define MLT_P1Z_(k) MLT_PV_(k, v1, 2)
#define MLT_P2X_(k) MLT_PV_(k, v2, 0)
#define MLT_P2Y_(k) MLT_PV_(k, v2, 1)
#define MLT_P2Z_(k) MLT_PV_(k, v2, 2)
#define MLT_PFLIP_(k) ((prims[k].flags & MLT_PRIM_FLIP_NORMAL) ? -1.0f : 1.0f)
#define MLT_PLIGHT_(k) prims[k].light
#define MLT_PMAT_(k) prims[k].material
    const float8 p0x = MLT_G8F(MLT_P0X_, ph), p0y = MLT_G8F(MLT_P0Y_, ph),
                 p0z = MLT_G8F(MLT_P0Z_, ph);
    const float8 p1x = MLT_G8F(MLT_P1X_, ph), p1y = MLT_G8F(MLT_P1Y_, ph),
                 p1z = MLT_G8F(MLT_P1Z_, ph);
    const float8 p2x = MLT_G8F(MLT_P2X_, ph), p2y = MLT_G8F(MLT_P2Y_, ph),
                 p2z = MLT_G8F(MLT_P2Z_, ph);
    const float8 e1x = p1x - p0x, e1y = p1y - p0y, e1z = p1z - p0z;
    const float8 e2x = p2x - p0x, e2y = p2y - p0y, e2z = p2z - p0z;
    const float8 px = p0x * b0 + p1x * b1 + p2x * b2;
    const float8 py = p0y * b0 + p1y * b1 + p2y * b2;
    const float8 pz = p0z * b0 + p1z * b1 + p2z * b2;
    float8 nx = e1y * e2z - e1z * e2y, ny = e1z * e2x - e1x * e2z, nz = e1x * e2y - e1y * e2x;
    const float8 il = MLT_G8F(MLT_PFLIP_, ph) / sqrt(nx * nx + ny * ny + nz * nz);
    nx *= il;
    ny *= il;
    nz *= il;
    const float8 cos_o = -(dx * nx + dy * ny + dz * nz);

    // Emission reached by BSDF sampling or seen from the camera (pdf 0: weight 1).
    const int8 plight = MLT_G8I(MLT_PLIGHT_, ph);
    const uint8 lidx = convert_uint8(select(plight, (int8)(0), plight < 0));
#define MLT_LTWO_(k) (lights[k].twosided ? 1.0f : 0.0f)
#define MLT_LSEL_(k) (lights[k].select_prob / lights[k].area)
#define MLT_LR_(k) lights[k].L[0]
#define MLT_LG_(k) lights[k].L[1]
#define MLT_LB_(k) lights[k].L[2]
    {
        const int8 emits =
            lw & (plight >= 0) & ((MLT_G8F(MLT_LTWO_, lidx) > 0.0f) | (cos_o > 0.0f));
        const float8 light_pdf = MLT_G8F(MLT_LSEL_, lidx) * (t * t) / fabs(cos_o);
        const float8 w = select((float8)(1.0f), st->pdf / (st->pdf + light_pdf), st->pdf > 0.0f);
        const float8 k = select((float8)(0.0f), w, emits);
        st->lr += select((float8)(0.0f), st->tr * MLT_G8F(MLT_LR_, lidx) * k, k > 0.0f);
        st->lg += select((float8)(0.0f), st->tg * MLT_G8F(MLT_LG_, lidx) * k, k > 0.0f);
        st->lb += select((float8)(0.0f), st->tb * MLT_G8F(MLT_LB_, lidx) * k, k > 0.0f);
    }
    const int8 scatter = lw & (int8)(bounce < sc->info.max_depth ? -1 : 0);
    // Every lane not continued below ends, but a fallback lane keeps the flags it set.
    const uint8 kept_flags = select((uint8)(0u), vload8(0, pl->flags), convert_uint8(fb));
    if (!any(scatter)) {
        vstore8(kept_flags, 0, pl->flags);
        return;
    }

    const uint8 pmat = MLT_G8U(MLT_PMAT_, ph);
#define MLT_MR_(k) materials[k].reflectance[0]
#define MLT_MG_(k) materials[k].reflectance[1]
#define MLT_MB_(k) materials[k].reflectance[2]
    const float8 Rr = MLT_G8F(MLT_MR_, pmat), Rg = MLT_G8F(MLT_MG_, pmat),
                 Rb = MLT_G8F(MLT_MB_, pmat);
#define MLT_MTYPE_(k) materials[k].type
#define MLT_MAX_(k) materials[k].alpha_x
#define MLT_MER_(k) materials[k].cond_eta[0]
#define MLT_MEG_(k) materials[k].cond_eta[1]
#define MLT_MEB_(k) materials[k].cond_eta[2]
#define MLT_MKR_(k) materials[k].cond_k[0]
#define MLT_MKG_(k) materials[k].cond_k[1]
#define MLT_MKB_(k) materials[k].cond_k[2]
    const int8 is_cond = conductor
                             ? convert_int8(MLT_G8U(MLT_MTYPE_, pmat) == (uint8)(MLT_MAT_CONDUCTOR))
                             : (int8)(0);
    const int any_cond = conductor && any(is_cond);
    ConductorLanes cond;
    if (any_cond) {
        const uint8 cm = select((uint8)(0u), pmat, convert_uint8(is_cond));
        cond.alpha = select((float8)(1.0f), MLT_G8F(MLT_MAX_, cm), is_cond);
        cond.er = MLT_G8F(MLT_MER_, cm);
        cond.eg = MLT_G8F(MLT_MEG_, cm);
        cond.eb = MLT_G8F(MLT_MEB_, cm);
        cond.kr = MLT_G8F(MLT_MKR_, cm);
        cond.kg = MLT_G8F(MLT_MKG_, cm);
        cond.kb = MLT_G8F(MLT_MKB_, cm);
    }
    // The shading frame about the geometric normal, as trace_path's frame_from_normal(sp.ns)
    // (vecmath.h): wo may lie below it, and each BSDF works on wo's side, as the scalar ones do.
    const float8 sign = select((float8)(-1.0f), (float8)(1.0f), nz >= 0.0f);
    const float8 a = -1.0f / (sign + nz);
    const float8 b = nx * ny * a;
    const float8 fsx = 1.0f + sign * nx * nx * a, fsy = sign * b, fsz = -sign * nx;
    const float8 ftx = b, fty = sign + ny * ny * a, ftz = -ny;
    const float8 wox = -(dx * fsx + dy * fsy + dz * fsz);
    const float8 woy = -(dx * ftx + dy * fty + dz * ftz);
    const float8 woz = cos_o;
    const uint base = MLT_DIMS_CAMERA + MLT_DIMS_PER_BOUNCE * bounce;

    // Next-event estimation (dimensions base + 3 .. base + 5, as path_next_event): the light's
    // direction wi, solid-angle pdf (selection included), radiance, whether it is a delta light,
    // and the shadow segment, as sample_light and light_sample_occluded make them.
    // The segment and the radiance are computed after the BSDF's evaluation, so that they are
    // not live across it (kept live, the conductor's kernel ran 0.87x).
    float8 wx, wy, wz, light_pdf, qx, qy, qz, lnx, lny, lnz;
    uint8 li;
    int8 light_ok, light_delta;
    float ls_out[17][MLT_LANES]; // lights_any: each lane's sample_light results
    if (lights_any) {
        // Any light: sample_light lane by lane.
        int ok[MLT_LANES], delta[MLT_LANES], go[MLT_LANES];
        vstore8(px, 0, ls_out[0]);
        vstore8(py, 0, ls_out[1]);
        vstore8(pz, 0, ls_out[2]);
        vstore8(nx, 0, ls_out[3]);
        vstore8(ny, 0, ls_out[4]);
        vstore8(nz, 0, ls_out[5]);
        vstore8(scatter, 0, go);
        for (uint j = 0; j < MLT_LANES; ++j) {
            ok[j] = 0;
            delta[j] = 0;
            for (uint f = 6; f < 17; ++f)
                ls_out[f][j] = 0.0f;
            if (!go[j]) continue;
            const float3 p = make_float3(ls_out[0][j], ls_out[1][j], ls_out[2][j]);
            LightSample ls;
            if (!sample_light(sc, p, lane_dim(pl, j, base + 3u),
                              make_float2(lane_dim(pl, j, base + 4u), lane_dim(pl, j, base + 5u)),
                              &ls))
                continue;
            const float3 o =
                offset_ray_origin(p, make_float3(ls_out[3][j], ls_out[4][j], ls_out[5][j]), ls.wi);
            float3 d = ls.wi;
            float tmax = MLT_INF;
            if (ls.finite) {
                float3 target = ls.p_light;
                if (dot(ls.n_light, ls.n_light) > 0.0f)
                    target = offset_ray_origin(ls.p_light, ls.n_light, -ls.wi);
                d = target - o;
                tmax = length(d);
                if (!(tmax > 0.0f)) continue;
                d /= tmax;
            }
            ok[j] = 1;
            delta[j] = ls.pdf.n > 0;
            ls_out[6][j] = ls.wi.x;
            ls_out[7][j] = ls.wi.y;
            ls_out[8][j] = ls.wi.z;
            ls_out[9][j] = ls.pdf.v;
            ls_out[10][j] = ls.Le.v.x;
            ls_out[11][j] = ls.Le.v.y;
            ls_out[12][j] = ls.Le.v.z;
            ls_out[13][j] = tmax;
            pl->sox[j] = o.x;
            pl->soy[j] = o.y;
            pl->soz[j] = o.z;
            ls_out[14][j] = d.x;
            ls_out[15][j] = d.y;
            ls_out[16][j] = d.z;
        }
        light_ok = vload8(0, ok) != 0;
        light_delta = vload8(0, delta) != 0;
        wx = vload8(0, ls_out[6]);
        wy = vload8(0, ls_out[7]);
        wz = vload8(0, ls_out[8]);
        light_pdf = vload8(0, ls_out[9]);
    } else {
        // Triangle area lights only: a light by the light CDF, a point on its triangle as
        // sample_area_light_point places it, all lane-wide.
        const float8 ul = lanes_dim(pl, key, chained, base + 3u);
#define MLT_LSELECT_(u) light_select(sc->light_cdf, sc->info.num_lights, u)
        li = MLT_G8U(MLT_LSELECT_, ul);
        const float8 u1 = lanes_dim(pl, key, chained, base + 4u),
                     u2 = lanes_dim(pl, key, chained, base + 5u);
        const int8 lo = u1 < u2;
        const float8 lb1 = select(u1 - 0.5f * u2, 0.5f * u1, lo);
        const float8 lb2 = select(0.5f * u2, u2 - 0.5f * u1, lo);
#define MLT_LP_(k, f, c) lights[k].f[c]
#define MLT_LPX_(k) MLT_LP_(k, pos_dir, 0)
#define MLT_LPY_(k) MLT_LP_(k, pos_dir, 1)
#define MLT_LPZ_(k) MLT_LP_(k, pos_dir, 2)
#define MLT_LE1X_(k) MLT_LP_(k, edge1, 0)
#define MLT_LE1Y_(k) MLT_LP_(k, edge1, 1)
#define MLT_LE1Z_(k) MLT_LP_(k, edge1, 2)
#define MLT_LE2X_(k) MLT_LP_(k, edge2, 0)
#define MLT_LE2Y_(k) MLT_LP_(k, edge2, 1)
#define MLT_LE2Z_(k) MLT_LP_(k, edge2, 2)
#define MLT_LNX_(k) MLT_LP_(k, axis, 0)
#define MLT_LNY_(k) MLT_LP_(k, axis, 1)
#define MLT_LNZ_(k) MLT_LP_(k, axis, 2)
        qx = MLT_G8F(MLT_LPX_, li) + MLT_G8F(MLT_LE1X_, li) * lb1 + MLT_G8F(MLT_LE2X_, li) * lb2;
        qy = MLT_G8F(MLT_LPY_, li) + MLT_G8F(MLT_LE1Y_, li) * lb1 + MLT_G8F(MLT_LE2Y_, li) * lb2;
        qz = MLT_G8F(MLT_LPZ_, li) + MLT_G8F(MLT_LE1Z_, li) * lb1 + MLT_G8F(MLT_LE2Z_, li) * lb2;
        wx = qx - px;
        wy = qy - py;
        wz = qz - pz;
        const float8 dist2 = wx * wx + wy * wy + wz * wz;
        const float8 dist = sqrt(dist2);
        const float8 idist = 1.0f / dist;
        wx *= idist;
        wy *= idist;
        wz *= idist;
        lnx = MLT_G8F(MLT_LNX_, li);
        lny = MLT_G8F(MLT_LNY_, li);
        lnz = MLT_G8F(MLT_LNZ_, li);
        const float8 cos_l = -(wx * lnx + wy * lny + wz * lnz);
        const int8 emits_l = (MLT_G8F(MLT_LTWO_, li) > 0.0f) | (cos_l > 0.0f);
        light_pdf = MLT_G8F(MLT_LSEL_, li) * dist2 / fabs(cos_l);
        // As sample_light: a positive distance, a finite positive pdf, radiance towards p.
        light_ok = (dist > 0.0f) & (fabs(cos_l) > 0.0f) & emits_l & (light_pdf > 0.0f) &
                   isfinite(light_pdf);
        light_delta = (int8)(0);
    }
    const float8 wiz = wx * nx + wy * ny + wz * nz;
    const float8 cos_i = fabs(wiz);
    const int8 same_side = wiz * woz > 0.0f; // same_hemisphere(wo, wi)
    // Diffuse: f = R / pi and the cosine pdf; conductor lanes replace both.
    float8 nfr = Rr * MLT_INV_PI, nfg = Rg * MLT_INV_PI, nfb = Rb * MLT_INV_PI;
    float8 bsdf_pdf_l = cos_i * MLT_INV_PI;
    if (any_cond) {
        const float8 wix = wx * fsx + wy * fsy + wz * fsz, wiy = wx * ftx + wy * fty + wz * ftz;
        float8 cfr, cfg, cfb, cpdf;
        conductor_eval8(&cond, wox, woy, woz, wix, wiy, wiz, &cfr, &cfg, &cfb, &cpdf);
        nfr = select(nfr, cfr, is_cond);
        nfg = select(nfg, cfg, is_cond);
        nfb = select(nfb, cfb, is_cond);
        bsdf_pdf_l = select(bsdf_pdf_l, cpdf, is_cond);
    }
    // The BSDF needs wi on wo's side. A delta light's sample has no BSDF technique (dual.h:
    // its pdf has a delta factor, so the sum keeps it alone).
    const int8 nee_ok = scatter & same_side & light_ok;
    const float8 g =
        select((float8)(0.0f),
               cos_i / (light_pdf + select(bsdf_pdf_l, (float8)(0.0f), light_delta)), nee_ok);
    float8 Lr_l, Lg_l, Lb_l, sox, soy, soz, sdx, sdy, sdz, sd;
    if (lights_any) {
        Lr_l = vload8(0, ls_out[10]);
        Lg_l = vload8(0, ls_out[11]);
        Lb_l = vload8(0, ls_out[12]);
        sd = vload8(0, ls_out[13]);
        sox = vload8(0, pl->sox);
        soy = vload8(0, pl->soy);
        soz = vload8(0, pl->soz);
        sdx = vload8(0, ls_out[14]);
        sdy = vload8(0, ls_out[15]);
        sdz = vload8(0, ls_out[16]);
    } else {
        Lr_l = MLT_G8F(MLT_LR_, li);
        Lg_l = MLT_G8F(MLT_LG_, li);
        Lb_l = MLT_G8F(MLT_LB_, li);
        // The shadow ray between the two offset points (surface.h's offset_ray_origin at each end).
        const float8 sgo_l =
            select((float8)(1.0f), (float8)(-1.0f), (nx * wx + ny * wy + nz * wz) < 0.0f);
        sox = offset_lane8(px, nx * sgo_l);
        soy = offset_lane8(py, ny * sgo_l);
        soz = offset_lane8(pz, nz * sgo_l);
        const float8 sgl =
            select((float8)(1.0f), (float8)(-1.0f), (lnx * wx + lny * wy + lnz * wz) > 0.0f);
        const float8 tx = offset_lane8(qx, lnx * sgl), ty = offset_lane8(qy, lny * sgl),
                     tz = offset_lane8(qz, lnz * sgl);
        const float8 sx = tx - sox, sy = ty - soy, sz = tz - soz;
        sd = sqrt(sx * sx + sy * sy + sz * sz);
        const float8 isd = 1.0f / sd;
        sdx = sx * isd;
        sdy = sy * isd;
        sdz = sz * isd;
    }
    const float8 gr = st->tr * nfr * Lr_l * g;
    const float8 gg = st->tg * nfg * Lg_l * g;
    const float8 gb = st->tb * nfb * Lb_l * g;
    vstore8(gr, 0, pl->sr);
    vstore8(gg, 0, pl->sg);
    vstore8(gb, 0, pl->sb);
    vstore8(sox, 0, pl->sox);
    vstore8(soy, 0, pl->soy);
    vstore8(soz, 0, pl->soz);
    vstore8(sdx, 0, pl->sdx);
    vstore8(sdy, 0, pl->sdy);
    vstore8(sdz, 0, pl->sdz);
    vstore8(sd, 0, pl->stmax);

    // BSDF sampling (dimensions base + 1, base + 2; one lobe, so base + 0 is unread): a cosine
    // direction on wo's side by the concentric map (diffuse_sample), weight f cos / pdf = R;
    // conductor lanes sample a visible normal.
    const float8 v1 = lanes_dim(pl, key, chained, base + 1u),
                 v2 = lanes_dim(pl, key, chained, base + 2u);
    float8 lx, ly;
    sample_uniform_disk_concentric8(v1, v2, &lx, &ly);
    const float8 cz = sqrt(fmax(0.0f, 1.0f - lx * lx - ly * ly));
    float8 lz = select(cz, -cz, woz < 0.0f);
    int8 sampled = (woz != 0.0f) & (cz > 0.0f); // a direction with a nonzero pdf
    float8 wr = Rr, wg = Rg, wb = Rb, spdf = cz * MLT_INV_PI;
    if (any_cond) {
        float8 cx, cy, ccz, cfr, cfg, cfb, cpdf;
        conductor_sample8(&cond, wox, woy, woz, v1, v2, &cx, &cy, &ccz);
        conductor_eval8(&cond, wox, woy, woz, cx, cy, ccz, &cfr, &cfg, &cfb, &cpdf);
        // conductor_lobe_sample: wi on wo's side, and a nonzero pdf (path_sample_bsdf).
        const int8 cok = (woz != 0.0f) & (ccz * woz > 0.0f) & (cpdf > 0.0f);
        const float8 cw = select((float8)(0.0f), fabs(ccz) / cpdf, cok);
        lx = select(lx, cx, is_cond);
        ly = select(ly, cy, is_cond);
        lz = select(lz, ccz, is_cond);
        sampled = select(sampled, cok, is_cond);
        wr = select(wr, cfr * cw, is_cond);
        wg = select(wg, cfg * cw, is_cond);
        wb = select(wb, cfb * cw, is_cond);
        spdf = select(spdf, cpdf, is_cond);
    }
    float8 ux = fsx * lx + ftx * ly + nx * lz;
    float8 uy = fsy * lx + fty * ly + ny * lz;
    float8 uz = fsz * lx + ftz * ly + nz * lz;
    const float8 iu = 1.0f / sqrt(ux * ux + uy * uy + uz * uz);
    ux *= iu;
    uy *= iu;
    uz *= iu;
    const float8 sgo =
        select((float8)(1.0f), (float8)(-1.0f), (nx * ux + ny * uy + nz * uz) < 0.0f);
    float8 tr = st->tr * wr, tg = st->tg * wg, tb = st->tb * wb;
    // The path ends where no direction was sampled or the throughput is zero (path_extend).
    int8 cont = scatter & sampled & ((tr > 0.0f) | (tg > 0.0f) | (tb > 0.0f));
    // Russian roulette from the second scattering event (path_roulette): survive with
    // probability min(1, max T times the eta scale), divide by it. The lane-wide BSDFs do not
    // refract; the eta scale is the fallback's refractions'.
    if (rr_base != 0u && bounce >= 1u) {
        const float8 q = fmax(tr, fmax(tg, tb)) * st->eta;
        const int8 rolled = q < 1.0f;
        const int8 survive = lanes_dim(pl, key, chained, rr_base + bounce) < q;
        cont &= ~rolled | survive;
        const float8 inv = select((float8)(1.0f), 1.0f / q, rolled);
        tr *= inv;
        tg *= inv;
        tb *= inv;
    }
    // The fallback's lanes keep what it wrote (without the fallback, lw covers every lane
    // that goes on, and the selects fold away).
    st->tr = select(st->tr, tr, lw);
    st->tg = select(st->tg, tg, lw);
    st->tb = select(st->tb, tb, lw);
    st->pdf = select(st->pdf, spdf, lw);
#define MLT_LANE_PUT_(field, value) vstore8(select(vload8(0, pl->field), (value), lw), 0, pl->field)
    MLT_LANE_PUT_(ox, offset_lane8(px, nx * sgo));
    MLT_LANE_PUT_(oy, offset_lane8(py, ny * sgo));
    MLT_LANE_PUT_(oz, offset_lane8(pz, nz * sgo));
    MLT_LANE_PUT_(dx, ux);
    MLT_LANE_PUT_(dy, uy);
    MLT_LANE_PUT_(dz, uz);
    MLT_LANE_PUT_(ppx, px);
    MLT_LANE_PUT_(ppy, py);
    MLT_LANE_PUT_(ppz, pz);
#undef MLT_LANE_PUT_
    const uint8 out = select((uint8)(0u), (uint8)(MLT_LANE_ALIVE), convert_uint8(cont)) |
                      select((uint8)(0u), (uint8)(MLT_LANE_SHADOW), convert_uint8(g > 0.0f));
    vstore8(select(kept_flags, out, convert_uint8(lw)), 0, pl->flags);
}

// The bounces of eight paths whose camera rays, x_0 and flags `pl` holds: each lane's radiance
// in out_r/g/b, the rays cast added to *rays. Constants as lanes_shade's.
MLT_LANE_FN void lanes_run(const SceneView* sc, PathLanes* pl, ulong8 key, uint rr_base,
                           const int chained, const int conductor, const int fallback,
                           const int lights_any, float* out_r, float* out_g, float* out_b,
                           uint* rays) {
    LaneState st;
    st.tr = st.tg = st.tb = (float8)(1.0f);
    st.lr = st.lg = st.lb = (float8)(0.0f);
    st.pdf = (float8)(0.0f);
    st.eta = (float8)(1.0f);
    for (uint bounce = 0; bounce <= sc->info.max_depth; ++bounce) {
        if (!any(vload8(0, pl->flags) != 0u)) break;
        lanes_extend(sc, pl, rays);
        lanes_shade(sc, key, bounce, rr_base, chained, conductor, fallback, lights_any, pl, &st,
                    rays);
        lanes_shadow(sc, pl, &st, rays);
    }
    vstore8(st.lr, 0, out_r);
    vstore8(st.lg, 0, out_g);
    vstore8(st.lb, 0, out_b);
}

// Lane j's camera ray through raster position `raster`, its path alive iff `alive`.
MLT_FN void lanes_start(const SceneInfo* info, PathLanes* pl, uint j, float2 raster, int alive) {
    const Ray r = camera_ray(info, raster);
    pl->ox[j] = r.o.x;
    pl->oy[j] = r.o.y;
    pl->oz[j] = r.o.z;
    pl->dx[j] = r.d.x;
    pl->dy[j] = r.d.y;
    pl->dz[j] = r.d.z;
    pl->ppx[j] = r.o.x;
    pl->ppy[j] = r.o.y;
    pl->ppz[j] = r.o.z;
    pl->flags[j] = alive ? MLT_LANE_ALIVE : 0u;
}

// Samples sample0 .. sample0 + 7 of pixel `pixel` (lanes beyond `count` stay idle): each lane's
// radiance in out_r/g/b, and the rays cast added to *rays. conductor, fallback, lights_any: the
// kernel's constants (lanes_shade).
MLT_LANE_FN void trace_paths8(const SceneView* sc, uint seed, uint pixel, uint sample0, uint count,
                              uint rr_base, const int conductor, const int fallback,
                              const int lights_any, float* out_r, float* out_g, float* out_b,
                              uint* rays) {
    PathLanes pl;
    const SceneInfo* info = &sc->info;
    const float px = (float)(pixel % info->width), py = (float)(pixel / info->width);
    for (uint j = 0; j < MLT_LANES; ++j) {
        const ulong k = rng_key(MLT_RNG_PATH_TRACE, seed, pixel, sample0 + j);
        lanes_start(info, &pl, j, make_float2(px + hash_uniform(k, 0u), py + hash_uniform(k, 1u)),
                    j < count);
        pl.key[j] = k;
        pl.stored[j] = 0;
    }
    const ulong8 key = rng_key8(MLT_RNG_PATH_TRACE, seed, (uint8)(pixel),
                                (uint8)(sample0) + (uint8)(0u, 1u, 2u, 3u, 4u, 5u, 6u, 7u));
    lanes_run(sc, &pl, key, rr_base, 0, conductor, fallback, lights_any, out_r, out_g, out_b, rays);
}

// The paths of eight Markov chains' states u[j] (ALGORITHM.md §3: the raster position from
// u[j][0], u[j][1] as mlt_evaluate's, every other dimension read from the vector), lane j alive
// iff bit j of `alive`; u[j] must point to a vector even for an idle lane (the reads are
// lane-wide). Output as trace_paths8's.
MLT_LANE_FN void trace_chains8(const SceneView* sc, const MLT_GLOBAL float* const* u, uint alive,
                               uint rr_base, const int conductor, const int fallback,
                               const int lights_any, float* out_r, float* out_g, float* out_b,
                               uint* rays) {
    PathLanes pl;
    const SceneInfo* info = &sc->info;
    for (uint j = 0; j < MLT_LANES; ++j) {
        lanes_start(info, &pl, j,
                    make_float2(u[j][0] * (float)info->width, u[j][1] * (float)info->height),
                    (alive >> j) & 1u);
        pl.key[j] = 0ul;
        pl.stored[j] = u[j];
    }
    lanes_run(sc, &pl, (ulong8)(0ul), rr_base, 1, conductor, fallback, lights_any, out_r, out_g,
              out_b, rays);
}

#endif // MLTEDIT_PATH_LANES_H
