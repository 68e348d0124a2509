// scene_desc.h: the scene as the pbrt reader hands it to the host, everything in world space.
//
// Data flows one way (STYLE.md): meshio (this) -> host upload (BVH, light table) -> kernels.
// Materials are already resolved into the shared Material struct, so "is material X edited?" is a
// bytewise comparison of two Material values (ALGORITHM.md §1: a material is edited when its
// definition differs in T).
#pragma once

#include "kernels/shared/core/types.h"

#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace mltedit {

// Where a directive or value came from; 1-based line and column.
struct SourceLoc {
    std::string file;
    int line = 0;
    int column = 0;
    std::string str() const; // "file:line:column"
};

// Any error in a scene, mesh or edit file. what() reads "file:line:column: error: message".
class SceneError : public std::runtime_error {
  public:
    SceneError(const SourceLoc& loc, const std::string& message);
    SourceLoc loc;
};

// 4x4 affine transform, row-major: p' = m * (p, 1).
struct Transform {
    float m[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
};

struct TriangleMeshDesc {
    std::vector<float3> p;         // world-space positions
    std::vector<float3> n;         // world-space shading normals (empty or one per vertex)
    std::vector<float2> uv;        // empty or one per vertex
    std::vector<uint32_t> indices; // three per triangle, validated < p.size()
    int material = -1;             // index into SceneDesc::materials
    int area_light = -1;           // index into SceneDesc::area_lights, or -1
    bool flip_normals = false;     // ReverseOrientation xor the transform swaps handedness
    SourceLoc loc;
};

struct SphereDesc {
    float3 center{0, 0, 0}; // world space
    float radius = 1;       // world space (the transform's uniform scale applied)
    int material = -1;
    int area_light = -1;
    bool flip_normals = false;
    SourceLoc loc;
};

// AreaLightSource "diffuse" in force when a shape was declared.
struct AreaLightDesc {
    float3 L{1, 1, 1}; // radiance with "scale" applied
    bool twosided = false;
    SourceLoc loc;
};

// The image of LightSource "infinite" "string filename": linear RGB (PNGs decoded from sRGB),
// clamped to >= 0, row-major from the top-left. pbrt-v4 maps a square image with its equal-area
// octahedral mapping; pbrt-v3's lat-long images (phi = 2 pi u, theta = pi v from +z) are the
// other kind (meshio/envmap_image.h decides which).
struct EnvironmentMap {
    enum Mapping { EqualArea, LatLong } mapping = EqualArea;
    int width = 0, height = 0;
    std::vector<float> rgb; // 3 * width * height
    std::string path;
};

// LightSource: point, spot, distant, infinite (constant or an environment map).
struct LightDesc {
    enum Type { Point, Distant, Infinite, Spot } type = Point;
    float3 L{1, 1, 1};         // point, spot: intensity I; distant, infinite: radiance L (the
                               // map's multiplier with a map); scale (and power) applied
    float3 position{0, 0, 0};  // point, spot: world-space position (from, under the CTM)
    float3 direction{0, 0, 1}; // distant: unit world-space direction *towards* the light; spot:
                               // unit world-space axis of the cone (from -> to)
    float cos_inner = 1;       // spot: cos(coneangle - conedelta): full intensity inside
    float cos_outer = 1;       // spot: cos(coneangle): no light outside
    std::shared_ptr<const EnvironmentMap> map; // infinite: the map, or null for constant L
    Transform light_to_world; // infinite with a map: the CTM's rotation (unit scale, no shift)
    SourceLoc loc;
};

struct CameraDesc {
    Transform camera_to_world; // inverse of the CTM at the Camera directive
    float fov_degrees = 90;    // along the shorter image axis, as pbrt
    bool has_screen_window = false;
    float screen_window[4] = {-1, 1, -1, 1}; // xmin xmax ymin ymax (when given)
    SourceLoc loc;
};

// An image of an imagemap texture, linear rgb (8-bit files decoded from their encoding; a float
// texture's image holds the mean of the channels in all three).
struct TextureImage {
    int width = 0, height = 0;
    std::vector<float> rgb; // 3 * width * height, row-major from the top-left
    std::string path;
};

// Textures by name; pbrt-v4 keeps float and spectrum textures in separate namespaces. Constant
// textures are also kept by value (materials bake them in); every texture is a node of `nodes`,
// which a Material's tex_* fields index (1-based). Nodes are only appended, so materials defined
// before a texture is redefined (an edit) keep the node they were made with.
struct TextureTable {
    std::map<std::string, float> floats;                     // constant float textures
    std::map<std::string, float3> spectra;                   // constant spectrum textures
    std::map<std::string, uint> float_nodes, spectrum_nodes; // every texture -> index in nodes
    std::map<std::string, SourceLoc> locs; // "float:name" / "spectrum:name" -> definition
    std::vector<TexNode> nodes;            // TexNode.image indexes images
    std::vector<std::shared_ptr<const TextureImage>> images;
};

struct SceneDesc {
    std::string path; // the scene file as given
    CameraDesc camera;
    int width = 1280, height = 720; // Film xresolution, yresolution (pbrt-v4 defaults)
    std::string film_filename;
    int spp = 16;      // Sampler pixelsamples
    int max_depth = 5; // Integrator maxdepth (scattering events)
    std::string integrator = "path";

    std::vector<Material> materials;            // resolved; index = material id
    std::vector<std::string> material_names;    // parallel to materials; "" for anonymous ones
    std::vector<SourceLoc> material_locs;       // where each was defined
    std::map<std::string, int> named_materials; // MakeNamedMaterial name -> index
    // Kept after loading so that an edit file may use S's textures in its new materials.
    TextureTable textures;

    std::vector<TriangleMeshDesc> meshes;
    std::vector<SphereDesc> spheres;
    std::vector<AreaLightDesc> area_lights;
    std::vector<LightDesc> lights;

    std::vector<std::string> warnings; // "file:line:column: warning: ..." (printed by the CLI)
};

struct LoadOptions {
    // Substitute a grey diffuse material for unsupported materials (and skip unsupported shapes)
    // with a warning instead of failing.
    bool lenient = false;
};

// Parses a pbrt-v4 scene file (pbrt-v3 names accepted). Throws SceneError.
SceneDesc load_scene(const std::string& path, const LoadOptions& options = {});

// Parses scene text from memory; `name` is used in error locations and relative paths resolve
// against `base_dir`. Throws SceneError.
SceneDesc load_scene_from_string(const std::string& text, const std::string& name,
                                 const std::string& base_dir, const LoadOptions& options = {});

} // namespace mltedit
