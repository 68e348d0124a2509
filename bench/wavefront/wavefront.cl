// bench/wavefront/wavefront.cl: a feasibility probe for issue 12, not product code. Path tracing
// with its shading SIMD across rays: eight paths per work-item in float8 lanes. wf_paths8 runs
// all of eight paths in one work-item (rays traced lane by lane, vertices shaded together); the
// other kernels are the same stages as a wavefront over structure-of-arrays state, with the
// shade stage in float8 lanes (wf_shade8) or one path per work-item in plain scalar arithmetic
// (wf_shade), the form PoCL's work-group vectoriser would have to vectorise by itself.
//
// Only what the Cornell boxes need: triangles whose shading normals are the face's, untextured
// diffuse materials, isotropic rough conductors (in wf_shade8 only, compiled in with
// -DWF_CONDUCTOR=1), triangle area lights of equal selection probability, no other lights, one
// scene, no Russian roulette. bench/wavefront.cpp refuses other scenes. The estimator is trace_path's
// (next-event estimation and BSDF sampling, balance heuristic; ALGORITHM.md §2) with the
// same primary-sample dimensions, so its mean agrees with `mltedit render --rr off` within
// noise, but not its bits: the operations run in another order. Extend and shadow call the
// product's traversal (bvh_traverse.h) unchanged.
#include "kernels/shared/geometry/bvh_traverse.h"
#include "kernels/shared/geometry/camera.h"
#include "kernels/shared/core/rng.h"
#include "kernels/shared/geometry/scene_view.h"
#include "kernels/shared/geometry/surface.h"
#include "kernels/shared/bsdf/bsdf_lanes.h"

// SoA state, one float array per field: index f * n + i.
#define WF_OX 0
#define WF_OY 1
#define WF_OZ 2
#define WF_DX 3
#define WF_DY 4
#define WF_DZ 5
#define WF_T 6
#define WF_B1 7
#define WF_B2 8
#define WF_TR 9
#define WF_TG 10
#define WF_TB 11
#define WF_LR 12
#define WF_LG 13
#define WF_LB 14
#define WF_PDF 15
#define WF_SOX 16
#define WF_SOY 17
#define WF_SOZ 18
#define WF_SDX 19
#define WF_SDY 20
#define WF_SDZ 21
#define WF_STMAX 22
#define WF_SR 23
#define WF_SG 24
#define WF_SB 25
#define WF_FIELDS 26
#ifndef WF_CONDUCTOR
#define WF_CONDUCTOR 0
#endif
// Path i's pixel and sample offset within its wave of WF_K paths per pixel: pixel-minor (path i
// in pixel i mod npix: a wave is WF_K sweeps over the image) or, with WF_PIXEL_MAJOR, a pixel's
// WF_K paths side by side (so that eight lanes can be eight samples of one pixel).
#ifdef WF_PIXEL_MAJOR
#define WF_PIX(i, npix) ((i) / WF_K)
#define WF_SUB(i, npix) ((i) % WF_K)
#else
#define WF_PIX(i, npix) ((i) % (npix))
#define WF_SUB(i, npix) ((i) / (npix))
#endif
#ifndef WF_K
#define WF_K 1u
#endif
#define S(f) st[(size_t)(f) * n + i]

MLT_FN void wf_generate_one(const SceneView* scp, uint seed, uint sample, uint n,
                            __global float* st, __global uint* prim_hit, __global uint* flags,
                            uint i) {
    const SceneInfo info = scp->info;
    const uint npix = info.width * info.height, pix = WF_PIX(i, npix);
    ulong key = rng_key(MLT_RNG_PATH_TRACE, seed, pix, sample + WF_SUB(i, npix));
    float2 raster = (float2)((float)(pix % info.width) + hash_uniform(key, 0u),
                             (float)(pix / info.width) + hash_uniform(key, 1u));
    Ray r = camera_ray(&info, raster);
    S(WF_OX) = r.o.x; S(WF_OY) = r.o.y; S(WF_OZ) = r.o.z;
    S(WF_DX) = r.d.x; S(WF_DY) = r.d.y; S(WF_DZ) = r.d.z;
    S(WF_TR) = 1.0f; S(WF_TG) = 1.0f; S(WF_TB) = 1.0f;
    S(WF_LR) = 0.0f; S(WF_LG) = 0.0f; S(WF_LB) = 0.0f;
    S(WF_PDF) = 0.0f;
    flags[i] = 1u; // bit 0: alive; bit 1: a shadow ray pending
    prim_hit[i] = 0xffffffffu;
}

