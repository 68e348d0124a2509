// path_tracer.cl: independent-sample path tracing (references, the source image H, baselines).
//
// One work-item per pixel runs one pass of samples [sample_begin, sample_begin + samples). Sample
// s of pixel p uses the hash stream rng_key(MLT_RNG_PATH_TRACE, seed, p, s): its raster position is
// the pixel plus (u0, u1), its path comes from trace_path with one scene. The pass's mean and sum
// of squared deviations are merged into the image by Chan et al.'s pairwise update, so the output
// holds the per-pixel mean and M2 (the host turns M2 into the variance of the mean).
//
// render_pt_lanes, _conductor, _mixed and _any run the same pass with the pixel's samples in
// groups of eight, traced together and shaded in float8 lanes (path_lanes.h), each for the
// scenes host/upload/lane_support.h assigns it; render_path_traced picks them on CPU devices.
// The lanes are a pixel's own samples rather than eight pixels: on a 10^6-triangle mesh, eight
// pixels' rays one after the other touched more of the tree and ran 0.83x the megakernel, a
// pixel's samples 0.97x (bench/results/throughput-issue12.md, session 19).
#include "kernels/shared/integrator/path_lanes.h"
#include "kernels/shared/integrator/path_sampler.h"

// Sample n (1-based) of a pass into its running mean and M2 by Welford's update; a non-finite
// sample is counted in *bad and taken as 0 (the host reports it; dropping it keeps the image
// finite).
MLT_FN void pt_add_sample(float3 v, uint n, float3* pass_mean, float3* pass_m2, uint* bad) {
    if (!(isfinite(v.x) && isfinite(v.y) && isfinite(v.z))) {
        ++*bad;
        v = (float3)(0.0f);
    }
    float3 delta = v - *pass_mean;
    *pass_mean += delta / (float)n;
    *pass_m2 += delta * (v - *pass_mean);
}

// Chan et al.'s merge of a pass's mean and M2 (pass.samples samples) into the films.
MLT_FN void pt_merge_pass(PtPass pass, uint id, float3 pass_mean, float3 pass_m2,
                          __global float4* mean, __global float4* m2) {
    float na = (float)pass.sample_begin, nb = (float)pass.samples, n = na + nb;
    float3 old_mean = mean[id].xyz, old_m2 = m2[id].xyz;
    float3 delta = pass_mean - old_mean;
    mean[id] = (float4)(old_mean + delta * (nb / n), 0.0f);
    m2[id] = (float4)(saturate_moment(old_m2 + pass_m2 + delta * delta * (na * nb / n)), 0.0f);
}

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
        rays += pr.rays;
        pt_add_sample(pr.c[0], k + 1u, &pass_mean, &pass_m2, &bad);
    }
    pt_merge_pass(pass, id, pass_mean, pass_m2, mean, m2);
    nonfinite[id] += bad;
    ray_count[id] += rays;
}

// render_pt's pass in groups of eight samples (the last group masked), each group's values
// merged in sample order by Welford's update as render_pt merges its samples. conductor,
// fallback, lights_any: the kernel's constants (path_lanes.h's lanes_shade).
MLT_LANE_FN void render_pt_lanes_pass(const SceneView* sc, PtPass pass, const int conductor,
                                      const int fallback, const int lights_any,
                                      __global float4* mean,
                                      __global float4* m2, __global uint* nonfinite,
                                      __global uint* ray_count) {
    uint id = pass.first + get_global_id(0);
    if (id >= pass.last) return;
    const uint rr_base = pass_rr_base(pass.rr, sc->info.max_depth);
    float3 pass_mean = (float3)(0.0f), pass_m2 = (float3)(0.0f);
    uint bad = 0u, rays = 0u;
    for (uint g = 0; g < pass.samples; g += MLT_LANES) {
        const uint count = min(MLT_LANES, pass.samples - g);
        float vr[MLT_LANES], vg[MLT_LANES], vb[MLT_LANES];
        trace_paths8(sc, pass.seed, id, pass.sample_begin + g, count, rr_base, conductor, fallback,
                     lights_any, vr, vg, vb, &rays);
        for (uint j = 0; j < count; ++j)
            pt_add_sample((float3)(vr[j], vg[j], vb[j]), g + j + 1u, &pass_mean, &pass_m2, &bad);
    }
    pt_merge_pass(pass, id, pass_mean, pass_m2, mean, m2);
    nonfinite[id] += bad;
    ray_count[id] += rays;
}

__kernel void render_pt_lanes(MLT_SCENE_KERNEL_ARGS, PtPass pass, __global float4* mean,
                              __global float4* m2, __global uint* nonfinite,
                              __global uint* ray_count) {
    SceneView sc = MLT_SCENE_VIEW();
    render_pt_lanes_pass(&sc, pass, 0, 0, 0, mean, m2, nonfinite, ray_count);
}

__kernel void render_pt_lanes_conductor(MLT_SCENE_KERNEL_ARGS, PtPass pass,
                                        __global float4* mean, __global float4* m2,
                                        __global uint* nonfinite, __global uint* ray_count) {
    SceneView sc = MLT_SCENE_VIEW();
    render_pt_lanes_pass(&sc, pass, 1, 0, 0, mean, m2, nonfinite, ray_count);
}

// Any material and shape: the vertices the lane-wide code does not cover are shaded by the
// scalar path sampler, lane by lane (path_lanes.h's lanes_fallback).
__kernel void render_pt_lanes_mixed(MLT_SCENE_KERNEL_ARGS, PtPass pass, __global float4* mean,
                                    __global float4* m2, __global uint* nonfinite,
                                    __global uint* ray_count) {
    SceneView sc = MLT_SCENE_VIEW();
    render_pt_lanes_pass(&sc, pass, 1, 1, 0, mean, m2, nonfinite, ray_count);
}

// The same with any lights: each lane's light sample by sample_light (path_lanes.h), escaped
// rays meeting the infinite light by the fallback.
__kernel void render_pt_lanes_any(MLT_SCENE_KERNEL_ARGS, PtPass pass, __global float4* mean,
                                  __global float4* m2, __global uint* nonfinite,
                                  __global uint* ray_count) {
    SceneView sc = MLT_SCENE_VIEW();
    render_pt_lanes_pass(&sc, pass, 1, 1, 1, mean, m2, nonfinite, ray_count);
}
