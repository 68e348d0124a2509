// scene_view.h: the device arrays of one scene, bundled so that functions take one argument.
// Built by each kernel from its arguments; never stored in a buffer. The arrays are listed once,
// in scene_buffers.h; everything here expands that list.
#ifndef MLTEDIT_SCENE_VIEW_H
#define MLTEDIT_SCENE_VIEW_H

#include "kernels/shared/geometry/scene_buffers.h"
#include "kernels/shared/bsdf/texture.h"
#include "kernels/shared/core/types.h"

// MLT_SCENE_ARRAYS as fields (materials_s and materials_t: the material tables of S and T; in
// single-scene mode both point at the same table), then the textures of S and T together.
typedef struct {
    SceneInfo info;
    MLT_SCENE_ARRAYS(MLT_VIEW_FIELD_)
    TextureView tex;
} SceneView;

// The single-scene view of scene r of `sc` (0: S, 1: T): r's materials in both slots and
// num_scenes = 1, for kernels that trace each scene on its own (kernels/rjn16.cl).
MLT_FN SceneView scene_view_single(SceneView sc, uint r) {
    sc.info.num_scenes = 1u;
    const MLT_GLOBAL Material* materials = r == 0u ? sc.materials_s : sc.materials_t;
    sc.materials_s = materials;
    sc.materials_t = materials;
    return sc;
}

#ifdef __OPENCL_C_VERSION__
#define MLT_SCENE_PARAM_(name, type, source) , __global const type* name
#define MLT_SCENE_ARG_(name, type, source) , name
#define MLT_VIEW_SET_(name, type, source) sc.name = name;
#define MLT_VIEW_SET_TEX_(name, type, source) sc.tex.name = tex_##name;

// Every kernel that traces paths takes the scene as these arguments: the SceneInfo, then
// MLT_SCENE_BUFFERS in their order. The host sets them with set_scene_args
// (host/upload/scene_setup.h), which expands the same table.
#define MLT_SCENE_KERNEL_ARGS SceneInfo info MLT_SCENE_BUFFERS(MLT_SCENE_PARAM_)

MLT_FN SceneView scene_view_make(MLT_SCENE_KERNEL_ARGS) {
    SceneView sc;
    sc.info = info;
    MLT_SCENE_ARRAYS(MLT_VIEW_SET_)
    MLT_TEXTURE_ARRAYS(MLT_VIEW_SET_TEX_, )
    return sc;
}

// The SceneView of a kernel's MLT_SCENE_KERNEL_ARGS.
#define MLT_SCENE_VIEW() scene_view_make(info MLT_SCENE_BUFFERS(MLT_SCENE_ARG_))
#endif

#endif // MLTEDIT_SCENE_VIEW_H