MLT_FN void wf_extend_one(const SceneView* scp, uint n, __global float* st,
                          __global uint* prim_hit, __global const uint* flags,
                          __global uint* rays, uint i) {
    if (!(flags[i] & 1u)) return;
    Ray r;
    r.o = (float3)(S(WF_OX), S(WF_OY), S(WF_OZ));
    r.d = (float3)(S(WF_DX), S(WF_DY), S(WF_DZ));
    r.tmax = MLT_INF;
    Hit h;
    rays[i] += 1u;
    if (scene_intersect(scp->nodes, scp->packs, scp->prims, scp->spheres, r, &h)) {
        prim_hit[i] = h.prim;
        S(WF_T) = h.t; S(WF_B1) = h.b1; S(WF_B2) = h.b2;
    } else {
        prim_hit[i] = 0xffffffffu;
    }
}

MLT_FN void wf_shadow_one(const SceneView* scp, uint n, __global float* st,
                          __global uint* flags, __global uint* rays, uint i) {
    if (!(flags[i] & 2u)) return;
    flags[i] &= ~2u;
    rays[i] += 1u;
    Ray r;
    r.o = (float3)(S(WF_SOX), S(WF_SOY), S(WF_SOZ));
    r.d = (float3)(S(WF_SDX), S(WF_SDY), S(WF_SDZ));
    r.tmax = S(WF_STMAX);
    if (!scene_occluded(scp->nodes, scp->packs, scp->prims, scp->spheres, r)) {
        S(WF_LR) += S(WF_SR); S(WF_LG) += S(WF_SG); S(WF_LB) += S(WF_SB);
    }
}

// ---- scalar helpers (no vector types: PoCL's vectoriser rejects them); the scalar shade
// also calls rng.h's hash_uniform and surface.h's offset_lane, which have none ----
// sin and cos of 2 pi u as trig.h computes them, the quadrant by selects.
inline void wf_sincos_2pi(float u, float* s_out, float* c_out) {
    const float t = 4.0f * u;
    const float q = rint(t);
    const float g = 2.0f * (t - q);
    const float x = 0.785398163397448f * g;
    const float z = x * x;
    const float s = x * (1.0f + z * (-1.0f / 6.0f + z * (1.0f / 120.0f + z * (-1.0f / 5040.0f + z * (1.0f / 362880.0f)))));
    const float c = 1.0f + z * (-0.5f + z * (1.0f / 24.0f + z * (-1.0f / 720.0f + z * (1.0f / 40320.0f + z * (-1.0f / 3628800.0f)))));
    const int k = ((int)q) & 3;
    const int swap = k & 1;
    float ss = swap ? c : s, cc = swap ? s : c;
    ss = as_float(as_int(ss) ^ ((k & 2) << 30));
    cc = as_float(as_int(cc) ^ (((k + 1) & 2) << 30));
    *s_out = ss;
    *c_out = cc;
}

