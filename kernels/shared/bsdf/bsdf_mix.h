// bsdf_mix.h: pbrt-v4's "mix" material, resolved per hit into one of its two materials.
//
// pbrt-v4 (MixMaterial::ChooseMaterial) picks materials[1] with probability `amount` using a hash
// of the hit point and wo, not a random number of the sampler. mltedit does the same: the choice
// is a deterministic function of (material index, hit point, wo) alone, so S and T, the NEE and
// BSDF techniques at a vertex and every Metropolis replay of a path all see the same material,
// and the measurement contribution stays a function of the path (the estimators of ALGORITHM.md
// §2 need nothing else). The expected BSDF over the hash is the mixture (1 - amount) A +
// amount B, as in pbrt-v4. Where amount differs between S and T the two scenes hash the same
// numbers but may choose differently, which is simply a different material at that point.
//
// A mix may name another mix; the host refuses cycles and nesting deeper than MLT_MIX_MAX_DEPTH,
// so the loop below always ends at a material that is not a mix.
#ifndef MLTEDIT_BSDF_MIX_H
#define MLTEDIT_BSDF_MIX_H

#include "kernels/shared/core/rng.h"
#include "kernels/shared/core/types.h"

#define MLT_MIX_MAX_DEPTH 8

// A uniform number in [0, 1) from the hit point p, the (world-space) outgoing direction wo and
// the index of the mix being resolved (so that nested mixes draw independent numbers).
MLT_FN float mix_hash_uniform(float3 p, float3 wo, uint id) {
    ulong k = rng_key3(as_uint(p.x), as_uint(p.y), as_uint(p.z));
    k = mix64(k ^ rng_key3(as_uint(wo.x), as_uint(wo.y), as_uint(wo.z)));
    return u01_from_bits(mix64(k ^ ((ulong)(id + 1u) * 0x9fb21c651e98df25UL)));
}

// The index of the material that material `id` of `table` stands for at this hit: id itself
// unless it is a mix.
MLT_FN uint material_resolve(const MLT_GLOBAL Material* table, uint id, float3 p, float3 wo) {
    for (int depth = 0; depth < MLT_MIX_MAX_DEPTH && table[id].type == MLT_MAT_MIX; ++depth)
        id = mix_hash_uniform(p, wo, id) < table[id].mix_amount ? table[id].mix_b : table[id].mix_a;
    return id;
}

// The BSDF entry points of a mix (bsdf.h dispatches every type of the table). The path sampler
// resolves a mix into one of its materials (material_resolve) before it evaluates or samples a
// BSDF, so these are never reached; they answer "nothing": no non-delta part, no lobe, no sample.
MLT_FN int mix_has_nondelta(const Material* m) {
    (void)m;
    return 0;
}

MLT_FN void mix_eval_nondelta(const Material* m, float3 wo, float3 wi, float3* f, float* pdf) {
    (void)m, (void)wo, (void)wi, (void)f, (void)pdf; // f and pdf stay zero
}

MLT_FN int mix_delta_lobe(const Material* m, float3 wo, uint lobe, float lobe_eta, float3* weight,
                          float* prob, float* cos_i) {
    (void)m, (void)wo, (void)lobe, (void)lobe_eta, (void)weight, (void)prob, (void)cos_i;
    return 0;
}

MLT_FN int mix_sample_direction(const Material* m, float3 wo, float u_lobe, float2 u_dir,
                                float3* wi, uint* lobe) {
    (void)m, (void)wo, (void)u_lobe, (void)u_dir, (void)wi, (void)lobe;
    return 0;
}

#endif // MLTEDIT_BSDF_MIX_H
