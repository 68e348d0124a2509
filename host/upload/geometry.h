// geometry.h: the scene's shapes flattened into the arrays the kernels traverse.
//
// Meshes and spheres of a SceneDesc become one Vertex array, one Sphere array and one Primitive
// array in BVH leaf order, with the BVH over them. Light indices are not known here: every
// Primitive.light is -1, and prim_area_light says, per primitive in the final order, which
// SceneDesc::area_lights entry its shape carries (or -1), for the light table to fill them in.
#pragma once

#include "meshio/scene_desc.h"

#include <vector>

namespace mltedit {

struct SceneGeometry {
    std::vector<Vertex> vertices;
    std::vector<Primitive> prims; // in BVH leaf order
    std::vector<Sphere> spheres;
    std::vector<Bvh8Node> nodes; // the 4-wide BVH; its leaves index packs (host/upload/bvh8.h)
    std::vector<TriPack> packs;  // the leaves' primitives, four to a pack (host/upload/tri_packs.h)
    std::vector<int> prim_area_light;                // parallel to prims
    float3 bounds_min{0, 0, 0}, bounds_max{0, 0, 0}; // of all shapes; zero for an empty scene
};

// Throws SceneError (at the shape's location) for a shape without a material or with a
// non-finite position or radius.
SceneGeometry build_geometry(const SceneDesc& scene);

} // namespace mltedit
