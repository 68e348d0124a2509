// types.h: every struct that the host uploads and the kernels read, defined once.
//
// Rules (STYLE.md §1): scalar fields only, explicit padding to 16-byte multiples, no bool, size_t,
// pointers or float3. The host static-asserts the sizes (host/upload/layout.h) and the test
// test_kernels_build reads them back from the device; MLT_SHARED_STRUCTS at the end lists them.
#ifndef MLTEDIT_TYPES_H
#define MLTEDIT_TYPES_H

#include "kernels/shared/core/compat.h"

// ---------------------------------------------------------------------------------- geometry
#define MLT_PRIM_TRIANGLE 0u
#define MLT_PRIM_SPHERE 1u

// Primitive flags.
#define MLT_PRIM_HAS_NORMALS 1u // triangle: vertices carry shading normals
#define MLT_PRIM_FLIP_NORMAL 2u // ReverseOrientation xor a handedness-swapping transform
#define MLT_PRIM_HAS_UV 4u      // triangle: vertices carry uv; else pbrt-v4's (0,0), (1,0), (1,1)
// Triangle: it has shading normals, and they are its face's own (within 1e-6 of parallel: a flat
// mesh written with normals), so path tracing's lanes (path_lanes.h) may shade it with the face
// normal. Set by host/upload/geometry.cpp; read through MLT_PRIM_LANE_FLAT.
#define MLT_PRIM_FLAT_NORMALS 8u
// Whether a primitive of this kind and flags is shaded by the lanes with its face normal: a
// triangle without shading normals, or with its face's. The one rule for path_lanes.h's
// lane-wide vertices and host/upload/lane_support.cpp's choice of kernel.
#define MLT_PRIM_LANE_FLAT(kind, flags)                                                            \
    ((kind) == MLT_PRIM_TRIANGLE &&                                                                \
     (!((flags)&MLT_PRIM_HAS_NORMALS) || ((flags)&MLT_PRIM_FLAT_NORMALS)))

// An 8-wide BVH node, 256 bytes (host/upload/bvh8.h builds it, bvh_traverse.h walks it). The
// eight children's boxes are stored by axis and bound (lo_x[0..7], hi_x[0..7], ...), so one slab
// test in float8 arithmetic prices all eight (issue 12: PoCL does not vectorise across
// work-items, so the SIMD lanes have to come from within one ray's work). Slot i is
//   interior:  count[i] == 0, child[i] the index of its node;
//   leaf:      count[i] > 0: MLT_LEAF_COUNT(count[i]) primitives in TriPacks (below;
//              host/upload/tri_packs.h) from child[i] on, from lane MLT_LEAF_LANE(count[i]) of
//              the first, in the order of the reordered array. A leaf of up to 4 lies in one
//              pack, which the node's other small leaves may share (their lanes are masked);
//              a larger one starts at lane 0 of its own packs;
//   unused:    count[i] == MLT_BVH8_EMPTY (its box is never tested: NaN or inverted boxes pass a
//              slab test in some lanes, so emptiness is a flag, not a box).
#define MLT_BVH_WIDTH 8
#define MLT_BVH8_EMPTY 0xFFFFFFFFu
#define MLT_LEAF_COUNT(c) ((c)&0xFFFFu)
#define MLT_LEAF_LANE(c) ((c) >> 16)
#define MLT_LEAF(count, lane) ((count) | ((lane) << 16))
typedef struct {
    float lo_x[MLT_BVH_WIDTH], hi_x[MLT_BVH_WIDTH];
    float lo_y[MLT_BVH_WIDTH], hi_y[MLT_BVH_WIDTH];
    float lo_z[MLT_BVH_WIDTH], hi_z[MLT_BVH_WIDTH];
    uint child[MLT_BVH_WIDTH];
    uint count[MLT_BVH_WIDTH];
} Bvh8Node;

