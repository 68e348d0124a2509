// light_table.cpp: the light array and its selection distribution.
//
// Lights are chosen for next-event estimation in proportion to their power (pbrt's "power" light
// sampler): area lights pi * area * Y(L) (twice for two-sided), point lights 4 pi Y(I), spot
// lights 2 pi Y(I) ((1 - cos_inner) + (cos_inner - cos_outer) / 2) (pbrt-v4's SpotLight::Phi),
// distant lights pi r^2 Y(L) and the infinite light 4 pi * pi r^2 Y(L) (Y(L) times the map's mean
// luminance with a map), with r the scene's bounding radius.
// Emitters of zero radiance are left out, so they are never selected and never hit as lights.
#include "host/upload/scene_setup.h"

#include "host/upload/envmap_distribution.h"

#include "kernels/shared/core/vecmath.h"

#include <cmath>
#include <stdexcept>

namespace mltedit {
namespace {

float triangle_area(const SceneGeometry& g, const Primitive& p) {
    float3 a = load_float3_private(g.vertices[p.v0].p);
    float3 b = load_float3_private(g.vertices[p.v1].p);
    float3 c = load_float3_private(g.vertices[p.v2].p);
    return 0.5f * length(cross(b - a, c - a));
}

void set_rgb(float* dst, float3 v) {
    dst[0] = v.x, dst[1] = v.y, dst[2] = v.z;
}

// A triangle light's p0, edges and unit geometric normal, oriented as surface_at_triangle orients
// it (types.h, MLT_AREA_TRIANGLE). With shading normals ng is turned to the side of the
// interpolated normal; that interpolation is linear, so its side is every vertex normal's side
// when they all agree. They must agree clearly (|cos| > 10^-3 for each nonzero normal, none
// zero), so that the kernel's float interpolation cannot land on the other side: otherwise the
// triangle is oriented per point (MLT_AREA_TRIANGLE_PER_POINT).
void set_triangle_shape(const SceneGeometry& g, const Primitive& p, Light& light) {
    const Vertex* v[3] = {&g.vertices[p.v0], &g.vertices[p.v1], &g.vertices[p.v2]};
    const float3 p0 = load_float3_private(v[0]->p);
    const float3 e1 = load_float3_private(v[1]->p) - p0, e2 = load_float3_private(v[2]->p) - p0;
    float3 ng = normalize(cross(e1, e2));
    if (p.flags & MLT_PRIM_FLIP_NORMAL) ng = -ng;
    light.shape = MLT_AREA_TRIANGLE;
    if (p.flags & MLT_PRIM_HAS_NORMALS) {
        int above = 0, below = 0;
        for (const Vertex* vi : v) {
            const float3 n = load_float3_private(vi->n);
            const float len = length(n), c = len > 0 ? dot(ng, n) / len : 0.0f;
            above += c > 1e-3f;
            below += c < -1e-3f;
        }
        if (below == 3) ng = -ng;
        else if (above != 3) light.shape = MLT_AREA_TRIANGLE_PER_POINT;
    }
    set_rgb(light.pos_dir, p0);
    set_rgb(light.edge1, e1);
    set_rgb(light.edge2, e2);
    set_rgb(light.axis, ng);
}

} // namespace

void build_light_table(const SceneDesc& scene, HostScene& host) {
    SceneGeometry& g = host.geometry;
    const float r = host.info.scene_radius;
    std::vector<double> power;
    host.lights.clear();

    for (size_t i = 0; i < g.prims.size(); ++i) {
        g.prims[i].light = -1;
        int al = g.prim_area_light[i];
        if (al < 0) continue;
        const AreaLightDesc& desc = scene.area_lights.at(al);
        float y = luminance(desc.L);
        Light light{};
        light.type = MLT_LIGHT_AREA;
        light.prim = (uint)i;
        light.twosided = desc.twosided ? 1u : 0u;
        const Primitive& p = g.prims[i];
        if (p.kind == MLT_PRIM_SPHERE) {
            float rad = g.spheres[p.v0].radius;
            light.area = 4.0f * (float)M_PI * rad * rad;
            light.shape = MLT_AREA_SPHERE;
        } else {
            light.area = triangle_area(g, p);
            set_triangle_shape(g, p, light);
        }
        if (!(y > 0) || !(light.area > 0)) continue;
        set_rgb(light.L, desc.L);
        g.prims[i].light = (int)host.lights.size();
        host.lights.push_back(light);
        power.push_back(M_PI * light.area * y * (desc.twosided ? 2.0 : 1.0));
    }

    host.info.infinite_light = -1;
    host.envmap.clear();
    for (const LightDesc& desc : scene.lights) {
        float y = luminance(desc.L);
        double map_mean = desc.map ? envmap_mean_luminance(*desc.map) : 1.0;
        if (!(y > 0) || !(map_mean > 0)) continue;
        Light light{};
        set_rgb(light.L, desc.L);
        double phi = 0;
        switch (desc.type) {
        case LightDesc::Point:
            light.type = MLT_LIGHT_POINT;
            set_rgb(light.pos_dir, desc.position);
            phi = 4 * M_PI * y;
            break;
        case LightDesc::Distant:
            light.type = MLT_LIGHT_DISTANT;
            set_rgb(light.pos_dir, normalize(desc.direction));
            phi = M_PI * r * r * y;
            break;
        case LightDesc::Spot:
            light.type = MLT_LIGHT_SPOT;
            set_rgb(light.pos_dir, desc.position);
            set_rgb(light.axis, normalize(desc.direction));
            light.cos_inner = desc.cos_inner;
            light.cos_outer = desc.cos_outer;
            phi = 2 * M_PI * y *
                  ((1 - desc.cos_inner) + (double(desc.cos_inner) - desc.cos_outer) / 2);
            break;
        case LightDesc::Infinite:
            if (host.info.infinite_light >= 0)
                throw SceneError(desc.loc, "only one infinite light is supported");
            light.type = MLT_LIGHT_INFINITE;
            host.info.infinite_light = (int)host.lights.size();
            if (desc.map) {
                light.envmap = 1u;
                host.envmap = build_envmap_buffer(*desc.map, desc.light_to_world);
            }
            phi = 4 * M_PI * M_PI * r * r * y * map_mean;
            break;
        }
        host.lights.push_back(light);
        power.push_back(phi);
    }

    // The cdf in float, and each light's probability as the float difference the kernel's
    // selection actually realises.
    double total = 0;
    for (double p : power)
        total += p;
    host.light_cdf.assign(host.lights.size(), 0.0f);
    double acc = 0;
    for (size_t i = 0; i < host.lights.size(); ++i) {
        acc += power[i];
        host.light_cdf[i] = i + 1 == host.lights.size() ? 1.0f : (float)(acc / total);
    }
    for (size_t i = 0; i < host.lights.size(); ++i)
        host.lights[i].select_prob = host.light_cdf[i] - (i ? host.light_cdf[i - 1] : 0.0f);
}

} // namespace mltedit
