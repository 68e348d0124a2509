// texture.h: pbrt-v4 textures evaluated at a surface's uv, on the host (tests) and the device.
//
// All images of a scene share one texel buffer (4 floats per texel: linear rgb and a zero pad),
// described by a TexImage table; textures are a table of TexNode (types.h) whose children precede
// them. The classes follow pbrt-v4 (textures.cpp):
//   imagemap      s = uscale u + udelta, t = 1 - (vscale v + vdelta) (image rows run top-down),
//                 bilinear between the four nearest texel centres (pbrt-v4's default "bilinear"
//                 filter, Image::Bilerp), wrap repeat / clamp / black; value = scale * texel,
//                 then max(0, 1 - value) when inverted, clamped at zero
//   checkerboard  2D: tex1 where floor(s) + floor(t) is even, else tex2, with s, t as imagemap
//                 without the flip. Point-sampled: pbrt-v4 box-filters it over the ray
//                 differentials, which mltedit's path sampler does not carry.
//   scale         tex * scale;   mix  (1 - amount) tex1 + amount tex2;   constant  value
// A textured Material parameter (Material.tex_*) takes its texture's value at the hit; mixes and
// scales of textures are evaluated with a fixed-size stack (no recursion in OpenCL C).
#ifndef MLTEDIT_TEXTURE_H
#define MLTEDIT_TEXTURE_H

#include "kernels/shared/geometry/scene_buffers.h"
#include "kernels/shared/core/types.h"
#include "kernels/shared/core/vecmath.h"

// The texture arrays of one scene (MLT_TEXTURE_ARRAYS in scene_buffers.h): texels, images, nodes.
typedef struct {
    MLT_TEXTURE_ARRAYS(MLT_VIEW_FIELD_, )
} TextureView;

// Texel (x, y) of `im` under `wrap`; `black` wrapping gives 0 outside the image.
MLT_FN float3 texture_texel(const TextureView* tv, TexImage im, int x, int y, uint wrap) {
    const int w = (int)im.width, h = (int)im.height;
    if (wrap == MLT_TEX_WRAP_REPEAT) {
        x %= w;
        y %= h;
        x += x < 0 ? w : 0;
        y += y < 0 ? h : 0;
    } else if (wrap == MLT_TEX_WRAP_CLAMP) {
        x = x < 0 ? 0 : (x >= w ? w - 1 : x);
        y = y < 0 ? 0 : (y >= h ? h - 1 : y);
    } else if (x < 0 || y < 0 || x >= w || y >= h) {
        return make_float3(0.0f, 0.0f, 0.0f);
    }
    const MLT_GLOBAL float* t = tv->texels + 4u * (im.offset + (uint)y * im.width + (uint)x);
    return make_float3(t[0], t[1], t[2]);
}

// pbrt-v4's Image::Bilerp at continuous image coordinates (s, t) in [0, 1]^2 (t downwards).
MLT_FN float3 texture_bilerp(const TextureView* tv, uint image, float s, float t, uint wrap) {
    TexImage im = tv->images[image];
    // Keep the integer texel coordinates in range: repeat is periodic in s and t, and clamp and
    // black are constant beyond one image width outside [0, 1]. NaN reads as 0.
    s = s == s ? s : 0.0f;
    t = t == t ? t : 0.0f;
    if (wrap == MLT_TEX_WRAP_REPEAT) {
        s -= floor(s);
        t -= floor(t);
    } else {
        s = clamp(s, -1.0f, 2.0f);
        t = clamp(t, -1.0f, 2.0f);
    }
    float x = s * (float)im.width - 0.5f, y = t * (float)im.height - 0.5f;
    float fx = floor(x), fy = floor(y);
    int xi = (int)fx, yi = (int)fy;
    float dx = x - fx, dy = y - fy;
    return texture_texel(tv, im, xi, yi, wrap) * ((1.0f - dx) * (1.0f - dy)) +
           texture_texel(tv, im, xi + 1, yi, wrap) * (dx * (1.0f - dy)) +
           texture_texel(tv, im, xi, yi + 1, wrap) * ((1.0f - dx) * dy) +
           texture_texel(tv, im, xi + 1, yi + 1, wrap) * (dx * dy);
}