// Four primitives of a BVH leaf, packed for one float4 watertight test (intersect.h,
// intersect_pack): p[v][k] holds coordinate k of vertex v of the four lanes' triangles, so a
// ray's shear axes pick whole float4s, and nothing is read through Primitive and Vertex until a
// hit is known. 160 bytes. prim[lane] is the lane's index into the primitive array:
//   a triangle:  its index;
//   a sphere:    its index | MLT_PACK_SPHERE, its p all zero (a degenerate triangle never hits);
//   padding:     lanes no leaf uses: a copy of the pack's first triangle lane (masked off, but
//                a degenerate lane would send the whole pack through the exact edge test), or
//                all zero and MLT_PACK_UNUSED in a pack without triangles.
#define MLT_PACK_SPHERE 0x80000000u
#define MLT_PACK_UNUSED 0xFFFFFFFFu
typedef struct {
    float p[3][3][4];
    uint prim[4];
} TriPack;

// A mesh vertex in world space (meshes are flattened at load time).
typedef struct {
    float p[3];
    float n[3]; // shading normal; zero when the mesh has none
    float uv[2];
} Vertex;

// A triangle or a sphere. Triangles index three vertices; spheres use v0 as an index into the
// sphere array. material indexes the material table (one table per scene: S and T share indices).
typedef struct {
    uint kind;
    uint v0, v1, v2;
    uint material;
    int light; // index into the light array if this primitive emits, else -1
    uint flags;
    uint pad;
} Primitive;

// A world-space sphere (pbrt's sphere under a similarity transform).
typedef struct {
    float center[3];
    float radius;
} Sphere;

// --------------------------------------------------------------------------------- materials
// The material types, written once. X(NAME, name, value) gives the Material.type value
// MLT_MAT_NAME, and bsdf.h dispatches the type to the entry points name_has_nondelta,
// name_eval_nondelta, name_delta_lobe and name_sample_direction, so that a type whose header lacks
// one does not compile. Adding a type: a line here, its entry points in a bsdf_*.h header (included
// by bsdf.h), a constructor in meshio/material_make.h and its pbrt name in meshio/materials.cpp.
//   DIFFUSE               Lambertian (bsdf_diffuse.h)
//   CONDUCTOR             GGX; smooth (delta) when max(alpha) < MLT_SMOOTH_ALPHA (bsdf_conductor.h)
//   DIELECTRIC            GGX; smooth (delta) likewise (bsdf_dielectric.h)
//   MIRROR                pbrt-v3 "mirror": perfect specular reflection scaled by Kr
//                         (bsdf_specular.h)
//   INTERFACE             pass-through: the ray continues unchanged, a delta lobe (bsdf_specular.h)
//   COATED_DIFFUSE        Lambertian base under a dielectric coat (bsdf_coated_diffuse.h)
//   COATED_CONDUCTOR      conductor base under a dielectric coat (bsdf_coated_conductor.h)
//   THIN_DIELECTRIC       a thin slab: delta reflection and pass-through (bsdf_thin.h)
//   DIFFUSE_TRANSMISSION  Lambertian reflection and transmission (bsdf_diffuse.h)
//   MIX                   one of two materials, chosen per hit by a hash (bsdf_mix.h)
#define MLT_MATERIAL_TYPES(X)                                                                      \
    X(DIFFUSE, diffuse, 0)                                                                         \
    X(CONDUCTOR, conductor, 1)                                                                     \
    X(DIELECTRIC, dielectric, 2)                                                                   \
    X(MIRROR, mirror, 3)                                                                           \
    X(INTERFACE, interface, 4)                                                                     \
    X(COATED_DIFFUSE, coated_diffuse, 5)                                                           \
    X(COATED_CONDUCTOR, coated_conductor, 6)                                                       \
    X(THIN_DIELECTRIC, thin_dielectric, 7)                                                         \
    X(DIFFUSE_TRANSMISSION, diffuse_transmission, 8)                                               \
    X(MIX, mix, 9)

