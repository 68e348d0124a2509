// scene_view.h: the device arrays of one scene, bundled so that functions take one argument.
// Built by each kernel from its arguments; never stored in a buffer.
#ifndef MLTEDIT_SCENE_VIEW_H
#define MLTEDIT_SCENE_VIEW_H

#include "texture.h"
#include "types.h"

typedef struct {
    SceneInfo info;
    const MLT_GLOBAL BvhNode* nodes;
    const MLT_GLOBAL Primitive* prims;
    const MLT_GLOBAL Vertex* verts;
    const MLT_GLOBAL Sphere* spheres;
    const MLT_GLOBAL Light* lights;
    const MLT_GLOBAL float* light_cdf; // light_cdf[i] = P(selected light <= i)
    // Material tables of S (index 0) and T (index 1); in single-scene mode both point at the
    // same table. edited[m] != 0 iff material m differs between S and T.
    const MLT_GLOBAL Material* materials_s;
    const MLT_GLOBAL Material* materials_t;
    const MLT_GLOBAL uint* edited;
    // The infinite light's environment map (envmap.h), or one unused float when it has none.
    const MLT_GLOBAL float* envmap;
    // Texels, images and texture nodes of S and T together (texture.h); Material.tex_* index
    // the nodes.
    TextureView tex;
} SceneView;

#ifdef __OPENCL_C_VERSION__
// Every kernel that traces paths takes the scene as these arguments, in this order; the host sets
// them with set_scene_args (host/scene_setup.h).
#define MLT_SCENE_KERNEL_ARGS                                                                      \
    SceneInfo info, __global const BvhNode *nodes, __global const Primitive *prims,                \
        __global const Vertex *verts, __global const Sphere *spheres,                              \
        __global const Light *lights, __global const float *light_cdf,                             \
        __global const Material *materials_s, __global const Material *materials_t,                \
        __global const uint *edited, __global const float *envmap, __global const float *texels,   \
        __global const TexImage *tex_images, __global const TexNode *tex_nodes

MLT_FN SceneView scene_view_make(SceneInfo info, __global const BvhNode* nodes,
                                 __global const Primitive* prims, __global const Vertex* verts,
                                 __global const Sphere* spheres, __global const Light* lights,
                                 __global const float* light_cdf,
                                 __global const Material* materials_s,
                                 __global const Material* materials_t, __global const uint* edited,
                                 __global const float* envmap, __global const float* texels,
                                 __global const TexImage* tex_images,
                                 __global const TexNode* tex_nodes) {
    SceneView sc;
    sc.info = info;
    sc.nodes = nodes;
    sc.prims = prims;
    sc.verts = verts;
    sc.spheres = spheres;
    sc.lights = lights;
    sc.light_cdf = light_cdf;
    sc.materials_s = materials_s;
    sc.materials_t = materials_t;
    sc.edited = edited;
    sc.envmap = envmap;
    sc.tex.texels = texels;
    sc.tex.images = tex_images;
    sc.tex.nodes = tex_nodes;
    return sc;
}

#define MLT_SCENE_VIEW()                                                                           \
    scene_view_make(info, nodes, prims, verts, spheres, lights, light_cdf, materials_s,            \
                    materials_t, edited, envmap, texels, tex_images, tex_nodes)
#endif

#endif // MLTEDIT_SCENE_VIEW_H