__kernel void wf_shade(__global const Primitive* prims, __global const Vertex* verts,
                       __global const Light* lights, __global const Material* materials,
                       uint num_lights, uint seed, uint sample, uint bounce, uint max_depth,
                       uint n, __global float* st, __global const uint* prim_hit,
                       __global uint* flags) {
    // Branch-free: every lane computes everything from safe indices, and the results are
    // selected by its masks, so the work-group loop is if-converted and vectorised.
    uint i = get_global_id(0);
    if (i >= n) return;
    const uint fl = flags[i];
    const uint ph_raw = prim_hit[i];
    const int alive = (fl & 1u) != 0u;
    const int hit = alive && ph_raw != 0xffffffffu;
    const uint ph = hit ? ph_raw : 0u;
    const float dx = S(WF_DX), dy = S(WF_DY), dz = S(WF_DZ);
    const float t = S(WF_T), b1 = S(WF_B1), b2 = S(WF_B2), b0 = 1.0f - b1 - b2;
    const uint pv0 = prims[ph].v0, pv1 = prims[ph].v1, pv2 = prims[ph].v2;
    const uint pflags = prims[ph].flags, pmat = prims[ph].material;
    const int plight = prims[ph].light;
    const float p0x = verts[pv0].p[0], p0y = verts[pv0].p[1], p0z = verts[pv0].p[2];
    const float p1x = verts[pv1].p[0], p1y = verts[pv1].p[1], p1z = verts[pv1].p[2];
    const float p2x = verts[pv2].p[0], p2y = verts[pv2].p[1], p2z = verts[pv2].p[2];
    const float e1x = p1x - p0x, e1y = p1y - p0y, e1z = p1z - p0z;
    const float e2x = p2x - p0x, e2y = p2y - p0y, e2z = p2z - p0z;
    const float px = p0x * b0 + p1x * b1 + p2x * b2;
    const float py = p0y * b0 + p1y * b1 + p2y * b2;
    const float pz = p0z * b0 + p1z * b1 + p2z * b2;
    float nx = e1y * e2z - e1z * e2y, ny = e1z * e2x - e1x * e2z, nz = e1x * e2y - e1y * e2x;
    const float il = 1.0f / sqrt(nx * nx + ny * ny + nz * nz);
    const float flip = (pflags & MLT_PRIM_FLIP_NORMAL) ? -il : il;
    nx *= flip; ny *= flip; nz *= flip;
    const float cos_o = -(dx * nx + dy * ny + dz * nz);
    const float tr = S(WF_TR), tg = S(WF_TG), tb = S(WF_TB);
    float lr = S(WF_LR), lg = S(WF_LG), lb = S(WF_LB);

    // Emission reached by BSDF sampling (or seen from the camera): balance heuristic.
    {
        const uint li = plight >= 0 ? (uint)plight : 0u;
        const float emits = (hit && plight >= 0 && (lights[li].twosided || cos_o > 0.0f)) ? 1.0f : 0.0f;
        const float bsdf_pdf = S(WF_PDF);
        const float light_pdf = lights[li].select_prob / lights[li].area * (t * t) / fabs(cos_o);
        const float w = bsdf_pdf > 0.0f ? bsdf_pdf / (bsdf_pdf + light_pdf) : 1.0f;
        const float k = emits * w;
        lr += k > 0.0f ? tr * lights[li].L[0] * k : 0.0f;
        lg += k > 0.0f ? tg * lights[li].L[1] * k : 0.0f;
        lb += k > 0.0f ? tb * lights[li].L[2] * k : 0.0f;
    }
    const int scatter = hit && bounce < max_depth;
    const float Rr = materials[pmat].reflectance[0], Rg = materials[pmat].reflectance[1],
                Rb = materials[pmat].reflectance[2];
    const float side = cos_o >= 0.0f ? 1.0f : -1.0f;
    const float snx = nx * side, sny = ny * side, snz = nz * side;
    const uint npix = n / WF_K;
    const ulong key = rng_key(MLT_RNG_PATH_TRACE, seed, WF_PIX(i, npix), sample + WF_SUB(i, npix));
    const uint base = MLT_DIMS_CAMERA + MLT_DIMS_PER_BOUNCE * bounce;

    // Next-event estimation.
    const float ul = hash_uniform(key, base + 3u);
    uint li = (uint)(ul * (float)num_lights);
    li = li < num_lights ? li : num_lights - 1u;
    const float u1 = hash_uniform(key, base + 4u), u2 = hash_uniform(key, base + 5u);
    const float lb1 = u1 < u2 ? 0.5f * u1 : u1 - 0.5f * u2;
    const float lb2 = u1 < u2 ? u2 - 0.5f * u1 : 0.5f * u2;
    const float qx = lights[li].pos_dir[0] + lights[li].edge1[0] * lb1 + lights[li].edge2[0] * lb2;
    const float qy = lights[li].pos_dir[1] + lights[li].edge1[1] * lb1 + lights[li].edge2[1] * lb2;
    const float qz = lights[li].pos_dir[2] + lights[li].edge1[2] * lb1 + lights[li].edge2[2] * lb2;
    float wx = qx - px, wy = qy - py, wz = qz - pz;
    const float dist2 = wx * wx + wy * wy + wz * wz;
    const float dist = sqrt(dist2);
    const float idist = 1.0f / dist;
    wx *= idist; wy *= idist; wz *= idist;
    const float lnx = lights[li].axis[0], lny = lights[li].axis[1], lnz = lights[li].axis[2];
    const float cos_l = -(wx * lnx + wy * lny + wz * lnz);
    const float cos_i = wx * snx + wy * sny + wz * snz;
    const float emits_l = (lights[li].twosided || cos_l > 0.0f) ? 1.0f : 0.0f;
    const float light_pdf = lights[li].select_prob / lights[li].area * dist2 / fabs(cos_l);
    const float bsdf_pdf_l = fmax(cos_i, 0.0f) * MLT_INV_PI;
    const int nee_ok = scatter && cos_i > 0.0f && dist > 0.0f && fabs(cos_l) > 0.0f && emits_l > 0.0f;
    const float g = nee_ok ? cos_i * MLT_INV_PI / (light_pdf + bsdf_pdf_l) : 0.0f;
    const float sgo_l = (nx * wx + ny * wy + nz * wz) < 0.0f ? -1.0f : 1.0f;
    const float sox = offset_lane(px, nx * sgo_l), soy = offset_lane(py, ny * sgo_l),
                soz = offset_lane(pz, nz * sgo_l);
    const float sgl = (lnx * wx + lny * wy + lnz * wz) > 0.0f ? -1.0f : 1.0f;
    const float tx = offset_lane(qx, lnx * sgl), ty = offset_lane(qy, lny * sgl),
                tz = offset_lane(qz, lnz * sgl);
    const float sx = tx - sox, sy = ty - soy, sz = tz - soz;
    const float sd = sqrt(sx * sx + sy * sy + sz * sz);
    const float isd = 1.0f / sd;
    const float Lr = lights[li].L[0], Lg = lights[li].L[1], Lb = lights[li].L[2];

    // BSDF sampling: a cosine direction about the side's normal; the weight f cos / pdf = R.
    const float v1 = hash_uniform(key, base + 1u), v2 = hash_uniform(key, base + 2u);
    const float r = sqrt(v1);
    float sn, cs;
    wf_sincos_2pi(v2, &sn, &cs);
    const float lx = r * cs, ly = r * sn, lz = sqrt(fmax(0.0f, 1.0f - v1));
    const float sign = snz >= 0.0f ? 1.0f : -1.0f;
    const float a = -1.0f / (sign + snz);
    const float b = snx * sny * a;
    const float fsx = 1.0f + sign * snx * snx * a, fsy = sign * b, fsz = -sign * snx;
    const float ftx = b, fty = sign + sny * sny * a, ftz = -sny;
    float ux = fsx * lx + ftx * ly + snx * lz;
    float uy = fsy * lx + fty * ly + sny * lz;
    float uz = fsz * lx + ftz * ly + snz * lz;
    const float iu = 1.0f / sqrt(ux * ux + uy * uy + uz * uz);
    ux *= iu; uy *= iu; uz *= iu;
    const float sgo = (nx * ux + ny * uy + nz * uz) < 0.0f ? -1.0f : 1.0f;
    const int cont = scatter && lz > 0.0f;

    // Every store unconditional, each field its old value where the lane does not change it.
    S(WF_SR) = tr * Rr * Lr * g;
    S(WF_SG) = tg * Rg * Lg * g;
    S(WF_SB) = tb * Rb * Lb * g;
    S(WF_SOX) = sox; S(WF_SOY) = soy; S(WF_SOZ) = soz;
    S(WF_SDX) = sx * isd; S(WF_SDY) = sy * isd; S(WF_SDZ) = sz * isd;
    S(WF_STMAX) = sd;
    S(WF_OX) = offset_lane(px, nx * sgo);
    S(WF_OY) = offset_lane(py, ny * sgo);
    S(WF_OZ) = offset_lane(pz, nz * sgo);
    S(WF_DX) = ux; S(WF_DY) = uy; S(WF_DZ) = uz;
    S(WF_PDF) = lz * MLT_INV_PI;
    S(WF_TR) = tr * Rr; S(WF_TG) = tg * Rg; S(WF_TB) = tb * Rb;
    S(WF_LR) = alive ? lr : S(WF_LR);
    S(WF_LG) = alive ? lg : S(WF_LG);
    S(WF_LB) = alive ? lb : S(WF_LB);
    flags[i] = (cont ? 1u : 0u) | (g > 0.0f ? 2u : 0u);
}

