// lights.cpp: LightSource, AreaLightSource and the (unsupported) participating media.
//
// Parameters understood (pbrt-v4 names and defaults):
//   LightSource "point"     spectrum I = 1, float scale = 1, float power (> 0: radiant power,
//                           I scaled by power / 4 pi), point3 from = (0 0 0)
//   LightSource "spot"      spectrum I = 1, float scale = 1, float power, point3 from = (0 0 0),
//                           to = (0 0 1), float coneangle = 30, conedelta = 5 (degrees)
//   LightSource "distant"   spectrum L = 1, float scale = 1, point3 from = (0 0 0), to = (0 0 1)
//   LightSource "infinite"  spectrum L = 1, or string filename (an environment map,
//                           envmap.h), float scale = 1, float illuminance (> 0: scaled so that
//                           an upward-facing (+z in light space) point receives it)
//   AreaLightSource "diffuse"  spectrum L = 1, float scale = 1, bool twosided = false
// pbrt-v4 divides every light's scale by the spectrum's luminance; for RGB values that cancels
// against its RGB-to-spectrum conversion, so RGB values are used as given (color_param.h).
// Positions and directions are taken under the CTM at the directive.
//
// The spot light is pbrt-v4's SpotLight: intensity I * smoothstep(cos theta, cos(coneangle),
// cos(coneangle - conedelta)) at angle theta from the axis. goniometric and projection lights
// need image data mltedit does not model: they are errors.
#include "meshio/color_param.h"
#include "meshio/envmap_image.h"
#include "meshio/parser.h"

#include "kernels/shared/light/envmap_sampling.h"
#include "kernels/shared/core/vecmath.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