// MLT_MAT_NAME = value, and MLT_MAT_COUNT, the number of lines of the table.
#define MLT_MAT_ENUM_(NAME, name, value) MLT_MAT_##NAME = value,
#define MLT_MAT_ONE_(NAME, name, value) +1
enum { MLT_MATERIAL_TYPES(MLT_MAT_ENUM_) MLT_MAT_COUNT = 0 MLT_MATERIAL_TYPES(MLT_MAT_ONE_) };
#undef MLT_MAT_ENUM_
#undef MLT_MAT_ONE_

// Below this GGX alpha a surface is treated as perfectly smooth, as pbrt-v4's EffectivelySmooth().
#define MLT_SMOOTH_ALPHA 1e-3f

// Resolved material parameters, 128 bytes. Roughness is already remapped (remaproughness) and
// stored as GGX alpha. The *_pad lanes and the fields a type does not use stay zero, so two
// materials compare equal bytewise exactly when their definitions agree (the edit logic relies on
// that).
typedef struct {
    uint type;
    float eta;            // dielectric, thin dielectric, coat of the coated types: interior IOR
                          // over exterior IOR
    float alpha_x;        // GGX alpha along the shading tangent (of the coat, for coated types)
    float alpha_y;        // GGX alpha along the bitangent
    float reflectance[4]; // rgb + pad: diffuse albedo (diffuse, coated diffuse base, diffuse
                          // transmission's R) or Kr (mirror)
    float cond_eta[4];    // conductor, coated conductor base: real part of the IOR, rgb + pad
    float cond_k[4];      // conductor, coated conductor base: imaginary part of the IOR, rgb + pad
    float tint[4];        // rgb + pad: diffuse transmission's T; coated diffuse: scale of the coat
                          // reflection (pbrt-v3 plastic's Ks; 1 for coateddiffuse)
    float base_alpha_x;   // coated conductor: GGX alpha of the conductor under the coat
    float base_alpha_y;
    float coat_re;    // coated diffuse: the coat's cosine-weighted hemispherical reflectance seen
                      // from outside, fr_dielectric_hemispherical(eta) (derived, for the kernels)
    float mix_amount; // mix: probability of choosing mix_b (pbrt-v4 "amount")
    uint mix_a;       // mix: material index chosen with probability 1 - mix_amount
    uint mix_b;       // mix: material index chosen with probability mix_amount
    // Textured parameters (texture.h): 1 + the index of a TexNode whose value at the hit's uv
    // replaces the field, or 0 for none (so a zeroed Material has no textures). Resolved per hit
    // by material_apply_textures.
    uint tex_reflectance; // rgb -> reflectance, clamped to [0, 1]
    uint tex_alpha_x;     // float roughness -> alpha_x (remapped when tex_flags says so)
    uint tex_alpha_y;     // float roughness -> alpha_y
    uint tex_flags;       // MLT_MAT_TEX_* bits
    // What path tracing's lanes (path_lanes.h) can shade of it lane-wide: MLT_LANE_CLASS_*, a
    // function of the fields above, set with the material tables (host/upload/lane_support.h).
    uint lane_class;
    uint pad;
} Material;

#define MLT_LANE_CLASS_NONE 0u      // only the scalar path sampler (the lanes' per-lane fallback)
#define MLT_LANE_CLASS_DIFFUSE 1u   // untextured diffuse
#define MLT_LANE_CLASS_CONDUCTOR 2u // untextured isotropic rough conductor (alpha >= smooth)

// Material.tex_flags: a textured roughness becomes alpha = sqrt(roughness) (remaproughness).
#define MLT_MAT_TEX_REMAP_ROUGHNESS 1u

