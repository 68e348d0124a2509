// lane_support.h: whether a scene's path tracing can run in float8 lanes
// (kernels/shared/integrator/path_lanes.h), and which of kernels/path_tracer.cl's lane kernels
// it needs.
#pragma once

#include "host/upload/scene_setup.h"

#include <string>

namespace mltedit {

struct LaneSupport {
    bool supported = false;
    bool conductor = false; // the kernel holds the rough conductor's lanes
    // Some material or primitive is shaded by the scalar path sampler, lane by lane
    // (render_pt_lanes_mixed).
    bool fallback = false;
    // Some light is not a triangle area light (or there is an infinite light): every lane's
    // light sample is drawn by sample_light (render_pt_lanes_any).
    bool lights_any = false;
    // "render_pt_lanes", "render_pt_lanes_conductor", "render_pt_lanes_mixed" or
    // "render_pt_lanes_any"; "" when !supported.
    const char* kernel() const;
};

// The lanes need one scene with a light. Untextured diffuse materials, isotropic rough
// conductors (alpha at least MLT_SMOOTH_ALPHA, untextured) on triangles without shading normals
// or with their face's (MLT_PRIM_FLAT_NORMALS) are shaded lane-wide, and so is the sampling of
// triangle area lights. Any other material or shape makes the kernel render_pt_lanes_mixed,
// which shades those vertices by the scalar path sampler lane by lane; any other light,
// render_pt_lanes_any, which also draws every lane's light sample by sample_light. Two-scene
// renders use render_pt's path sampler (the chains).
LaneSupport lane_support(const HostScene& host);

// Whether a render takes the lane kernels (PathTraceOptions::lanes, MltOptions::lanes).
enum class LaneMode { Auto, On, Off };

// The LaneMode of a --lanes value: "auto", "on" or "off"; throws std::invalid_argument on
// anything else (the CLIs check the value first).
LaneMode lane_mode_from(const std::string& value);

// Whether a render with `mode` on a device (`is_cpu`: a CPU device) takes the lanes of a scene
// whose path-tracing lane kernel is `lane_kernel` (DeviceScene::lane_kernel; "": none). Auto
// takes them on CPU devices only: a GPU already runs its work-items in SIMD lanes, and eight
// paths' state per work-item costs it registers (not measured here: no GPU).
bool lanes_chosen(LaneMode mode, bool is_cpu, const std::string& lane_kernel);

// The chains' kernel of kernels/pssmlt.cl for the scenes of path-tracing lane kernel
// `lane_kernel`: render_pt_lanes<suffix> -> mlt_step_lanes<suffix>.
std::string chain_lane_kernel(const std::string& lane_kernel);

// MLT_LANE_CLASS_* of a material: what the lanes shade lane-wide (Material::lane_class).
uint32_t material_lane_class(const Material& m);

} // namespace mltedit
