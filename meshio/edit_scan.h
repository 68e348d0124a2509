// edit_scan.h: token-level checks of edit files, before the parser applies them (internal to
// meshio, used by edit.cpp).
//
// The SceneParser that applies an edit accepts every pbrt directive; what makes an *edit* file
// (only MakeNamedMaterial of existing names, Texture, AttributeBegin/End) is checked here first,
// on the raw tokens, so that each refusal points at the directive in the edit file. The parser
// then reads the same text again and does the type and range checks of every parameter.
#pragma once

#include "meshio/params.h"

#include <string>
#include <vector>

namespace mltedit {

// The contents of `path`; throws SceneError "cannot open <what> '<path>'".
std::string read_text(const std::string& path, const char* what);

// True when the text is a complete scene rather than an edit file: it holds WorldBegin and a
// Shape or an Include (which may bring the shapes). A file with only one of WorldBegin and Shape
// is an edit file that breaks the rules, and check_edit_file names the directive - more helpful
// than comparing an empty scene with S. Throws SceneError on a lexical error.
bool is_complete_scene(const std::string& text, const std::string& name);

// Checks that the edit file `text` (named `name`) only holds what an edit file may hold and only
// redefines named materials of `source`. Returns warnings (a material redefined twice, a texture
// of S redefined). Throws SceneError at the offending token.
std::vector<std::string> check_edit_file(const std::string& text, const std::string& name,
                                         const SceneDesc& source);

// Refuses (SceneError at the parameter) a bump, normal or displacement map among a material's
// parameters: it changes the shading geometry, which S and T must share (ALGORITHM.md §2).
void refuse_geometry_maps(const ParamList& params);

// The same for every Material and MakeNamedMaterial of a scene file and the files it includes.
void refuse_geometry_maps_in_scene(const std::string& path);

} // namespace mltedit