// ---------------------------------------------------------------------------------- textures
// Texture nodes (texture.h), pbrt-v4's texture classes. A node's children precede it in the node
// table (pbrt textures may only use textures defined before them), and a texture tree nests at
// most MLT_TEX_MAX_DEPTH nodes deep, so that the kernels evaluate it with a fixed-size stack.
#define MLT_TEX_CONSTANT 0u // value
#define MLT_TEX_IMAGE 1u    // image (TexImage index), wrap, invert, scale (in value[0]), mapping
#define MLT_TEX_SCALE 2u    // child[0] * child[1]
#define MLT_TEX_MIX 3u      // (1 - child[2]) * child[0] + child[2] * child[1]
#define MLT_TEX_CHECKER 4u  // child[0] where floor(s) + floor(t) is even, else child[1]

#define MLT_TEX_WRAP_REPEAT 0u
#define MLT_TEX_WRAP_CLAMP 1u
#define MLT_TEX_WRAP_BLACK 2u

#define MLT_TEX_MAX_DEPTH 8u

// A texture node, 64 bytes. Float textures keep their value in all three lanes.
typedef struct {
    uint type;     // MLT_TEX_*
    uint image;    // image: index into the TexImage table
    uint wrap;     // image: MLT_TEX_WRAP_*
    uint invert;   // image: 1 -> max(0, 1 - value) (after the scale)
    uint child[3]; // scale, mix, checkerboard: node indices (see the types above)
    uint pad;
    float value[4];   // constant: rgb + pad; image: value[0] = scale
    float mapping[4]; // image, checkerboard: s = mapping[0] u + mapping[2], t = mapping[1] v +
                      // mapping[3] (pbrt-v4 uscale, vscale, udelta, vdelta)
} TexNode;

// An image of the texel buffer, 16 bytes: width * height texels (4 floats each, linear rgb and a
// zero pad) from texel `offset`, row-major from the top-left.
typedef struct {
    uint offset;
    uint width, height;
    uint pad;
} TexImage;

// ------------------------------------------------------------------------------------ lights
#define MLT_LIGHT_AREA 0u     // an emitting triangle or sphere (Primitive index in prim)
#define MLT_LIGHT_POINT 1u    // position in pos_dir, intensity in L
#define MLT_LIGHT_DISTANT 2u  // direction *towards* the light in pos_dir, radiance in L
#define MLT_LIGHT_INFINITE 3u // radiance L from every direction, times the map if envmap != 0
#define MLT_LIGHT_SPOT 4u     // position in pos_dir, intensity in L, cone in axis / cos_*

// An area light's shape. A triangle's point, edges and geometric normal are copied into its
// Light, so next-event estimation reads neither Primitive nor Vertex and normalises nothing
// (issue 12: surface_at_triangle's share of path tracing the Cornell box was 6 % from light
// sampling alone). Its normal is oriented as surface_at_triangle orients it, which is the same
// over the whole triangle unless the mesh's shading normals lie on both sides of it; such a
// triangle keeps the per-point orientation.
#define MLT_AREA_TRIANGLE 0u         // pos_dir = p0, edge1 = p1 - p0, edge2 = p2 - p0, axis = ng
#define MLT_AREA_TRIANGLE_PER_POINT 1u // ng's orientation varies: surface_at_triangle per point
#define MLT_AREA_SPHERE 2u

// A light, 104 bytes. select_prob is the probability that next-event estimation picks it
// (chosen by power on the host); every NEE pdf includes it (ALGORITHM.md §2: p_A includes the
// light-selection probability).
typedef struct {
    uint type;
    uint prim;     // area lights: index of the emitting primitive
    uint twosided; // area lights: emit from both faces
    float area;    // area lights: surface area in world space
    float L[4];    // radiance (area, distant, infinite) or intensity (point, spot), scale applied
    float pos_dir[3]; // point, spot: position; distant: direction; MLT_AREA_TRIANGLE: p0
    float select_prob;
    float axis[3];   // spot: unit world-space axis of the cone (from -> to); MLT_AREA_TRIANGLE:
                     // the unit geometric normal, oriented
    float cos_inner; // spot: cos(coneangle - conedelta): full intensity within
    float cos_outer; // spot: cos(coneangle): no light beyond
    uint envmap;     // infinite: 1 when L multiplies the environment map
                     // (kernels/shared/light/envmap_sampling.h)
    uint shape;      // area lights: MLT_AREA_*
    float edge1[3];  // MLT_AREA_TRIANGLE: p1 - p0
    float edge2[3];  // MLT_AREA_TRIANGLE: p2 - p0
    uint pad;
} Light;

