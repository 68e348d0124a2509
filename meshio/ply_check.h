// ply_check.h: a check of a PLY file, header and body, before OpenMesh reads it.
//
// OpenMesh trusts what it reads: without an `end_header` line its reader loops forever printing
// "Unsupported entry type" (1.5 GB of it in 2 minutes); a file cut after `element vertex N` makes
// it reserve for N vertices until std::bad_alloc (issue 13); and a face list count it misreads
// ("0-1", found by tests/fuzz) becomes a 2 GiB allocation. This reads the header itself (at most
// kMaxPlyHeader bytes), then walks the body once, element by element, without keeping it:
// - the header: every line whole, word by word; a header that does not end, a malformed element
//   or property line, element counts that the rest of the file is too short to hold;
// - the body: in ASCII, every value a number and every list count a non-negative integer in its
//   type's range; in binary, every list count non-negative; in both, every list no longer than
//   what is left of the file. So nothing OpenMesh reserves can exceed the file's own size.
// The walk reads the body once more than OpenMesh does; a mesh of 10^6 triangles costs tens of
// milliseconds, small beside the reader's own time.
#pragma once

#include "meshio/scene_desc.h"

#include <cstddef>
#include <string>

namespace mltedit {

constexpr size_t kMaxPlyHeader = 1 << 16;

// Throws SceneError at `where` naming `path`, the header line or body line (ASCII) or element
// (binary), and what was expected.
void check_ply_file(const std::string& path, const SourceLoc& where);

} // namespace mltedit