MLT_FN void wf_accumulate_one(uint n, __global const float* st, __global float* image, uint i) {
    image[3 * i + 0] += S(WF_LR);
    image[3 * i + 1] += S(WF_LG);
    image[3 * i + 2] += S(WF_LB);
}

// ---- the shade stage eight paths per work-item, in float8 lanes (explicit SIMD across rays):
// the hashing, trig, offsets and rough conductor are the product's lane-wide forms (rng.h,
// trig.h, surface.h, bsdf_lanes.h, which kernels/shared/integrator/path_lanes.h uses) ----
#define WF_G8(E, v) ((float8)(E(v.s0), E(v.s1), E(v.s2), E(v.s3), E(v.s4), E(v.s5), E(v.s6), E(v.s7)))
#define WF_G8U(E, v) ((uint8)(E(v.s0), E(v.s1), E(v.s2), E(v.s3), E(v.s4), E(v.s5), E(v.s6), E(v.s7)))
#define WF_G8I(E, v) ((int8)(E(v.s0), E(v.s1), E(v.s2), E(v.s3), E(v.s4), E(v.s5), E(v.s6), E(v.s7)))
#define L8(f) vload8(0, st + (size_t)(f) * n + i0)
#define W8(f, x) vstore8((x), 0, st + (size_t)(f) * n + i0)

