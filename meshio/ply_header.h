// ply_header.h: a check of a PLY file's header before OpenMesh reads it.
//
// OpenMesh trusts the header: without an `end_header` line its reader loops forever printing
// "Unsupported entry type" (1.5 GB of it in 2 minutes), and a file cut after `element vertex N`
// makes it reserve for N vertices until std::bad_alloc (issue 13). This reads the header itself
// (at most kMaxPlyHeader bytes), and refuses, with the file and the Shape's location, a header
// that does not end, a malformed element or property line, and element counts that the rest of
// the file is too short to hold (each element needs at least its scalar properties' bytes, or two
// characters per property in ASCII; a list at least its count). It does not parse the body.
#pragma once

#include "meshio/scene_desc.h"

#include <cstddef>
#include <string>

namespace mltedit {

constexpr size_t kMaxPlyHeader = 1 << 16;

// Throws SceneError at `where` naming `path` and what is wrong.
void check_ply_header(const std::string& path, const SourceLoc& where);

} // namespace mltedit