namespace mltedit {

namespace {

float3 white() {
    return make_float3(1, 1, 1);
}

Vec3d one_point(const ParamList& params, const char* name, Vec3d def) {
    std::vector<float3> v = params.get_point3s(name);
    if (v.size() > 1) params.fail(*params.find(name), "needs one point");
    return v.empty() ? def : to_vec3d(v[0]);
}

double length3(Vec3d v) {
    return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
}

Vec3d normalized(Vec3d v) {
    double l = length3(v);
    return Vec3d{v.x / l, v.y / l, v.z / l};
}

// pbrt-v4's Radians(); the cone's half-angles are in degrees.
double radians(double degrees) {
    return degrees * M_PI / 180.0;
}

// Solid-angle integral of the luminance of the map over the hemisphere around light-space +z,
// weighted by cos theta: the illuminance an upward-facing point receives per unit scale
// (pbrt-v4's k_e for "illuminance").
double map_upper_illuminance(const EnvironmentMap& map);

} // namespace

void SceneParser::light_source(const Token& word, Lexer& lexer, const std::string& base_dir) {
    require_world(word);
    Token type = expect_string(lexer, word, "a light type");
    ParamList params = ParamList::parse(lexer);
    params.set_context("LightSource \"" + type.text + "\"");
    const std::string& t = type.text;
    LightDesc light;
    light.loc = word.loc;
    float s = params.get_float("scale", 1, Range::NonNegative);

    if (t == "point") {
        light.type = LightDesc::Point;
        float power = params.get_float("power", -1);
        if (power > 0) s *= power / float(4 * M_PI);
        light.L = get_color(params, "I", white(), ColorUse::Emission, Range::NonNegative) * s;
        light.position =
            to_float3(apply_point(state_.ctm, one_point(params, "from", Vec3d{0, 0, 0})));
    } else if (t == "spot") {
        spot_light(params, word, light, s);
    } else if (t == "distant") {
        light.type = LightDesc::Distant;
        light.L = get_color(params, "L", white(), ColorUse::Emission, Range::NonNegative) * s;
        Vec3d f = one_point(params, "from", Vec3d{0, 0, 0});
        Vec3d d = one_point(params, "to", Vec3d{0, 0, 1});
        Vec3d w = apply_vector(state_.ctm, Vec3d{f.x - d.x, f.y - d.y, f.z - d.z});
        double len = length3(w);
        if (!(len > 0) || !std::isfinite(len))
            throw SceneError(word.loc, "LightSource \"distant\" needs \"from\" and \"to\" to "
                                       "differ (and a non-singular transform)");
        light.direction = to_float3(normalized(w));
    } else if (t == "infinite") {
        infinite_light(params, word, light, s, base_dir);
    } else if (t == "goniometric" || t == "projection") {
        throw SceneError(type.loc, "LightSource \"" + t +
                                       "\" is not supported (it needs an image of the emitted "
                                       "intensity, which mltedit does not model; supported: "
                                       "point, spot, distant, infinite)");
    } else {
        throw SceneError(type.loc, "LightSource \"" + t +
                                       "\" is not supported (supported: point, spot, distant, "
                                       "infinite; area lights via AreaLightSource \"diffuse\")");
    }
    scene_.lights.push_back(light);
    report_unused(params);
}

void SceneParser::spot_light(const ParamList& params, const Token& word, LightDesc& light,
                             float scale) {
    light.type = LightDesc::Spot;
    float cone = params.get_float("coneangle", 30);
    float delta = params.get_float("conedelta", 5);
    if (const Param* p = params.find("coneangle"); p && !(cone > 0 && cone <= 180))
        params.fail(*p, fmt::format("must lie in (0, 180] degrees (got {})", cone));
    if (const Param* p = params.find("conedelta"); p && !(delta >= 0 && delta <= cone))
        params.fail(*p,
                    fmt::format("must lie in [0, coneangle = {}] degrees (got {})", cone, delta));
    light.cos_outer = float(std::cos(radians(cone)));
    light.cos_inner = float(std::cos(radians(cone - delta)));
    float power = params.get_float("power", -1);
    if (power > 0) {
        // pbrt-v4's k_e: the solid angle of the cone with the smoothstep falloff's mean weight.
        double k_e = 2 * M_PI * ((1 - light.cos_inner) + (light.cos_inner - light.cos_outer) / 2);
        scale *= float(power / k_e);
    }
    light.L = get_color(params, "I", white(), ColorUse::Emission, Range::NonNegative) * scale;
    Vec3d from = one_point(params, "from", Vec3d{0, 0, 0});
    Vec3d to = one_point(params, "to", Vec3d{0, 0, 1});
    Vec3d axis{to.x - from.x, to.y - from.y, to.z - from.z};
    if (!(length3(axis) > 0))
        throw SceneError(word.loc, "LightSource \"spot\" needs \"from\" and \"to\" to differ");
    // pbrt-v4 measures the cone angle in light space; under a similarity that is the angle in
    // world space too, under a shear or non-uniform scale the cone would become elliptic.
    double sim = 0;
    if (!is_similarity(state_.ctm, &sim))
        throw SceneError(word.loc, "LightSource \"spot\" under a non-uniform scale, shear or "
                                   "projection is not supported (its cone would not be round)");
    light.position = to_float3(apply_point(state_.ctm, from));
    light.direction = to_float3(normalized(apply_vector(state_.ctm, axis)));
}

void SceneParser::infinite_light(const ParamList& params, const Token& word, LightDesc& light,
                                 float scale, const std::string& base_dir) {
    light.type = LightDesc::Infinite;
    const Param* file = params.find("filename");
    const Param* given_L = params.find("L");
    if (file && given_L)
        params.fail(*given_L, "cannot be given together with \"string filename\" (pbrt-v4 "
                              "forbids both)");
    float illuminance = params.get_float("illuminance", -1);
    if (file) {
        std::filesystem::path path(params.get_string("filename", ""));
        if (!path.is_absolute() && !base_dir.empty()) path = std::filesystem::path(base_dir) / path;
        light.map = load_environment_map(path.lexically_normal().string(), file->loc);
        if (light.map->mapping == EnvironmentMap::LatLong)
            warn(file->loc, fmt::format("the environment map '{}' is {}x{}, not square: read as a "
                                        "latitude-longitude map (pbrt-v3), which pbrt-v4 would "
                                        "refuse",
                                        light.map->path, light.map->width, light.map->height));
        // The map's frame is the CTM's rotation; the pdf's Jacobian assumes an orthonormal one.
        double sim = 0;
        if (!is_similarity(state_.ctm, &sim))
            throw SceneError(word.loc, "LightSource \"infinite\" with an environment map under a "
                                       "non-uniform scale, shear or projection is not supported");
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                light.light_to_world.m[r][c] = float(state_.ctm.m[r][c] / sim);
        if (illuminance > 0) {
            double k_e = map_upper_illuminance(*light.map);
            if (k_e > 0) scale *= float(illuminance / k_e);
        }
        light.L = make_float3(scale, scale, scale);
    } else {
        // A constant L gives an upward-facing point the illuminance pi Y(L).
        if (illuminance > 0) scale *= float(illuminance / M_PI);
        light.L = get_color(params, "L", white(), ColorUse::Emission, Range::NonNegative) * scale;
    }
}

void SceneParser::area_light_source(const Token& word, Lexer& lexer) {
    require_world(word);
    Token type = expect_string(lexer, word, "an area light type");
    ParamList params = ParamList::parse(lexer);
    params.set_context("AreaLightSource \"" + type.text + "\"");
    if (!open_object_.empty())
        throw SceneError(word.loc, "AreaLightSource inside the definition of object \"" +
                                       open_object_ +
                                       "\": area lights in object instances are not supported "
                                       "(pbrt-v4 does not support them either)");
    if (type.text != "diffuse")
        throw SceneError(type.loc, "AreaLightSource \"" + type.text +
                                       "\" is not supported (only \"diffuse\")");
    if (const Param* file = params.find("filename"))
        throw SceneError(file->loc, "textured area lights (parameter \"" + file->decl() +
                                        "\") are not supported");
    AreaLightDesc area;
    area.loc = word.loc;
    float s = params.get_float("scale", 1, Range::NonNegative);
    area.L = get_color(params, "L", white(), ColorUse::Emission, Range::NonNegative) * s;
    area.twosided = params.get_bool("twosided", false);
    state_.has_area_light = true;
    state_.area_light = area;
    state_.area_light_index = -1;
    report_unused(params);
}

void SceneParser::medium_directive(const Token& word, Lexer& lexer) {
    // MakeNamedMedium "name" params, or MediumInterface "inside" ["outside"].
    Token first = expect_string(lexer, word, "a medium name");
    bool vacuum = first.text.empty();
    if (word.text == "MediumInterface" && lexer.peek().kind == Token::String)
        vacuum &= lexer.next().text.empty();
    ParamList params = ParamList::parse(lexer);
    params.mark_all_used();
    // MediumInterface "" "" says "no medium on either side", which is what mltedit renders.
    if (word.text == "MediumInterface" && vacuum) return;
    std::string message = word.text + ": participating media are not supported";
    if (!options_.lenient) throw SceneError(word.loc, message);
    warn(word.loc, message + "; ignored (--lenient)");
}

void SceneParser::reject_media_params(const ParamList& params) {
    for (const char* name : {"medium", "interior", "exterior"}) {
        const Param* p = params.find(name);
        if (!p || p->type != ParamType::String) continue;
        if (!p->strings.empty() && p->strings[0].empty()) continue; // "" is no medium
        std::string message = "parameter \"" + p->decl() + "\" of " + params.context() +
                              ": participating media are not supported";
        if (!options_.lenient) throw SceneError(p->loc, message);
        warn(p->loc, message + "; ignored (--lenient)");
    }
}

namespace {

double map_upper_illuminance(const EnvironmentMap& map) {
    // Each pixel's luminance times cos theta times its solid angle, at the pixel centre.
    double sum = 0;
    const int w = map.width, h = map.height;
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const float* c = &map.rgb[(size_t(y) * w + x) * 3];
            double lum = luminance(make_float3(c[0], c[1], c[2]));
            double u = (x + 0.5) / w, v = (y + 0.5) / h;
            double cos_t, d_omega;
            if (map.mapping == EnvironmentMap::EqualArea) {
                float3 d = equal_area_square_to_sphere(make_float2(float(u), float(v)));
                cos_t = d.z;
                d_omega = 4 * M_PI / (double(w) * h);
            } else {
                double theta = M_PI * v;
                cos_t = std::cos(theta);
                d_omega = 2 * M_PI * M_PI * std::sin(theta) / (double(w) * h);
            }
            if (cos_t > 0) sum += lum * cos_t * d_omega;
        }
    }
    return sum;
}

} // namespace

} // namespace mltedit