MLT_FN void wf_shade8_at(__global const Primitive* prims, __global const Vertex* verts,
                         __global const Light* lights, __global const Material* materials,
                         uint num_lights, uint seed, uint sample, uint bounce, uint max_depth,
                         uint n, __global float* st, __global const uint* prim_hit,
                         __global uint* flags, uint i0) {
    const uint8 fl = vload8(0, flags + i0);
    const uint8 ph_raw = vload8(0, prim_hit + i0);
    const int8 alive = convert_int8((fl & 1u) != 0u);
    const int8 hit = alive & convert_int8(ph_raw != 0xffffffffu);
    const uint8 ph = select(ph_raw, (uint8)(0u), convert_uint8(hit == 0));
    const float8 dx = L8(WF_DX), dy = L8(WF_DY), dz = L8(WF_DZ);
    const float8 t = L8(WF_T), b1 = L8(WF_B1), b2 = L8(WF_B2), b0 = 1.0f - b1 - b2;
#define PV(k, v, c) verts[prims[k].v].p[c]
#define P0X(k) PV(k, v0, 0)
#define P0Y(k) PV(k, v0, 1)
#define P0Z(k) PV(k, v0, 2)
#define P1X(k) PV(k, v1, 0)
#define P1Y(k) PV(k, v1, 1)
#define P1Z(k) PV(k, v1, 2)
#define P2X(k) PV(k, v2, 0)
#define P2Y(k) PV(k, v2, 1)
#define P2Z(k) PV(k, v2, 2)
#define PFLIP(k) ((prims[k].flags & MLT_PRIM_FLIP_NORMAL) ? -1.0f : 1.0f)
#define PLIGHT(k) prims[k].light
#define PMAT(k) prims[k].material
    const float8 p0x = WF_G8(P0X, ph), p0y = WF_G8(P0Y, ph), p0z = WF_G8(P0Z, ph);
    const float8 p1x = WF_G8(P1X, ph), p1y = WF_G8(P1Y, ph), p1z = WF_G8(P1Z, ph);
    const float8 p2x = WF_G8(P2X, ph), p2y = WF_G8(P2Y, ph), p2z = WF_G8(P2Z, ph);
    const float8 e1x = p1x - p0x, e1y = p1y - p0y, e1z = p1z - p0z;
    const float8 e2x = p2x - p0x, e2y = p2y - p0y, e2z = p2z - p0z;
    const float8 px = p0x * b0 + p1x * b1 + p2x * b2;
    const float8 py = p0y * b0 + p1y * b1 + p2y * b2;
    const float8 pz = p0z * b0 + p1z * b1 + p2z * b2;
    float8 nx = e1y * e2z - e1z * e2y, ny = e1z * e2x - e1x * e2z, nz = e1x * e2y - e1y * e2x;
    const float8 il = WF_G8(PFLIP, ph) / sqrt(nx * nx + ny * ny + nz * nz);
    nx *= il; ny *= il; nz *= il;
    const float8 cos_o = -(dx * nx + dy * ny + dz * nz);
    const float8 tr = L8(WF_TR), tg = L8(WF_TG), tb = L8(WF_TB);
    float8 lr = L8(WF_LR), lg = L8(WF_LG), lb = L8(WF_LB);

    const int8 plight = WF_G8I(PLIGHT, ph);
    const uint8 lidx = convert_uint8(select(plight, (int8)(0), plight < 0));
#define LTWO(k) (lights[k].twosided ? 1.0f : 0.0f)
#define LSEL(k) (lights[k].select_prob / lights[k].area)
#define LR(k) lights[k].L[0]
#define LG(k) lights[k].L[1]
#define LB(k) lights[k].L[2]
    {
        const int8 emits = hit & (plight >= 0) & ((WF_G8(LTWO, lidx) > 0.0f) | (cos_o > 0.0f));
        const float8 bsdf_pdf = L8(WF_PDF);
        const float8 light_pdf = WF_G8(LSEL, lidx) * (t * t) / fabs(cos_o);
        const float8 w = select((float8)(1.0f), bsdf_pdf / (bsdf_pdf + light_pdf), bsdf_pdf > 0.0f);
        const float8 k = select((float8)(0.0f), w, emits);
        lr += select((float8)(0.0f), tr * WF_G8(LR, lidx) * k, k > 0.0f);
        lg += select((float8)(0.0f), tg * WF_G8(LG, lidx) * k, k > 0.0f);
        lb += select((float8)(0.0f), tb * WF_G8(LB, lidx) * k, k > 0.0f);
    }
    const int8 scatter = hit & (int8)(bounce < max_depth ? -1 : 0);
    const uint8 pmat = WF_G8U(PMAT, ph);
#define MR(k) materials[k].reflectance[0]
#define MG(k) materials[k].reflectance[1]
#define MB(k) materials[k].reflectance[2]
    const float8 Rr = WF_G8(MR, pmat), Rg = WF_G8(MG, pmat), Rb = WF_G8(MB, pmat);
    // Rough conductor lanes (isotropic, untextured: bench/wavefront.cpp checks), the rest diffuse.
#define MTYPE(k) materials[k].type
#define MAX_(k) materials[k].alpha_x
#define MER(k) materials[k].cond_eta[0]
#define MEG(k) materials[k].cond_eta[1]
#define MEB(k) materials[k].cond_eta[2]
#define MKR(k) materials[k].cond_k[0]
#define MKG(k) materials[k].cond_k[1]
#define MKB(k) materials[k].cond_k[2]
    // The conductor's code is compiled in only for scenes that have one (WF_CONDUCTOR, from the
    // host): with it, a scene of diffuse lanes alone ran 0.83x as fast (bench/results).
#if WF_CONDUCTOR
    const int8 is_cond = convert_int8(WF_G8U(MTYPE, pmat) == (uint8)(MLT_MAT_CONDUCTOR));
    const int any_cond = any(is_cond);
#else
    const int8 is_cond = (int8)(0);
    const int any_cond = 0;
#endif
    const float8 side = select((float8)(-1.0f), (float8)(1.0f), cos_o >= 0.0f);
    const float8 snx = nx * side, sny = ny * side, snz = nz * side;
    // The shading frame about the normal on wo's side (vecmath.h's frame_from_normal).
    const float8 sign = select((float8)(-1.0f), (float8)(1.0f), snz >= 0.0f);
    const float8 a = -1.0f / (sign + snz);
    const float8 b = snx * sny * a;
    const float8 fsx = 1.0f + sign * snx * snx * a, fsy = sign * b, fsz = -sign * snx;
    const float8 ftx = b, fty = sign + sny * sny * a, ftz = -sny;
    const float8 wox = -(dx * fsx + dy * fsy + dz * fsz), woy = -(dx * ftx + dy * fty + dz * ftz);
    const float8 woz = -(dx * snx + dy * sny + dz * snz);
    const uint npix = n / WF_K;
    const uint8 iv = (uint8)(i0) + (uint8)(0u, 1u, 2u, 3u, 4u, 5u, 6u, 7u);
    const ulong8 key = rng_key8(MLT_RNG_PATH_TRACE, seed, WF_PIX(iv, npix), (uint8)(sample) + WF_SUB(iv, npix));
    const uint base = MLT_DIMS_CAMERA + MLT_DIMS_PER_BOUNCE * bounce;

    const float8 ul = hash_uniform8(key, base + 3u);
    uint8 li = convert_uint8(ul * (float)num_lights);
    li = min(li, (uint8)(num_lights - 1u));
    const float8 u1 = hash_uniform8(key, base + 4u), u2 = hash_uniform8(key, base + 5u);
    const int8 lo = u1 < u2;
    const float8 lb1 = select(u1 - 0.5f * u2, 0.5f * u1, lo);
    const float8 lb2 = select(0.5f * u2, u2 - 0.5f * u1, lo);
#define LP(k, f, c) lights[k].f[c]
#define LPX(k) LP(k, pos_dir, 0)
#define LPY(k) LP(k, pos_dir, 1)
#define LPZ(k) LP(k, pos_dir, 2)
#define LE1X(k) LP(k, edge1, 0)
#define LE1Y(k) LP(k, edge1, 1)
#define LE1Z(k) LP(k, edge1, 2)
#define LE2X(k) LP(k, edge2, 0)
#define LE2Y(k) LP(k, edge2, 1)
#define LE2Z(k) LP(k, edge2, 2)
#define LNX(k) LP(k, axis, 0)
#define LNY(k) LP(k, axis, 1)
#define LNZ(k) LP(k, axis, 2)
    const float8 qx = WF_G8(LPX, li) + WF_G8(LE1X, li) * lb1 + WF_G8(LE2X, li) * lb2;
    const float8 qy = WF_G8(LPY, li) + WF_G8(LE1Y, li) * lb1 + WF_G8(LE2Y, li) * lb2;
    const float8 qz = WF_G8(LPZ, li) + WF_G8(LE1Z, li) * lb1 + WF_G8(LE2Z, li) * lb2;
    float8 wx = qx - px, wy = qy - py, wz = qz - pz;
    const float8 dist2 = wx * wx + wy * wy + wz * wz;
    const float8 dist = sqrt(dist2);
    const float8 idist = 1.0f / dist;
    wx *= idist; wy *= idist; wz *= idist;
    const float8 lnx = WF_G8(LNX, li), lny = WF_G8(LNY, li), lnz = WF_G8(LNZ, li);
    const float8 cos_l = -(wx * lnx + wy * lny + wz * lnz);
    const float8 cos_i = wx * snx + wy * sny + wz * snz;
    const int8 emits_l = (WF_G8(LTWO, li) > 0.0f) | (cos_l > 0.0f);
    const float8 light_pdf = WF_G8(LSEL, li) * dist2 / fabs(cos_l);
    float8 nfr = Rr * MLT_INV_PI, nfg = Rg * MLT_INV_PI, nfb = Rb * MLT_INV_PI;
    float8 bsdf_pdf_l = fmax(cos_i, 0.0f) * MLT_INV_PI;
    // Isotropic rough conductors only (bench/wavefront.cpp checks): alpha_x is the alpha.
    ConductorLanes cond;
    if (any_cond) {
        const uint8 cm = select((uint8)(0u), pmat, convert_uint8(is_cond));
        cond.alpha = select((float8)(1.0f), WF_G8(MAX_, cm), is_cond);
        cond.er = WF_G8(MER, cm), cond.eg = WF_G8(MEG, cm), cond.eb = WF_G8(MEB, cm);
        cond.kr = WF_G8(MKR, cm), cond.kg = WF_G8(MKG, cm), cond.kb = WF_G8(MKB, cm);
        const float8 wix = wx * fsx + wy * fsy + wz * fsz, wiy = wx * ftx + wy * fty + wz * ftz;
        float8 cfr, cfg, cfb, cpdf;
        conductor_eval8(&cond, wox, woy, woz, wix, wiy, cos_i, &cfr, &cfg, &cfb, &cpdf);
        nfr = select(nfr, cfr, is_cond);
        nfg = select(nfg, cfg, is_cond);
        nfb = select(nfb, cfb, is_cond);
        bsdf_pdf_l = select(bsdf_pdf_l, cpdf, is_cond);
    }
    const int8 nee_ok = scatter & (cos_i > 0.0f) & (dist > 0.0f) & (fabs(cos_l) > 0.0f) & emits_l;
    const float8 g = select((float8)(0.0f), cos_i / (light_pdf + bsdf_pdf_l), nee_ok);
    const float8 sgo_l = select((float8)(1.0f), (float8)(-1.0f), (nx * wx + ny * wy + nz * wz) < 0.0f);
    const float8 sox = offset_lane8(px, nx * sgo_l), soy = offset_lane8(py, ny * sgo_l), soz = offset_lane8(pz, nz * sgo_l);
    const float8 sgl = select((float8)(1.0f), (float8)(-1.0f), (lnx * wx + lny * wy + lnz * wz) > 0.0f);
    const float8 tx = offset_lane8(qx, lnx * sgl), ty = offset_lane8(qy, lny * sgl), tz = offset_lane8(qz, lnz * sgl);
    const float8 sx = tx - sox, sy = ty - soy, sz = tz - soz;
    const float8 sd = sqrt(sx * sx + sy * sy + sz * sz);
    const float8 isd = 1.0f / sd;

    const float8 v1 = hash_uniform8(key, base + 1u), v2 = hash_uniform8(key, base + 2u);
    const float8 r = sqrt(v1);
    float8 sn, cs;
    sincos_2pi8(v2, &sn, &cs);
    float8 lx = r * cs, ly = r * sn, lz = sqrt(fmax(0.0f, 1.0f - v1));
    float8 wr = Rr, wg = Rg, wb = Rb, spdf = lz * MLT_INV_PI; // diffuse: f cos / pdf = R
    if (any_cond) {
        float8 cx, cy, cz, cfr, cfg, cfb, cpdf;
        conductor_sample8(&cond, wox, woy, woz, v1, v2, &cx, &cy, &cz);
        conductor_eval8(&cond, wox, woy, woz, cx, cy, cz, &cfr, &cfg, &cfb, &cpdf);
        const int8 cok = (cz > 0.0f) & (cpdf > 0.0f);
        const float8 cw = select((float8)(0.0f), cz / cpdf, cok);
        lx = select(lx, cx, is_cond);
        ly = select(ly, cy, is_cond);
        lz = select(lz, select((float8)(0.0f), cz, cok), is_cond);
        wr = select(wr, cfr * cw, is_cond);
        wg = select(wg, cfg * cw, is_cond);
        wb = select(wb, cfb * cw, is_cond);
        spdf = select(spdf, cpdf, is_cond);
    }
    float8 ux = fsx * lx + ftx * ly + snx * lz;
    float8 uy = fsy * lx + fty * ly + sny * lz;
    float8 uz = fsz * lx + ftz * ly + snz * lz;
    const float8 iu = 1.0f / sqrt(ux * ux + uy * uy + uz * uz);
    ux *= iu; uy *= iu; uz *= iu;
    const float8 sgo = select((float8)(1.0f), (float8)(-1.0f), (nx * ux + ny * uy + nz * uz) < 0.0f);
    const int8 cont = scatter & (lz > 0.0f);

    W8(WF_SR, tr * nfr * WF_G8(LR, li) * g);
    W8(WF_SG, tg * nfg * WF_G8(LG, li) * g);
    W8(WF_SB, tb * nfb * WF_G8(LB, li) * g);
    W8(WF_SOX, sox); W8(WF_SOY, soy); W8(WF_SOZ, soz);
    W8(WF_SDX, sx * isd); W8(WF_SDY, sy * isd); W8(WF_SDZ, sz * isd);
    W8(WF_STMAX, sd);
    W8(WF_OX, offset_lane8(px, nx * sgo));
    W8(WF_OY, offset_lane8(py, ny * sgo));
    W8(WF_OZ, offset_lane8(pz, nz * sgo));
    W8(WF_DX, ux); W8(WF_DY, uy); W8(WF_DZ, uz);
    W8(WF_PDF, spdf);
    W8(WF_TR, tr * wr); W8(WF_TG, tg * wg); W8(WF_TB, tb * wb);
    W8(WF_LR, select(L8(WF_LR), lr, alive));
    W8(WF_LG, select(L8(WF_LG), lg, alive));
    W8(WF_LB, select(L8(WF_LB), lb, alive));
    const uint8 out = select((uint8)(0u), (uint8)(1u), convert_uint8(cont)) |
                      select((uint8)(0u), (uint8)(2u), convert_uint8(g > 0.0f));
    vstore8(out, 0, flags + i0);
}

