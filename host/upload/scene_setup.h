// scene_setup.h: a loaded SceneDesc becomes the arrays the kernels read (host side), and those
// arrays become device buffers.
//
// Data flows one way: SceneDesc (meshio) -> HostScene (geometry, BVH, lights, material tables)
// -> DeviceScene (cl::Buffers) -> kernels.
#pragma once

#include "host/cl/device.h"
#include "host/upload/geometry.h"
#include "host/cl/kernel_args.h"
#include "host/upload/texture_table.h"
#include "kernels/shared/geometry/scene_buffers.h"
#include "meshio/scene_desc.h"

#include <cstdint>
#include <string>
#include <vector>

namespace mltedit {

// Command-line overrides of what the scene file says; 0 keeps the scene's value.
struct SceneOverrides {
    int width = 0, height = 0;
    int max_depth = -1; // -1 keeps the scene's maxdepth
};

struct HostScene {
    SceneInfo info{};
    SceneGeometry geometry;
    std::vector<Light> lights;
    std::vector<float> light_cdf;
    std::vector<Material> materials_s;
    std::vector<Material> materials_t; // == materials_s for single-scene rendering
    std::vector<uint32_t> edited;      // per material: 1 iff S and T differ
    std::vector<float>
        envmap; // the infinite light's map (host/upload/envmap_distribution.h), or empty
    TextureBuffers textures; // S's and T's textures (host/upload/texture_table.h)
};

// Builds geometry, BVH, the light table (selection by power) and the camera. `target` may be null
// (single scene: T = S); if given it must have the same number of materials as `source`.
HostScene prepare_scene(const SceneDesc& source, const SceneDesc* target,
                        const SceneOverrides& overrides);

// S's and T's material tables, their merged textures and the edited flags (T = S when target is
// null); prepare_scene's, and a session's after each edit: geometry, BVH, lights and camera do
// not depend on them (an edit changes materials and textures only).
void set_material_tables(const SceneDesc& source, const SceneDesc* target, HostScene& host);

// The light table: one entry per emitting primitive with non-zero radiance, plus the point,
// spot, distant and infinite lights; select_prob proportional to power. Fills
// geometry.prims[i].light, and the environment map buffer when the infinite light has a map.
void build_light_table(const SceneDesc& scene, HostScene& host);

// Camera fields of SceneInfo from the scene's camera and the final resolution.
void setup_camera(const CameraDesc& camera, int width, int height, SceneInfo& info);

// The scene on the device: its SceneInfo and one buffer per MLT_SCENE_BUFFERS entry
// (kernels/shared/geometry/scene_buffers.h), under the entry's kernel parameter name.
struct DeviceScene {
    SceneInfo info{};
#define MLT_DEVICE_BUFFER_(name, type, source) cl::Buffer name;
    MLT_SCENE_BUFFERS(MLT_DEVICE_BUFFER_)
#undef MLT_DEVICE_BUFFER_
    size_t bytes = 0; // device memory held by the buffers
    // The path tracer's lane kernel for this scene (host/upload/lane_support.h), or "" for
    // render_pt; set by upload_scene and upload_material_tables, whose materials decide it.
    std::string lane_kernel;
};

DeviceScene upload_scene(Device& device, const HostScene& host);

// Replaces the device buffers that set_material_tables fills (materials_s, materials_t, edited,
// the texture arrays); the geometry's buffers stay as they are. scene.bytes is not updated.
void upload_material_tables(Device& device, const HostScene& host, DeviceScene& scene);

// Sets a kernel's scene arguments (MLT_SCENE_KERNEL_ARGS in kernels/shared/geometry/scene_view.h:
// the info, then MLT_SCENE_BUFFERS) as the next ones of `args` (KernelArgs::scene); the kernel's
// own arguments follow.
void set_scene_args(KernelArgs& args, const DeviceScene& scene);

} // namespace mltedit