// ----------------------------------------------------------------------------- scene / camera
// Everything a kernel needs to know about the scene that is not an array, 128 bytes.
typedef struct {
    float cam_to_world[12]; // 3x4 row-major: camera space (pbrt: +z forward, +y up) to world
    float screen[4];        // screen window: xmin, xmax, ymin, ymax
    float tan_half_fov;     // tan(fov / 2), fov along the shorter image axis
    uint width, height;
    uint max_depth; // scattering events (pbrt's maxdepth)
    uint num_prims, num_lights, num_nodes;
    int infinite_light; // index of the (single) infinite light, or -1
    float scene_center[3];
    float scene_radius; // bounding sphere, for distant and infinite lights
    uint num_scenes;    // 1: single-scene rendering; 2: S and T (ALGORITHM.md §2)
    uint pad[3];
} SceneInfo;

// One pass of independent-sample path tracing: samples [sample_begin, sample_begin + samples)
// for every pixel. The sample vector of (pixel, sample) is a pure function of (seed, pixel,
// sample); passes are merged in a fixed order, so the image is a pure function of the scene,
// seed, spp and device.
typedef struct {
    uint seed;
    uint sample_begin;
    uint samples;
    uint rr; // 1: Russian roulette (path_sampler.h) from dimension MLT_NUM_DIMS(max_depth) on
    // The pixels [first, last) this launch renders, work-item i pixel first + i: all of them in
    // one process, a rank's share under mpirun (host/util/world.h). A pixel's samples do not
    // depend on who renders it.
    uint first, last;
} PtPass;

// ------------------------------------------------------------------- Metropolis (PSSMLT) chains
// What a chain's target function I is and what it splats (ALGORITHM.md §4).
#define MLT_TARGET_LUMINANCE 0u  // single scene: I = Y(c), splat c / I into film A
#define MLT_TARGET_DIFFERENCE 1u // step 1: I = Y(|C^f - C^h|), splat (C^f - C^h) / I into film A
#define MLT_TARGET_PAIR                                                                            \
    2u // step 2: I = Q0 * importance[j], Q0 = (Y(C^h) + Y(C^f)) / 2;
       // splat C^f / Q0 into film A and C^h / Q0 into film B