// ---- the kernels: each stage over all paths, and all stages for 8 paths in one work-item ----
__kernel void wf_generate(MLT_SCENE_KERNEL_ARGS, uint seed, uint sample, uint n,
                          __global float* st, __global uint* prim_hit, __global uint* flags) {
    uint i = get_global_id(0);
    SceneView sc = MLT_SCENE_VIEW();
    if (i < n) wf_generate_one(&sc, seed, sample, n, st, prim_hit, flags, i);
}

__kernel void wf_extend(MLT_SCENE_KERNEL_ARGS, uint n, __global float* st,
                        __global uint* prim_hit, __global const uint* flags,
                        __global uint* rays) {
    uint i = get_global_id(0);
    SceneView sc = MLT_SCENE_VIEW();
    if (i < n) wf_extend_one(&sc, n, st, prim_hit, flags, rays, i);
}

__kernel void wf_shadow(MLT_SCENE_KERNEL_ARGS, uint n, __global float* st,
                        __global uint* flags, __global uint* rays) {
    uint i = get_global_id(0);
    SceneView sc = MLT_SCENE_VIEW();
    if (i < n) wf_shadow_one(&sc, n, st, flags, rays, i);
}

__kernel void wf_accumulate(uint n, __global const float* st, __global float* image) {
    uint i = get_global_id(0);
    if (i < n) wf_accumulate_one(n, st, image, i);
}

