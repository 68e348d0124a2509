#include "host/upload/lane_support.h"

namespace mltedit {

const char* LaneSupport::kernel() const {
    if (!supported) return "";
    if (lights_any) return "render_pt_lanes_any";
    if (fallback) return "render_pt_lanes_mixed";
    return conductor ? "render_pt_lanes_conductor" : "render_pt_lanes";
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
        const bool flat = p.kind == MLT_PRIM_TRIANGLE &&
                          (!(p.flags & MLT_PRIM_HAS_NORMALS) || (p.flags & MLT_PRIM_FLAT_NORMALS));
        if (!flat) {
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
