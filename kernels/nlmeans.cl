// nlmeans.cl: the NL-means filter of the blend's covariance images (ALGORITHM.md §5, "NL-means").
// One work-item per MLT_NLM_RUN pixels of a row; no barriers, no local memory; the loops run in
// a fixed order, so the result is a pure function of the inputs and the device. Run by host/rerender/nlmeans.cpp.
//
//   nlm_filter  out_p = (in_p + Σ_{q≠p} w(p,q) lent_q) / Σ_q w(p,q) for every entry of an
//               N-entry image, with weights w(p,q) from a guide image u (rgb) and its per-pixel
//               variance V (rgb). lent_q is what q lends its neighbours: in_q, scaled down where
//               it is an outlier of its neighbourhood (host/rerender/nlmeans.h,
//               nlm_lent_entries); a pixel's own entries count in full.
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
// combinations of them and of their non-negative multiples: PSD again.
#include "kernels/shared/core/types.h"

MLT_FN int nlm_clamp_index(int x, int n) {
    return x < 0 ? 0 : (x >= n ? n - 1 : x);
}

// d²_c of the R, G and B channels of one pixel pair (see above), lane for lane.
MLT_FN float3 nlm_channel_distance3(float3 up, float3 uq, float3 vp, float3 vq, float k2) {
    float3 du = up - uq;
    return (du * du - (vp + fmin(vp, vq))) / (1e-10f + k2 * (vp + vq));
}

// The patch distance of pixel p = (px, py) and neighbour q = p + (dx, dy) sums d²_c over the
// patch pairs (clamp(p + o), clamp(q + o)). Each pair depends on p only through px + ox and py,
// so the pixels of a row share them: for the column x = px + ox the sum over oy and c,
//   col(x) = Σ_oy Σ_c d²_c((clamp(x), clamp(py + oy)), (clamp(x + dx), clamp(py + dy + oy))),
// serves every pixel whose patch holds column x, and a pixel's distance is the sum of its
// 2P + 1 columns. A work-item filters MLT_NLM_RUN pixels of a row, so it computes RUN + 2P
// columns per neighbour offset where one pixel at a time computed (2P + 1) columns each: 30 in
// place of 72 channel distances, each with a division, for 8 pixels of a 3x3 patch. The terms are
// the pixel-at-a-time filter's exactly (borders included), summed in another order.
MLT_FN float nlm_column_distance(const NlmParams* p, __global const float* guide,
                                 __global const float* guide_var, int x, int dx, int py, int qy,
                                 float k2) {
    int W = (int)p->width, H = (int)p->height, P = p->patch_radius;
    int ax = nlm_clamp_index(x, W), bx = nlm_clamp_index(x + dx, W);
    float sum = 0.0f;
    for (int oy = -P; oy <= P; ++oy) {
        int ay = nlm_clamp_index(py + oy, H), by = nlm_clamp_index(qy + oy, H);
        // The three channels at once (one vector division), summed in channel order.
        const float3 d = nlm_channel_distance3(vload3(ay * W + ax, guide), vload3(by * W + bx, guide),
                                               vload3(ay * W + ax, guide_var),
                                               vload3(by * W + bx, guide_var), k2);
        sum += d.x;
        sum += d.y;
        sum += d.z;
    }
    return sum;
}

// Work-item id filters pixels x0 .. x0 + RUN - 1 of row py (fewer at the row's end), x0 = RUN *
// (id % runs per row). The neighbours q run in the same order as for one pixel at a time: rows
// of the window, then columns, each pixel skipping those outside the image.
__kernel void nlm_filter(NlmParams p, __global const float* guide, __global const float* guide_var,
                         __global const float* in, __global const float* lent,
                         __global float* out) {
    const uint runs = (p.width + MLT_NLM_RUN - 1u) / MLT_NLM_RUN;
    uint id = get_global_id(0);
    if (id >= runs * p.height) return;
    int W = (int)p.width, H = (int)p.height, R = p.window_radius;
    int P = min(p.patch_radius, MLT_NLM_MAX_PATCH_RADIUS);
    int py = (int)(id / runs), x0 = (int)(id % runs) * MLT_NLM_RUN;
    int nrun = min(MLT_NLM_RUN, W - x0);
    uint n = min(p.entries, MLT_NLM_MAX_ENTRIES);
    float k2 = p.k * p.k;
    int side = 2 * P + 1;
    float acc[MLT_NLM_RUN][MLT_NLM_MAX_ENTRIES];
    float wsum[MLT_NLM_RUN];
    for (int j = 0; j < MLT_NLM_RUN; ++j) {
        wsum[j] = 0.0f;
        for (uint e = 0; e < MLT_NLM_MAX_ENTRIES; ++e)
            acc[j][e] = 0.0f;
    }
    float col[MLT_NLM_RUN + 2 * MLT_NLM_MAX_PATCH_RADIUS];
    for (int dy = -R; dy <= R; ++dy) {
        int qy = py + dy;
        if (qy < 0 || qy >= H) continue;
        for (int dx = -R; dx <= R; ++dx) {
            for (int i = 0; i < nrun + 2 * P; ++i)
                col[i] = nlm_column_distance(&p, guide, guide_var, x0 - P + i, dx, py, qy, k2);
            for (int j = 0; j < nrun; ++j) {
                int qx = x0 + j + dx;
                if (qx < 0 || qx >= W) continue;
                float sum = 0.0f;
                for (int i = 0; i < side; ++i)
                    sum += col[j + i];
                float d2 = sum / (float)(3 * side * side);
                const int self = dx == 0 && dy == 0;
                float w = self ? 1.0f : (isnan(d2) ? 0.0f : exp(-fmax(0.0f, d2)));
                wsum[j] += w;
                __global const float* src = (self ? in : lent) + (size_t)(qy * W + qx) * n;
                for (uint e = 0; e < n; ++e)
                    acc[j][e] += w * src[e];
            }
        }
    }
    for (int j = 0; j < nrun; ++j) {
        __global float* dst = out + (size_t)(py * W + x0 + j) * n;
        for (uint e = 0; e < n; ++e)
            dst[e] = acc[j][e] / wsum[j];
    }
}