__kernel void wf_shade8(__global const Primitive* prims, __global const Vertex* verts,
                        __global const Light* lights, __global const Material* materials,
                        uint num_lights, uint seed, uint sample, uint bounce, uint max_depth,
                        uint n, __global float* st, __global const uint* prim_hit,
                        __global uint* flags) {
    const uint i0 = 8u * get_global_id(0);
    if (i0 < n) // n is a multiple of 8
        wf_shade8_at(prims, verts, lights, materials, num_lights, seed, sample, bounce,
                     max_depth, n, st, prim_hit, flags, i0);
}

// Eight whole paths per work-item, no wavefront: each ray traced lane by lane, each vertex
// shaded in float8 lanes, the state in the same arrays (hot in cache: 26 x 8 floats).
__kernel void wf_paths8(MLT_SCENE_KERNEL_ARGS, uint seed, uint sample, uint n,
                        __global float* st, __global uint* prim_hit, __global uint* flags,
                        __global uint* rays, __global float* image) {
    const uint i0 = 8u * get_global_id(0);
    if (i0 >= n) return;
    SceneView sc = MLT_SCENE_VIEW();
    for (uint k = 0; k < 8u; ++k)
        wf_generate_one(&sc, seed, sample, n, st, prim_hit, flags, i0 + k);
    for (uint b = 0; b <= info.max_depth; ++b) {
        for (uint k = 0; k < 8u; ++k)
            wf_extend_one(&sc, n, st, prim_hit, flags, rays, i0 + k);
        wf_shade8_at(sc.prims, sc.verts, sc.lights, sc.materials_s, info.num_lights, seed,
                     sample, b, info.max_depth, n, st, prim_hit, flags, i0);
        for (uint k = 0; k < 8u; ++k)
            wf_shadow_one(&sc, n, st, flags, rays, i0 + k);
    }
    for (uint k = 0; k < 8u; ++k)
        wf_accumulate_one(n, st, image, i0 + k);
}
