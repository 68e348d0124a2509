// path_tracer.cl: independent-sample path tracing (references, the source image H, baselines).
//
// One work-item per pixel runs one pass of samples [sample_begin, sample_begin + samples). Sample
// s of pixel p uses the hash stream rng_key(MLT_RNG_PATH_TRACE, seed, p, s): its raster position is
// the pixel plus (u0, u1), its path comes from trace_path with one scene. The pass's mean and sum
// of squared deviations are merged into the image by Chan et al.'s pairwise update, so the output
// holds the per-pixel mean and M2 (the host turns M2 into the variance of the mean).
#include "kernels/shared/integrator/path_sampler.h"

__kernel void render_pt(MLT_SCENE_KERNEL_ARGS, PtPass pass, __global float4* mean,
                        __global float4* m2, __global uint* nonfinite, __global uint* ray_count) {
    uint id = pass.first + get_global_id(0);
    if (id >= pass.last) return;
    SceneView sc = MLT_SCENE_VIEW();

    float px = (float)(id % info.width), py = (float)(id / info.width);
    float3 pass_mean = (float3)(0.0f), pass_m2 = (float3)(0.0f);
    uint bad = 0u, rays = 0u;
    for (uint k = 0; k < pass.samples; ++k) {
        SampleSource src;
        src.stored = 0;
        src.key = rng_key(MLT_RNG_PATH_TRACE, pass.seed, id, pass.sample_begin + k);
        float2 raster = (float2)(px + sample_dim(&src, 0u), py + sample_dim(&src, 1u));
        PathResult pr = trace_path(&sc, &src, 0u, raster, pass_rr_base(pass.rr, info.max_depth));
        float3 v = pr.c[0];
        rays += pr.rays;
        if (!(isfinite(v.x) && isfinite(v.y) && isfinite(v.z))) {
            // Counted and reported by the host; dropping it keeps the image finite.
            ++bad;
            v = (float3)(0.0f);
        }
        float3 delta = v - pass_mean;
        pass_mean += delta / (float)(k + 1u);
        pass_m2 += delta * (v - pass_mean);
    }
    float na = (float)pass.sample_begin, nb = (float)pass.samples, n = na + nb;
    float3 old_mean = mean[id].xyz, old_m2 = m2[id].xyz;
    float3 delta = pass_mean - old_mean;
    mean[id] = (float4)(old_mean + delta * (nb / n), 0.0f);
    m2[id] = (float4)(saturate_moment(old_m2 + pass_m2 + delta * delta * (na * nb / n)), 0.0f);
    nonfinite[id] += bad;
    ray_count[id] += rays;
}
