// path_vertex.h: the BSDFs at a path vertex in one or two scenes, resolved once and shared by the
// vertex's next-event estimation and BSDF sampling (path_sampler.h).
//
// A mix stands for one of its materials, chosen by a hash of the hit (bsdf_mix.h); the two scenes
// resolve their own tables with the same numbers. Textured parameters then take their values at
// the hit's uv (texture.h), each scene from its own material. Unedited surfaces are identical in
// S and T, textures included, so they are resolved and evaluated once (ALGORITHM.md §2).
#ifndef MLTEDIT_PATH_VERTEX_H
#define MLTEDIT_PATH_VERTEX_H

#include "kernels/shared/bsdf/bsdf.h"
#include "kernels/shared/bsdf/bsdf_mix.h"
#include "kernels/shared/integrator/path_state.h"
#include "kernels/shared/geometry/scene_view.h"
#include "kernels/shared/geometry/surface.h"

typedef struct {
    Material mat[MLT_MAX_SCENES]; // each scene's material here: mix resolved, textures applied
    int nondelta[MLT_MAX_SCENES]; // bsdf_has_nondelta(&mat[s])
    int same;                     // mat[1] is mat[0]: evaluate once, copy the results
} PathVertex;

MLT_FN Material path_material(const SceneView* sc, uint scene, uint id) {
    return scene == 0u ? sc->materials_s[id] : sc->materials_t[id];
}

// The materials of both scenes for material index `material` at sp, seen along wo_world.
MLT_FN void path_resolve_materials(const SceneView* sc, uint ns, uint material,
                                   const SurfacePoint* sp, float3 wo_world, PathVertex* v) {
    const uint id_s = material_resolve(sc->materials_s, material, sp->p, wo_world);
    v->mat[0] = path_material(sc, 0u, id_s);
    // A material that is not a mix resolves to itself (id_s == material) in both scenes.
    v->same = ns == 1u || (id_s == material && sc->edited[id_s] == 0u);
    if (!v->same) {
        const uint id_t = material_resolve(sc->materials_t, material, sp->p, wo_world);
        v->same = id_t == id_s && sc->edited[id_s] == 0u;
        v->mat[1] = v->same ? v->mat[0] : path_material(sc, 1u, id_t);
    } else {
        v->mat[1] = v->mat[0];
    }
    material_apply_textures(&v->mat[0], &sc->tex, sp->uv);
    if (v->same)
        v->mat[1] = v->mat[0];
    else
        material_apply_textures(&v->mat[1], &sc->tex, sp->uv);
    v->nondelta[0] = bsdf_has_nondelta(&v->mat[0]);
    v->nondelta[1] = v->same ? v->nondelta[0] : bsdf_has_nondelta(&v->mat[1]);
}

#endif // MLTEDIT_PATH_VERTEX_H
