// nlmeans.cl: the NL-means filter of the blend's covariance images (ALGORITHM.md §5, "NL-means").
// One work-item per pixel; no barriers, no local memory; the loops run in a fixed order, so the
// result is a pure function of the inputs and the device. Run by host/rerender/nlmeans.cpp.
//
//   nlm_filter  out_p = Σ_q w(p,q) in_q / Σ_q w(p,q) for every entry of an N-entry image, with
//               weights w(p,q) from a guide image u (rgb) and its per-pixel variance V (rgb).
//
// The weights use Rousselle et al.'s variance-cancelling distance (Rousselle, Knaus and Zwicker,
// "Adaptive Rendering with Non-Local Means Filtering", SIGGRAPH Asia 2012): per channel c,
//   d²_c(p,q) = [(u_p − u_q)² − (V_p + min(V_p, V_q))] / (1e-10 + k² (V_p + V_q)).
// E[(u_p − u_q)²] = (ū_p − ū_q)² + V_p + V_q for independent noise, so subtracting V_p + V_q
// cancels the noise; min(V_p, V_q) in place of V_q keeps the penalty where q is noisier than p.
// d² is the mean of d²_c over the 3 channels and the (2P+1)² patch offsets o (pairs p+o, q+o,
// each clamped to the image), and w = exp(−max(0, d²)). Window pixels q outside the image are
// skipped. w(p,p) = 1 always and a NaN d² (a NaN in the guide) gives w = 0, so the denominator
// is at least 1. The same non-negative weights multiply
// every entry, so an image of PSD matrices (6 unique entries of a 3x3 Σ) filters to convex
// combinations of them: PSD again.
#include "kernels/shared/core/types.h"

MLT_FN int nlm_clamp_index(int x, int n) {
    return x < 0 ? 0 : (x >= n ? n - 1 : x);
}

// d²_c of one channel of one pixel pair (see above).
MLT_FN float nlm_channel_distance(float up, float uq, float vp, float vq, float k2) {
    float du = up - uq;
    return (du * du - (vp + fmin(vp, vq))) / (1e-10f + k2 * (vp + vq));
}

// d²(p,q) averaged over the patch and the channels, before the max(0, .).
MLT_FN float nlm_patch_distance(const NlmParams* p, __global const float* guide,
                                __global const float* guide_var, int px, int py, int qx, int qy) {
    int W = (int)p->width, H = (int)p->height, P = p->patch_radius;
    float k2 = p->k * p->k;
    float sum = 0.0f;
    for (int oy = -P; oy <= P; ++oy) {
        int ay = nlm_clamp_index(py + oy, H), by = nlm_clamp_index(qy + oy, H);
        for (int ox = -P; ox <= P; ++ox) {
            int ax = nlm_clamp_index(px + ox, W), bx = nlm_clamp_index(qx + ox, W);
            int a = 3 * (ay * W + ax), b = 3 * (by * W + bx);
            for (int c = 0; c < 3; ++c)
                sum += nlm_channel_distance(guide[a + c], guide[b + c], guide_var[a + c],
                                            guide_var[b + c], k2);
        }
    }
    int side = 2 * P + 1;
    return sum / (float)(3 * side * side);
}

__kernel void nlm_filter(NlmParams p, __global const float* guide, __global const float* guide_var,
                         __global const float* in, __global float* out) {
    uint id = get_global_id(0);
    if (id >= p.width * p.height) return;
    int W = (int)p.width, H = (int)p.height, R = p.window_radius;
    int px = (int)(id % p.width), py = (int)(id / p.width);
    uint n = min(p.entries, MLT_NLM_MAX_ENTRIES);
    float acc[MLT_NLM_MAX_ENTRIES];
    for (uint e = 0; e < MLT_NLM_MAX_ENTRIES; ++e)
        acc[e] = 0.0f;
    float wsum = 0.0f;
    for (int qy = max(py - R, 0); qy <= min(py + R, H - 1); ++qy) {
        for (int qx = max(px - R, 0); qx <= min(px + R, W - 1); ++qx) {
            float d2 = nlm_patch_distance(&p, guide, guide_var, px, py, qx, qy);
            float w = (qx == px && qy == py) ? 1.0f : (isnan(d2) ? 0.0f : exp(-fmax(0.0f, d2)));
            wsum += w;
            __global const float* src = in + (size_t)(qy * W + qx) * n;
            for (uint e = 0; e < n; ++e)
                acc[e] += w * src[e];
        }
    }
    __global float* dst = out + (size_t)id * n;
    for (uint e = 0; e < n; ++e)
        dst[e] = acc[e] / wsum;
}