// Number of children a node of `type` evaluates.
MLT_FN uint texture_children(uint type) {
    return type == MLT_TEX_MIX ? 3u : (type == MLT_TEX_SCALE || type == MLT_TEX_CHECKER ? 2u : 0u);
}

// One node's value from its children's values c[0 .. texture_children(n.type)).
MLT_FN float3 texture_node_value(const TextureView* tv, const TexNode* n, const float3* c,
                                 float2 uv) {
    const float s = n->mapping[0] * uv.x + n->mapping[2];
    const float t = n->mapping[1] * uv.y + n->mapping[3];
    if (n->type == MLT_TEX_IMAGE) {
        float3 v = texture_bilerp(tv, n->image, s, 1.0f - t, n->wrap) * n->value[0];
        if (n->invert) v = make_float3(1.0f, 1.0f, 1.0f) - v;
        return fmax(v, make_float3(0.0f, 0.0f, 0.0f));
    }
    if (n->type == MLT_TEX_SCALE) return c[0] * c[1];
    if (n->type == MLT_TEX_MIX) return c[0] * (make_float3(1.0f, 1.0f, 1.0f) - c[2]) + c[1] * c[2];
    if (n->type == MLT_TEX_CHECKER) {
        float k = floor(s) + floor(t);
        return k - 2.0f * floor(0.5f * k) == 0.0f ? c[0] : c[1];
    }
    return make_float3(n->value[0], n->value[1], n->value[2]);
}

// The value of texture node `root` at uv: a post-order walk with an explicit stack. The host
// refuses trees deeper than MLT_TEX_MAX_DEPTH, so neither stack overflows (at most 2 finished
// siblings wait per level, plus the value being produced).
MLT_FN float3 texture_eval(const TextureView* tv, uint root, float2 uv) {
    uint stack[MLT_TEX_MAX_DEPTH];
    uint next[MLT_TEX_MAX_DEPTH]; // the next child to visit of each node on the stack
    float3 values[2u * MLT_TEX_MAX_DEPTH + 1u];
    uint sp = 1u, vp = 0u;
    stack[0] = root;
    next[0] = 0u;
    while (sp > 0u) {
        TexNode n = tv->nodes[stack[sp - 1u]];
        const uint nc = texture_children(n.type);
        if (next[sp - 1u] < nc) {
            if (sp < MLT_TEX_MAX_DEPTH) {
                stack[sp] = n.child[next[sp - 1u]++];
                next[sp] = 0u;
                ++sp;
            } else { // unreachable for trees the host accepts; keeps the stacks in bounds
                ++next[sp - 1u];
                values[vp++] = make_float3(0.0f, 0.0f, 0.0f);
            }
            continue;
        }
        --sp;
        vp -= nc;
        values[vp] = texture_node_value(tv, &n, values + vp, uv);
        ++vp;
    }
    return values[0];
}

// Replaces the textured parameters of `m` by their textures' values at uv (types.h, Material
// tex_*): reflectance clamped to [0, 1] as pbrt-v4 clamps diffuse reflectance, roughness made
// non-negative and remapped to GGX alpha when the material asked for it.
MLT_FN void material_apply_textures(Material* m, const TextureView* tv, float2 uv) {
    if (m->tex_reflectance != 0u) {
        float3 r = texture_eval(tv, m->tex_reflectance - 1u, uv);
        r = fmin(fmax(r, make_float3(0.0f, 0.0f, 0.0f)), make_float3(1.0f, 1.0f, 1.0f));
        m->reflectance[0] = r.x;
        m->reflectance[1] = r.y;
        m->reflectance[2] = r.z;
    }
    const int remap = (m->tex_flags & MLT_MAT_TEX_REMAP_ROUGHNESS) != 0u;
    if (m->tex_alpha_x != 0u) {
        float r = fmax(texture_eval(tv, m->tex_alpha_x - 1u, uv).x, 0.0f);
        m->alpha_x = remap ? sqrt(r) : r;
    }
    if (m->tex_alpha_y != 0u) {
        float r = fmax(texture_eval(tv, m->tex_alpha_y - 1u, uv).x, 0.0f);
        m->alpha_y = remap ? sqrt(r) : r;
    }
}

#endif // MLTEDIT_TEXTURE_H
