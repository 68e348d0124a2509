#include "host/upload/scene_setup.h"

#include "host/upload/lane_support.h"

#include "host/cl/device_memory.h"
#include "kernels/shared/core/vecmath.h"
#include "meshio/material_make.h"

#include <fmt/format.h>

#include <cmath>
#include <cstring>

namespace mltedit {

void setup_camera(const CameraDesc& camera, int width, int height, SceneInfo& info) {
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c)
            info.cam_to_world[r * 4 + c] = camera.camera_to_world.m[r][c];
    info.width = (uint)width;
    info.height = (uint)height;
    if (camera.has_screen_window) {
        for (int i = 0; i < 4; ++i)
            info.screen[i] = camera.screen_window[i];
    } else {
        // pbrt: the shorter axis spans [-1, 1], the longer one [-aspect, aspect].
        float aspect = (float)width / (float)height;
        if (aspect > 1) {
            info.screen[0] = -aspect, info.screen[1] = aspect, info.screen[2] = -1,
            info.screen[3] = 1;
        } else {
            info.screen[0] = -1, info.screen[1] = 1;
            info.screen[2] = -1 / aspect, info.screen[3] = 1 / aspect;
        }
    }
    info.tan_half_fov = std::tan(camera.fov_degrees * 0.5f * (float)M_PI / 180.0f);
}

void set_material_tables(const SceneDesc& source, const SceneDesc* target, HostScene& host) {
    host.materials_s = source.materials;
    host.materials_t = target ? target->materials : source.materials;
    if (host.materials_t.size() != host.materials_s.size())
        throw std::runtime_error(fmt::format("{} and {} have different material tables",
                                             source.path, target ? target->path : source.path));
    if (host.materials_s.empty()) {
        // Kernels index material 0 only through primitives; an empty scene still needs a buffer.
        const Material grey = diffuse_material(make_float3(0.5f, 0.5f, 0.5f));
        host.materials_s.push_back(grey);
        host.materials_t.push_back(grey);
    }
    // Before the comparison: textured materials must name merged nodes (texture_table.h).
    host.textures = merge_textures(source, target, host.materials_s, host.materials_t);
    // A function of the other fields, so it leaves the comparison below as it was.
    for (auto* table : {&host.materials_s, &host.materials_t})
        for (Material& m : *table)
            m.lane_class = material_lane_class(m);
    host.edited.assign(host.materials_s.size(), 0u);
    for (size_t i = 0; i < host.edited.size(); ++i)
        host.edited[i] =
            std::memcmp(&host.materials_s[i], &host.materials_t[i], sizeof(Material)) != 0;
}

HostScene prepare_scene(const SceneDesc& source, const SceneDesc* target,
                        const SceneOverrides& overrides) {
    HostScene host;
    const long long width = overrides.width > 0 ? overrides.width : source.width;
    const long long height = overrides.height > 0 ? overrides.height : source.height;
    // The kernels index pixels with 32-bit integers (and the chains splat to pixel * 3): refused
    // here, before the geometry is built, rather than wrapping around (issue 13).
    constexpr long long kMaxPixels = (1ll << 31) / 3;
    if (width * height > kMaxPixels)
        throw std::runtime_error(fmt::format(
            "{}: the image of {}x{} has {} pixels; mltedit renders at most {} (e.g. 26754x26754)",
            source.path, width, height, width * height, kMaxPixels));
    if (source.meshes.empty() && source.spheres.empty())
        throw SceneError(
            SourceLoc{source.path, 0, 0},
            "the scene has no shapes: nothing to render (expected at least one Shape)");
    host.geometry = build_geometry(source);
    set_material_tables(source, target, host);

    SceneInfo& info = host.info;
    info = SceneInfo{};
    setup_camera(source.camera, (int)width, (int)height, info);
    info.max_depth = (uint)(overrides.max_depth >= 0 ? overrides.max_depth : source.max_depth);
    info.num_scenes = target ? 2u : 1u;

    float3 lo = host.geometry.bounds_min, hi = host.geometry.bounds_max;
    if (host.geometry.prims.empty()) lo = hi = make_float3(0, 0, 0);
    float3 c = (lo + hi) * 0.5f;
    info.scene_center[0] = c.x, info.scene_center[1] = c.y, info.scene_center[2] = c.z;
    info.scene_radius = std::fmax(length(hi - c), 1e-3f);

    build_light_table(source, host);
    info.num_prims = (uint)host.geometry.prims.size();
    info.num_nodes = (uint)host.geometry.nodes.size();
    info.num_lights = (uint)host.lights.size();
    return host;
}

namespace {

template <class T> cl::Buffer make_buffer(Device& device, const std::vector<T>& v, size_t& bytes) {
    // OpenCL has no zero-sized buffers: an empty array becomes one zeroed element.
    std::vector<T> one(1);
    const std::vector<T>& data = v.empty() ? one : v;
    size_t size = data.size() * sizeof(T);
    bytes += size;
    try {
        return cl::Buffer(device.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, size,
                          const_cast<T*>(data.data()));
    } catch (const cl::Error& e) {
        throw OpenClError(fmt::format("{}: cannot allocate {} bytes of scene data: {}",
                                      device.description(), size, cl_error_name(e.err())));
    }
}

} // namespace

DeviceScene upload_scene(Device& device, const HostScene& host) {
    DeviceScene d;
    d.info = host.info;
    std::vector<BufferNeed> needs;
#define MLT_NEED_(name, type, source)                                                              \
    needs.push_back({"the scene's " #name, std::max<size_t>(host.source.size(), 1) * sizeof(type)});
    MLT_SCENE_BUFFERS(MLT_NEED_)
#undef MLT_NEED_
    check_device_memory(device, fmt::format("the scene ({} primitives)", host.geometry.prims.size()),
                        needs, "a smaller scene");
#define MLT_UPLOAD_(name, type, source) d.name = make_buffer<type>(device, host.source, d.bytes);
    MLT_SCENE_BUFFERS(MLT_UPLOAD_)
#undef MLT_UPLOAD_
    d.lane_kernel = lane_support(host).kernel();
    return d;
}

void upload_material_tables(Device& device, const HostScene& host, DeviceScene& scene) {
    // The entries set_material_tables fills, by their host source; the rest stay on the device.
    auto is_material_table = [](const char* source) {
        const std::string s = source;
        return s.rfind("materials_", 0) == 0 || s == "edited" || s.rfind("textures.", 0) == 0;
    };
    std::vector<BufferNeed> needs;
#define MLT_NEED_(name, type, source)                                                              \
    if (is_material_table(#source))                                                                \
        needs.push_back(                                                                           \
            {"the scene's " #name, std::max<size_t>(host.source.size(), 1) * sizeof(type)});
    MLT_SCENE_BUFFERS(MLT_NEED_)
#undef MLT_NEED_
    check_device_memory(device, "the edited materials and textures", needs, "a smaller scene");
    size_t unused = 0;
#define MLT_UPLOAD_(name, type, source)                                                            \
    if (is_material_table(#source)) scene.name = make_buffer<type>(device, host.source, unused);
    MLT_SCENE_BUFFERS(MLT_UPLOAD_)
#undef MLT_UPLOAD_
    scene.lane_kernel = lane_support(host).kernel();
}

void set_scene_args(KernelArgs& args, const DeviceScene& scene) {
    args.value(scene.info);
#define MLT_SET_ARG_(name, type, source) args.buffer<type>(scene.name);
    MLT_SCENE_BUFFERS(MLT_SET_ARG_)
#undef MLT_SET_ARG_
}

} // namespace mltedit
