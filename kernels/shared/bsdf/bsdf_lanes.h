// bsdf_lanes.h: the BSDFs that kernels/shared/integrator/path_lanes.h evaluates in eight lanes at
// once (issue 12): an untextured diffuse surface and an isotropic rough conductor (GGX, alpha at
// least MLT_SMOOTH_ALPHA, untextured). The arithmetic is the scalar code's, written in float8 with
// selects instead of branches:
// - the diffuse lobe is bsdf_diffuse.h's: f = R / pi, cosine-weighted sampling, so f cos / pdf = R;
// - the conductor is bsdf_conductor.h's conductor_lobe_eval / _sample: the GGX D and Smith G of
//   microfacet.h, visible-normal sampling (Heitz 2018), fresnel.h's fr_complex per channel.
// Directions are in the shading frame (z the normal on wo's side). Lanes where a value is
// undefined (wo and wi on opposite sides, a degenerate half vector) get f = 0 and pdf = 0, as the
// scalar code returns.
#ifndef MLTEDIT_BSDF_LANES_H
#define MLTEDIT_BSDF_LANES_H

#include "kernels/shared/core/compat.h"
#include "kernels/shared/core/trig.h"

#ifdef __OPENCL_C_VERSION__

// fresnel.h's fr_complex for one channel in eight lanes: eta + i k, cos_i clamped to [0, 1].
MLT_FN float8 fr_complex8(float8 cos_i, float8 eta, float8 k) {
    const float tiny = 1.17549435e-38f;
    const float8 c = clamp(cos_i, 0.0f, 1.0f);
    const float8 c2 = c * c, s2 = 1.0f - c2;
    const float8 eta2 = eta * eta;
    const float8 four_e2k2 = 4.0f * eta2 * (k * k);
    const float8 t0 = eta2 - k * k - s2;
    const float8 a2b2 = sqrt(t0 * t0 + four_e2k2);
    const float8 p = a2b2 + fabs(t0);
    const float8 a = sqrt(0.5f * (2.0f * fmax(t0, 0.0f) + four_e2k2 / fmax(p, tiny)));
    const float8 t1 = a2b2 + c2;
    const float8 t2 = (2.0f * c) * a;
    const float8 rs = (t1 - t2) / fmax(t1 + t2, tiny);
    const float8 t3 = c2 * a2b2 + s2 * s2;
    const float8 t4 = s2 * t2;
    const float8 rp = rs * (1.0f - 2.0f * t4 / fmax(t3 + t4, tiny));
    return 0.5f * (rs + rp);
}

// A rough conductor's parameters in eight lanes.
typedef struct {
    float8 alpha;      // GGX alpha (isotropic)
    float8 er, eg, eb; // eta per channel
    float8 kr, kg, kb; // k per channel
} ConductorLanes;

// |(alpha x, alpha y, z)|: the Smith Lambda's root, isotropic.
MLT_FN float8 ggx_root8(float8 alpha, float8 x, float8 y, float8 z) {
    const float8 sx = alpha * x, sy = alpha * y;
    return sqrt(sx * sx + sy * sy + z * z);
}

// f (rgb) and the pdf of sampling wi from wo, the conductor in every lane.
MLT_FN void conductor_eval8(const ConductorLanes* c, float8 ox, float8 oy, float8 oz, float8 ix,
                            float8 iy, float8 iz, float8* fr, float8* fg, float8* fb, float8* pdf) {
    const float8 hx = ox + ix, hy = oy + iy, hz = oz + iz;
    const float8 h2 = hx * hx + hy * hy + hz * hz;
    float8 ilen = 1.0f / sqrt(h2);
    ilen = select(ilen, -ilen, hz < 0.0f); // the microfacet normal on the +z side
    const float8 mx = hx * ilen, my = hy * ilen, mz = hz * ilen;
    const float8 cos_om = fabs(ox * mx + oy * my + oz * mz);
    const float8 zo = fabs(oz), zi = fabs(iz);
    const float8 dx = mx / c->alpha, dy = my / c->alpha;
    const float8 ds = dx * dx + dy * dy + mz * mz;
    const float8 D = 1.0f / (MLT_PI * c->alpha * c->alpha * ds * ds);
    const float8 ro = ggx_root8(c->alpha, ox, oy, oz), ri = ggx_root8(c->alpha, ix, iy, iz);
    const float8 gden = zi * ro + zo * ri;
    const float8 G = select((float8)(0.0f), 2.0f * zo * zi / gden, gden > 0.0f);
    const int8 ok = (oz * iz > 0.0f) & (h2 > 0.0f) & (cos_om > 0.0f);
    const float8 scale = D * G / (4.0f * zo * zi);
    *fr = select((float8)(0.0f), fr_complex8(cos_om, c->er, c->kr) * scale, ok);
    *fg = select((float8)(0.0f), fr_complex8(cos_om, c->eg, c->kg) * scale, ok);
    *fb = select((float8)(0.0f), fr_complex8(cos_om, c->eb, c->kb) * scale, ok);
    const float8 vden = zo + ro;
    const float8 vis = select((float8)(0.0f), 2.0f / vden * D * cos_om, vden > 0.0f);
    *pdf = select((float8)(0.0f), vis / (4.0f * cos_om), ok);
}

// A visible normal for (u1, u2) (microfacet.h's ggx_sample_wm), then wo reflected about it.
MLT_FN void conductor_sample8(const ConductorLanes* c, float8 ox, float8 oy, float8 oz, float8 u1,
                              float8 u2, float8* ix, float8* iy, float8* iz) {
    float8 whx = c->alpha * ox, why = c->alpha * oy, whz = oz;
    const float8 iwl = 1.0f / sqrt(whx * whx + why * why + whz * whz);
    whx *= iwl;
    why *= iwl;
    whz *= iwl;
    const int8 neg = whz < 0.0f;
    whx = select(whx, -whx, neg);
    why = select(why, -why, neg);
    whz = select(whz, -whz, neg);
    const int8 up = whz < 0.99999f;
    const float8 cl = 1.0f / sqrt(why * why + whx * whx);
    const float8 t1x = select((float8)(1.0f), -why * cl, up);
    const float8 t1y = select((float8)(0.0f), whx * cl, up);
    // t2 = wh x t1, with t1.z = 0.
    const float8 t2x = -whz * t1y, t2y = whz * t1x, t2z = whx * t1y - why * t1x;
    const float8 r = sqrt(u1);
    float8 sn, cs;
    sincos_2pi8(u2, &sn, &cs);
    const float8 px = r * cs, py0 = r * sn;
    const float8 h = sqrt(fmax(0.0f, 1.0f - px * px));
    const float8 s = 0.5f * (1.0f + whz);
    const float8 py = (1.0f - s) * h + s * py0;
    const float8 pz = sqrt(fmax(0.0f, 1.0f - px * px - py * py));
    const float8 nhx = t1x * px + t2x * py + whx * pz;
    const float8 nhy = t1y * px + t2y * py + why * pz;
    const float8 nhz = t2z * py + whz * pz;
    float8 mx = c->alpha * nhx, my = c->alpha * nhy, mz = fmax(1e-6f, nhz);
    const float8 iml = 1.0f / sqrt(mx * mx + my * my + mz * mz);
    mx *= iml;
    my *= iml;
    mz *= iml;
    const float8 d2 = 2.0f * (ox * mx + oy * my + oz * mz);
    *ix = -ox + d2 * mx;
    *iy = -oy + d2 * my;
    *iz = -oz + d2 * mz;
}

#endif // __OPENCL_C_VERSION__

#endif // MLTEDIT_BSDF_LANES_H
