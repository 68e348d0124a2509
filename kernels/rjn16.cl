// rjn16.cl: the RJN16 baseline's sampling (ALGORITHM.md §5, "RJN16 baseline"): per pixel N
// independent primary-sample vectors, each traced in S and in T with single-scene contributions
// c^h_S and c^f_T (one sample costs two traces). The pass keeps, per pixel, running means of
// F = c^f_T and D = c^f_T - c^h_S, their sums of squared deviations and their co-moment (Welford,
// merged across passes by Chan et al.'s update), from which the host forms reuse = H_M + mean(D),
// re-render = mean(F) and the per-sample covariances s^2_D / N, s^2_F / N, s_DF / N.
#include "kernels/shared/integrator/path_sampler.h"

__kernel void render_rjn16(MLT_SCENE_KERNEL_ARGS, PtPass pass, __global float4* mean_d,
                           __global float4* mean_f, __global float4* m2_d, __global float4* m2_f,
                           __global float4* c_df) {
    uint id = pass.first + get_global_id(0);
    if (id >= pass.last) return;
    // Two single-scene views: S's materials, and T's materials in S's place.
    SceneView sc = MLT_SCENE_VIEW();
    SceneView sc_s = scene_view_single(sc, 0u), sc_t = scene_view_single(sc, 1u);
    float px = (float)(id % info.width), py = (float)(id / info.width);
    float3 md = (float3)(0.0f), mf = (float3)(0.0f), sdd = (float3)(0.0f), sff = (float3)(0.0f),
           sdf = (float3)(0.0f);
    for (uint k = 0; k < pass.samples; ++k) {
        SampleSource src;
        src.stored = 0;
        src.key = rng_key(MLT_RNG_PATH_TRACE, pass.seed, id, pass.sample_begin + k);
        float2 raster = (float2)(px + sample_dim(&src, 0u), py + sample_dim(&src, 1u));
        const uint rr_base = pass_rr_base(pass.rr, info.max_depth);
        float3 h = trace_path(&sc_s, &src, 0u, raster, rr_base).c[0];
        float3 f = trace_path(&sc_t, &src, 0u, raster, rr_base).c[0];
        if (!(isfinite(h.x) && isfinite(h.y) && isfinite(h.z))) h = (float3)(0.0f);
        if (!(isfinite(f.x) && isfinite(f.y) && isfinite(f.z))) f = (float3)(0.0f);
        float3 d = f - h;
        float n = (float)(k + 1u);
        float3 dd = d - md, df = f - mf;
        md += dd / n;
        mf += df / n;
        sdd += dd * (d - md);
        sff += df * (f - mf);
        sdf += dd * (f - mf);
    }
    float na = (float)pass.sample_begin, nb = (float)pass.samples, n = na + nb;
    float3 od = mean_d[id].xyz, of = mean_f[id].xyz;
    float3 ed = md - od, ef = mf - of;
    float w = na * nb / n;
    mean_d[id] = (float4)(od + ed * (nb / n), 0.0f);
    mean_f[id] = (float4)(of + ef * (nb / n), 0.0f);
    m2_d[id] = (float4)(saturate_moment(m2_d[id].xyz + sdd + ed * ed * w), 0.0f);
    m2_f[id] = (float4)(saturate_moment(m2_f[id].xyz + sff + ef * ef * w), 0.0f);
    // Past the float range the co-moment has no meaningful value; 0, as the variances beside it
    // are +inf (the blend then gives that estimate no weight).
    float3 cdf = c_df[id].xyz + sdf + ed * ef * w;
    c_df[id] = (float4)(isfinite(cdf.x) ? cdf.x : 0.0f, isfinite(cdf.y) ? cdf.y : 0.0f,
                        isfinite(cdf.z) ? cdf.z : 0.0f, 0.0f);
}