// Parameters of one launch of the chain kernels, 100 bytes.
typedef struct {
    uint seed;
    uint target; // MLT_TARGET_*
    uint dims;   // primary-sample dimensions per state: MLT_NUM_DIMS(max_depth), plus max_depth
                 // Russian-roulette dimensions when the chains use it (mlt_rr_base)
    uint chains; // chains in all batches together
    uint chains_per_batch;
    uint bootstrap_per_batch;
    uint mutations;     // mutations per chain in this launch
    uint pixels;        // width * height (film stride per batch)
    float p_large;      // probability of a large step (ALGORITHM.md §3; default 0.3)
    float p_flip;       // two-scene small steps: probability of flipping r (default 0.1)
    float s1, s2;       // Kelemen's small-step range (default 1/512 and 1/32, mlt_chain.h)
    float fixed_scale;  // splat -> 64-bit fixed point: round(value * fixed_scale)
    float splat_bound;  // |splat component| per unit weight above this is clamped, counted
    uint per_sample;    // 1: also accumulate the moments film (--variance per-sample)
    float moment_scale; // moments -> 64-bit fixed point (splat_bound^2 per unit weight)
    // lambda * b' = p_large * mean(I) of the pooled bootstrap, fixed before the chains run: the
    // large steps' density in the balance heuristic of ALGORITHM.md §3.1, in units of I. 0 gives
    // plain Kelemen splats (a for the proposal, 1 - a for the current state, each C / I).
    float lambda_b;
    // lambda_B * b' = (n_b / M) mean(I): the bootstrap pool's share of the uniform density when
    // its samples are splatted as well (n_b pool samples, M splatted mutations per batch), 0 when
    // they are not (ALGORITHM.md §3.1 with the pool as a third technique; mlt_pool_splat).
    float lambda_boot;
    uint pool_splat; // 1: mlt_start keeps each pool sample's C^h and C^f for mlt_pool_splat
    uint splat;      // 0: burn-in launch, the chains move but splat nothing
    // The bootstrap's raster strata: sample i of a batch lies in tile i mod (strata_w * strata_h)
    // of a strata_w x strata_h grid over the image (mlt_stratified_raster).
    uint strata_w, strata_h;
    // The work-items [first, last) of this launch, work-item i index first + i (bootstrap pool
    // samples, or chains): all of them in one process, a rank's share under mpirun. A chain's
    // stream does not depend on who runs it.
    uint first, last;
    // 1: a large step draws its pixel j with probability q_j / pixels from the integer widths of
    // pixel_cdf (the step-2 importance), uniformly within it, an independence proposal accepted
    // with min(1, I' q(x) / (I q(y))) (mlt_step; README "Chains"). 0: the raster uniform, q = 1.
    uint large_by_importance;
} MltParams;

// The moments film of `--variance per-sample`: per pixel, sums of w, w x^2, w y^2 and w x y over
// the splats, x the film-A value and y the film-B value (0 for the single-film targets).
#define MLT_MOMENTS_PER_PIXEL 10u

// The current state of one chain, 64 bytes (its sample vector lives in a separate buffer).
typedef struct {
    float c_s[3];     // C^h of the current state (scene S; the only one in single-scene mode)
    float target;     // I of the current state
    float c_t[3];     // C^f of the current state (scene T)
    uint pixel;       // j(u) of the current state
    uint scene;       // r of the current state (two-scene mode), else 0
    uint rng_counter; // draws used so far from the chain's stream rng_key3(seed, batch, chain)
    // Sums over the chain's large-step proposals, each an independent sample of I / q with mean
    // mean(I) (ALGORITHM.md §3.1; q = 1 for uniform large steps): sum I / q, Kahan-compensated
    // by large_comp, for b-hat_k.
    float large_sum, large_comp;
    // The current state's deferred splat (mlt_step): the weight and the visits it has gathered
    // that are not in the films yet. mlt_flush adds them at the end of the run, and before a
    // snapshot reads the films (taking them out again after it).
    float pending_w;
    uint pending_n;
    // 1 when the current state's sample vector is the chain's slot of u_prop, 0 when of u_cur:
    // an accepted proposal swaps the two slots' roles instead of copying its vector (mlt_step).
    uint u_in_prop;
    uint pad;
} ChainState;

// Per-chain counters, summed by the host: X(name) is counter MLT_STAT_<name>, numbered from 0 in
// this order, and MLT_STAT_COUNT follows the last. Each *_PROPOSED is directly followed by its
// *_ACCEPTED (mlt_step in kernels/pssmlt.cl and MltStats::acceptance in host/render/pssmlt.h rely
// on that).
#define MLT_STATS(X)                                                                               \
    X(LARGE_PROPOSED) /* large steps: u (and r) drawn afresh */                                    \
    X(LARGE_ACCEPTED) /* of which accepted */                                                      \
    X(SMALL_PROPOSED) /* small steps that keep r */                                                \
    X(SMALL_ACCEPTED) /* of which accepted */                                                      \
    X(FLIP_PROPOSED)  /* small steps that also flip r (two scenes) */                              \
    X(FLIP_ACCEPTED)  /* of which accepted */                                                      \
    X(CLAMPED)        /* splat components clamped to MltParams.splat_bound */                      \
    X(NONFINITE)      /* non-finite contributions, treated as zero */                              \
    X(RAYS)           /* rays cast by the proposals (closest hit and shadow), for throughput */

