#include "host/upload/lane_support.h"

#include <stdexcept>
#include <string>

namespace mltedit {

const char* LaneSupport::kernel() const {
    if (!supported) return "";
    if (lights_any) return "render_pt_lanes_any";
    if (fallback) return "render_pt_lanes_mixed";
    return conductor ? "render_pt_lanes_conductor" : "render_pt_lanes";
}

LaneMode lane_mode_from(const std::string& value) {
    if (value == "auto") return LaneMode::Auto;
    if (value == "on") return LaneMode::On;
    if (value == "off") return LaneMode::Off;
    throw std::invalid_argument("--lanes: expected auto, on or off, got \"" + value + "\"");
}

bool lanes_chosen(LaneMode mode, bool is_cpu, const std::string& lane_kernel) {
    return !lane_kernel.empty() && (mode == LaneMode::On || (mode == LaneMode::Auto && is_cpu));
}

std::string chain_lane_kernel(const std::string& lane_kernel) {
    const std::string pt = "render_pt";
    if (lane_kernel.compare(0, pt.size(), pt) != 0)
        throw std::logic_error("chain_lane_kernel: not a path-tracing lane kernel: " + lane_kernel);
    return "mlt_step" + lane_kernel.substr(pt.size());
}

uint32_t material_lane_class(const Material& m) {
    if (m.type == MLT_MAT_DIFFUSE && m.tex_reflectance == 0) return MLT_LANE_CLASS_DIFFUSE;
    if (m.type == MLT_MAT_CONDUCTOR && m.tex_alpha_x == 0 && m.tex_alpha_y == 0 &&
        m.alpha_x == m.alpha_y && m.alpha_x >= MLT_SMOOTH_ALPHA)
        return MLT_LANE_CLASS_CONDUCTOR;
    return MLT_LANE_CLASS_NONE;
}

LaneSupport lane_support(const HostScene& host) {
    LaneSupport s;
    if (host.info.num_scenes != 1u || host.info.num_lights == 0u) return s;
    s.lights_any = host.info.infinite_light >= 0;
    for (const Light& l : host.lights)
        s.lights_any |= l.type != MLT_LIGHT_AREA || l.shape != MLT_AREA_TRIANGLE;
    for (const Material& m : host.materials_s) {
        const uint32_t c = material_lane_class(m);
        s.conductor |= c == MLT_LANE_CLASS_CONDUCTOR;
        s.fallback |= c == MLT_LANE_CLASS_NONE;
    }
    for (const Primitive& p : host.geometry.prims) {
        if (!MLT_PRIM_LANE_FLAT(p.kind, p.flags)) {
            s.fallback = true;
            break;
        }
    }
    // Lights other than triangles are sampled by the kernel with the fallback.
    s.fallback |= s.lights_any;
    // The mixed kernels hold the conductor's lanes whatever the materials are.
    if (s.fallback) s.conductor = true;
    s.supported = true;
    return s;
}

} // namespace mltedit
