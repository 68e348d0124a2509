// scene_match.h: a complete second scene file as scene T (internal to meshio, used by edit.cpp).
//
// T must differ from S in its materials only. match_scene checks that, then expresses T's
// materials in S's material indices, so that both scenes share one geometry upload and differ
// only in their material tables (types.h: S and T share indices).
#pragma once

#include "meshio/scene_desc.h"

namespace mltedit {

// Scene T: `source` with the materials of `loaded` (the second scene file, loaded in full).
//   - Camera, film resolution, maxdepth, every mesh (positions, normals, uv, indices, flip flag),
//     sphere, area light and light must be equal, floats bitwise; otherwise SceneError saying
//     what differs, at T's directive.
//   - Named materials match by name: each of S's must exist in T (else SceneError); a name only
//     T has and no shape uses is dropped with a warning. Anonymous materials (Material
//     directives, pbrt's default diffuse) match by their order among the anonymous ones.
//   - Every shape must use the matching material (by name, or the same anonymous one).
// The result's warnings are `loaded`'s and those of the matching.
SceneDesc match_scene(const SceneDesc& source, const SceneDesc& loaded);

} // namespace mltedit
