// mesh_loader.h: triangle meshes from PLY (binary and ASCII) and OBJ files, read with OpenMesh.
//
// OpenMesh's readers hand vertices and faces to an importer; ours keeps them as a plain polygon
// soup (no half-edge topology), so non-manifold or duplicated faces, which a half-edge mesh
// would split or reject, arrive exactly as the file has them. Polygons are fan-triangulated.
// The result is in the file's own coordinates; the parser applies the scene transform.
#pragma once

#include "meshio/scene_desc.h"

#include <string>
#include <vector>

namespace mltedit {

struct MeshData {
    std::vector<float3> p;
    std::vector<float3> n;         // empty, or one per vertex
    std::vector<float2> uv;        // empty, or one per vertex
    std::vector<uint32_t> indices; // three per triangle, all < p.size()
    size_t polygons = 0;           // faces in the file (before triangulation)
};

// Reads a .ply or .obj file. `where` (the Shape directive) locates errors: a missing or
// unreadable file, an index out of range, a file with no triangles. Throws SceneError.
MeshData load_mesh_file(const std::string& path, const SourceLoc& where);

} // namespace mltedit
