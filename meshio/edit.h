// edit.h: turning scene S into scene T (ALGORITHM.md §1: same geometry, lights and camera; only
// materials and their textures differ).
//
// An edit comes in one of two forms, told apart by content:
//   - an *edit file*: only MakeNamedMaterial and Texture directives (pbrt syntax; AttributeBegin /
//     AttributeEnd and comments allowed). Every MakeNamedMaterial redefines a named material of S
//     in place - same index, so S and T share material indices. Textures it uses may be defined
//     in the edit file or in S.
//   - a *complete second scene file* (it holds WorldBegin and a Shape or an Include; an edit
//     file may hold neither): loaded in full, checked to have
//     S's camera, film size, maxdepth, geometry and lights exactly (bitwise-equal floats: the
//     renderer traces S's geometry for both scenes, so any difference would be silently lost),
//     and its materials matched to S's by name.
// Edits of bump, normal or displacement maps change the geometry and are refused (§2).
#pragma once

#include "meshio/scene_desc.h"

#include <string>
#include <vector>

namespace mltedit {

// Scene T: a copy of `source` with the edit applied. `edit_path` is either an edit file or a
// complete second scene file (see above). T keeps S's path, geometry and settings; its warnings
// are only those of the edit (S's own are not repeated). Throws SceneError.
SceneDesc apply_edit(const SceneDesc& source, const std::string& edit_path,
                     const LoadOptions& options = {});

// Names of the materials whose definitions differ between S and T (bytewise Material
// comparison; textures compared by content, as S and T number their texture nodes apart), in
// index order; anonymous materials as "#<index>". Throws std::invalid_argument
// when the two material tables differ in size (then T was not made from S).
std::vector<std::string> edited_material_names(const SceneDesc& s, const SceneDesc& t);

} // namespace mltedit