#define MLT_STAT_ENUM_(name) MLT_STAT_##name,
enum { MLT_STATS(MLT_STAT_ENUM_) MLT_STAT_COUNT };
#undef MLT_STAT_ENUM_

// Number of primary-sample dimensions: 2 for the raster position, then 6 per bounce
// (lobe, direction u/v, light choice, light position u/v). ALGORITHM.md §2.
#define MLT_DIMS_CAMERA 2u
#define MLT_DIMS_PER_BOUNCE 6u
#define MLT_NUM_DIMS(max_depth) (MLT_DIMS_CAMERA + MLT_DIMS_PER_BOUNCE * (max_depth))
// Russian roulette reads one more dimension per bounce, after all of those (path_sampler.h):
// a chain's state with roulette has MLT_NUM_DIMS_RR(max_depth, 1) dimensions.
#define MLT_NUM_DIMS_RR(max_depth, rr) (MLT_NUM_DIMS(max_depth) + ((rr) ? (max_depth) : 0u))

// Paths per work-item of the lane kernels (path_lanes.h): a pixel's samples in render_pt_lanes*,
// chains in mlt_step_lanes*. The host sizes their launches by it.
#define MLT_LANES 8u

// ------------------------------------------------------------------ NL-means covariance filter
// Most entries per pixel kernels/nlmeans.cl filters in one launch (6 for a symmetric 3x3 Σ).
#define MLT_NLM_MAX_ENTRIES 8u
// Pixels of one row that one nlm_filter work-item filters: neighbouring pixels share the patch
// distances of their overlapping patches (kernels/nlmeans.cl). Patch radii up to
// MLT_NLM_MAX_PATCH_RADIUS, the CLI's bound.
#define MLT_NLM_RUN 8
#define MLT_NLM_MAX_PATCH_RADIUS 8

// Parameters of one launch of nlm_filter (ALGORITHM.md §5, "NL-means"), 32 bytes.
typedef struct {
    uint width, height;
    int window_radius; // q ranges over the (2r+1)^2 window around p; default 3 (7x7, "filter size")
    int patch_radius;  // d^2 averages over (2r+1)^2 patch offsets; default 1 (3x3)
    float k;           // Rousselle et al.'s k; default 0.45
    uint entries;      // floats per pixel of the filtered image, 1..MLT_NLM_MAX_ENTRIES
    uint pad[2];
} NlmParams;

// ------------------------------------------------------------------------ the list of them all
// Every struct above that crosses between host and device, X(name, size in bytes), in definition
// order. host/upload/layout.h static-asserts the sizes; host_struct_sizes() (layout.h) and the
// struct_sizes kernel (kernels/introspect.cl) report them in this order, so test_kernels_build
// compares the host's layout with the device's; host/cl/kernel_args.h spells their OpenCL names.
#define MLT_SHARED_STRUCTS(X)                                                                      \
    X(Bvh8Node, 256)                                                                               \
    X(TriPack, 160)                                                                                \
    X(Vertex, 32)                                                                                  \
    X(Primitive, 32)                                                                               \
    X(Sphere, 16)                                                                                  \
    X(Material, 128)                                                                               \
    X(TexNode, 64)                                                                                 \
    X(TexImage, 16)                                                                                \
    X(Light, 104)                                                                                  \
    X(SceneInfo, 128)                                                                              \
    X(PtPass, 24)                                                                                  \
    X(MltParams, 100)                                                                              \
    X(ChainState, 64)                                                                              \
    X(NlmParams, 32)

#endif // MLTEDIT_TYPES_H
