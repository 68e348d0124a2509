// scene_buffers.h: the scene's device arrays, listed once. SceneView and TextureView
// (scene_view.h, texture.h), the kernels' scene parameters (MLT_SCENE_KERNEL_ARGS), DeviceScene,
// upload_scene and set_scene_args (host/upload/scene_setup.*) all expand these tables, so a buffer
// is added by one line here (plus the HostScene field that holds its data).
//
// Entries are X(name, element type, host source): the kernel parameter `name` points at `element
// type`s, and the host uploads HostScene::`host source` (host/upload/scene_setup.h) into it; the
// upload does not compile unless that field is a std::vector of the element type. The order is the
// kernels' parameter order, after the SceneInfo that every scene parameter list starts with.
#ifndef MLTEDIT_SCENE_BUFFERS_H
#define MLTEDIT_SCENE_BUFFERS_H

#include "kernels/shared/core/types.h"

// The arrays that are SceneView fields of the same name.
#define MLT_SCENE_ARRAYS(X)                                                                        \
    X(nodes, Bvh8Node, geometry.nodes)    /* the 4-wide BVH over prims (host/upload/bvh8.h) */     \
    X(packs, TriPack, geometry.packs)     /* the leaves' primitives, 4 to a pack (tri_packs.h) */  \
    X(prims, Primitive, geometry.prims)   /* triangles and spheres, in BVH leaf order */           \
    X(verts, Vertex, geometry.vertices)   /* mesh vertices in world space */                       \
    X(spheres, Sphere, geometry.spheres)  /* indexed by a sphere primitive's v0 */                 \
    X(lights, Light, lights)              /* the light table, selected by power */                 \
    X(light_cdf, float, light_cdf)        /* light_cdf[i] = P(selected light <= i) */              \
    X(materials_s, Material, materials_s) /* S's material table (scene index 0) */                 \
    X(materials_t, Material, materials_t) /* T's (index 1); == S's for single-scene renders */     \
    X(edited, uint, edited)               /* edited[m] != 0 iff material m differs in S and T */   \
    X(envmap, float, envmap)              /* the environment map (envmap.h), or 1 float */

// The texture arrays of S and T together (texture.h): TextureView fields `name`, and kernel
// parameters P##name (P = tex_), since a bare `nodes` would clash with the BVH's. Material.tex_*
// index the nodes.
#define MLT_TEXTURE_ARRAYS(X, P)                                                                   \
    X(P##texels, float, textures.texels)    /* 4 floats per texel: linear rgb and a zero pad */    \
    X(P##images, TexImage, textures.images) /* where each image's texels start, and its size */    \
    X(P##nodes, TexNode, textures.nodes)    /* texture trees, children before their parents */

// All of them, under their kernel parameter names, in parameter order.
#define MLT_SCENE_BUFFERS(X) MLT_SCENE_ARRAYS(X) MLT_TEXTURE_ARRAYS(X, tex_)

// A view field: a pointer to the array's elements.
#define MLT_VIEW_FIELD_(name, type, source) const MLT_GLOBAL type* name;

#endif // MLTEDIT_SCENE_BUFFERS_H
