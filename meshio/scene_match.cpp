// scene_match.cpp: checks that a second scene file differs from S in its materials only, and
// maps its materials onto S's indices (see scene_match.h).
//
// Floats are compared exactly. Both files went through the same parser, so equal text gives
// equal floats; and since the renderer traces S's geometry for T as well, a tolerance would
// only hide a geometry edit that mltedit cannot render.
#include "meshio/scene_match.h"

#include <fmt/format.h>

#include <cstring>

namespace mltedit {

namespace {

bool same(float a, float b) {
    return a == b;
}
bool same(float2 a, float2 b) {
    return a.x == b.x && a.y == b.y;
}
bool same(float3 a, float3 b) {
    return a.x == b.x && a.y == b.y && a.z == b.z;
}

std::string show(float a) {
    return fmt::format("{}", a);
}
std::string show(float2 a) {
    return fmt::format("({} {})", a.x, a.y);
}
std::string show(float3 a) {
    return fmt::format("({} {} {})", a.x, a.y, a.z);
}

// How a material of scene `s` reads in a message.
std::string material_label(const SceneDesc& s, int index) {
    if (index < 0 || index >= int(s.materials.size())) return "no material";
    if (s.material_names[index].empty()) return fmt::format("an anonymous material (#{})", index);
    return "material \"" + s.material_names[index] + "\"";
}

class Matcher {
  public:
    Matcher(const SceneDesc& s, const SceneDesc& t) : s_(s), t_(t) {}

    SceneDesc run() {
        match_materials();
        compare_settings();
        compare_lights();
        compare_meshes();
        compare_spheres();
        warn_unused_new_materials();

        SceneDesc out = s_;
        std::vector<int> s_of_t(t_.materials.size(), -1);
        for (size_t i = 0; i < t_of_s_.size(); ++i)
            s_of_t[t_of_s_[i]] = int(i);
        for (size_t i = 0; i < out.materials.size(); ++i) {
            out.materials[i] = t_.materials[t_of_s_[i]];
            out.material_locs[i] = t_.material_locs[t_of_s_[i]];
            // A mix names materials by T's indices: renumber them as S's.
            Material& m = out.materials[i];
            if (m.type != MLT_MAT_MIX) continue;
            for (uint* id : {&m.mix_a, &m.mix_b}) {
                if (s_of_t[*id] < 0)
                    fail(out.material_locs[i],
                         "mix material \"" + t_.material_names[t_of_s_[i]] + "\" uses " +
                             material_label(t_, int(*id)) + ", which S does not define (a mix " +
                             "in a second scene file may only use materials of S)");
                *id = uint(s_of_t[*id]);
            }
        }
        out.textures = t_.textures;
        out.warnings = t_.warnings;
        out.warnings.insert(out.warnings.end(), warnings_.begin(), warnings_.end());
        return out;
    }

  private:
    [[noreturn]] void fail(const SourceLoc& loc, const std::string& message) const {
        throw SceneError(loc, message);
    }
    SourceLoc t_file() const { return SourceLoc{t_.path, 0, 0}; }

    // Named materials by name, anonymous ones by their order among the anonymous ones.
    void match_materials() {
        std::vector<int> s_anonymous, t_anonymous;
        for (size_t i = 0; i < s_.materials.size(); ++i)
            if (s_.material_names[i].empty()) s_anonymous.push_back(int(i));
        for (size_t i = 0; i < t_.materials.size(); ++i)
            if (t_.material_names[i].empty()) t_anonymous.push_back(int(i));
        if (s_anonymous.size() != t_anonymous.size())
            fail(t_file(), fmt::format("T has {} anonymous materials (Material directives, or the "
                                       "default diffuse of shapes declared before any material), "
                                       "S ({}) has {}; anonymous materials are matched by order, "
                                       "so both need the same ones",
                                       t_anonymous.size(), s_.path, s_anonymous.size()));
        t_of_s_.assign(s_.materials.size(), -1);
        size_t next_anonymous = 0;
        for (size_t i = 0; i < s_.materials.size(); ++i) {
            const std::string& name = s_.material_names[i];
            if (name.empty()) {
                t_of_s_[i] = t_anonymous[next_anonymous++];
                continue;
            }
            auto it = t_.named_materials.find(name);
            if (it == t_.named_materials.end())
                fail(t_file(), "T defines no material named \"" + name + "\", which S defines at " +
                                   s_.material_locs[i].str() +
                                   " (a second scene file keeps every named material of S)");
            t_of_s_[i] = it->second;
        }
    }

    void warn_unused_new_materials() {
        for (size_t j = 0; j < t_.materials.size(); ++j) {
            const std::string& name = t_.material_names[j];
            if (name.empty() || s_.named_materials.count(name)) continue;
            // Had a shape used it, compare_meshes/compare_spheres would have failed already.
            warnings_.push_back(t_.material_locs[j].str() + ": warning: material \"" + name +
                                "\" is not in S and no shape uses it; it is ignored");
        }
    }

    void compare_settings() {
        const CameraDesc& a = t_.camera;
        const CameraDesc& b = s_.camera;
        const std::string s_cam = "S's (" + b.loc.str() + ")";
        bool position_same = true, transform_same = true;
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) {
                if (a.camera_to_world.m[r][c] == b.camera_to_world.m[r][c]) continue;
                transform_same = false;
                if (c == 3) position_same = false;
            }
        auto position = [](const CameraDesc& cam) {
            const auto& m = cam.camera_to_world.m;
            return make_float3(m[0][3], m[1][3], m[2][3]);
        };
        if (!position_same)
            fail(a.loc, "T's camera is at " + show(position(a)) + ", " + s_cam + " at " +
                            show(position(b)) + " (T must keep S's camera)");
        if (!transform_same)
            fail(a.loc, "T's camera is oriented differently from " + s_cam +
                            " (its camera-to-world transform differs; T must keep S's camera)");
        if (!same(a.fov_degrees, b.fov_degrees))
            fail(a.loc, "T's camera has a field of view of " + show(a.fov_degrees) + " degrees, " +
                            s_cam + " of " + show(b.fov_degrees));
        bool window_same = a.has_screen_window == b.has_screen_window;
        for (int i = 0; i < 4; ++i)
            window_same = window_same && a.screen_window[i] == b.screen_window[i];
        if (!window_same) fail(a.loc, "T's camera has a different screen window from " + s_cam);
        if (t_.width != s_.width || t_.height != s_.height)
            fail(t_file(), fmt::format("T's film is {}x{} pixels, S's is {}x{}", t_.width,
                                       t_.height, s_.width, s_.height));
        if (t_.max_depth != s_.max_depth)
            fail(t_file(),
                 fmt::format("T's maxdepth is {}, S's is {}", t_.max_depth, s_.max_depth));
    }

    void compare_lights() {
        if (t_.lights.size() != s_.lights.size())
            fail(t_file(), fmt::format("T has {} lights (LightSource), S has {}", t_.lights.size(),
                                       s_.lights.size()));
        static const char* const kTypes[] = {"point", "distant", "infinite", "spot"};
        for (size_t k = 0; k < t_.lights.size(); ++k) {
            const LightDesc& a = t_.lights[k];
            const LightDesc& b = s_.lights[k];
            const std::string who = fmt::format("T's light {}", k);
            const std::string s_light = fmt::format("S's light {} ({})", k, b.loc.str());
            if (a.type != b.type)
                fail(a.loc, who + " is a " + kTypes[a.type] + " light, " + s_light + " a " +
                                kTypes[b.type] + " light");
            if (!same(a.L, b.L))
                fail(a.loc, who + " has L = " + show(a.L) + ", " + s_light + " " + show(b.L));
            if (!same(a.position, b.position))
                fail(a.loc, who + " is at " + show(a.position) + ", " + s_light + " at " +
                                show(b.position));
            if (!same(a.direction, b.direction))
                fail(a.loc, who + " points along " + show(a.direction) + ", " + s_light +
                                " along " + show(b.direction));
            if (a.cos_inner != b.cos_inner || a.cos_outer != b.cos_outer)
                fail(a.loc, who + " has another cone (coneangle, conedelta) than " + s_light);
            bool same_map = a.map == b.map || (a.map && b.map && a.map->path == b.map->path &&
                                               a.map->rgb == b.map->rgb);
            if (!same_map ||
                std::memcmp(&a.light_to_world, &b.light_to_world, sizeof(Transform)) != 0)
                fail(a.loc, who + " has another environment map or map rotation than " + s_light);
        }
    }

    // What every shape kind shares: material (by name), area light, orientation.
    template <class Shape>
    void compare_common(const std::string& who, const Shape& a, const Shape& b,
                        const std::string& s_who) const {
        if (b.material < 0 || a.material != t_of_s_[b.material])
            fail(a.loc, who + " uses " + material_label(t_, a.material) + ", " + s_who + " uses " +
                            material_label(s_, b.material));
        if ((a.area_light >= 0) != (b.area_light >= 0))
            fail(a.loc, who +
                            (a.area_light >= 0 ? " emits light (AreaLightSource), "
                                               : " emits no light, ") +
                            s_who + (b.area_light >= 0 ? " does" : " does not"));
        if (a.area_light >= 0) {
            const AreaLightDesc& la = t_.area_lights[a.area_light];
            const AreaLightDesc& lb = s_.area_lights[b.area_light];
            if (!same(la.L, lb.L))
                fail(la.loc, who + " emits L = " + show(la.L) + ", " + s_who + " " + show(lb.L));
            if (la.twosided != lb.twosided)
                fail(la.loc, who +
                                 (la.twosided ? " emits from both sides, "
                                              : " emits from one "
                                                "side, ") +
                                 s_who + (lb.twosided ? " from both" : " from one"));
        }
        if (a.flip_normals != b.flip_normals)
            fail(a.loc, who + (a.flip_normals ? " has" : " does not have") +
                            " flipped normals (ReverseOrientation or a mirroring transform), " +
                            s_who + (b.flip_normals ? " has" : " does not"));
    }

    // Equal-length check, then the first differing element.
    template <class V>
    void compare_array(const std::string& who, const SourceLoc& loc, const std::vector<V>& a,
                       const std::vector<V>& b, const std::string& s_who, const char* plural,
                       const char* singular) const {
        if (a.size() != b.size())
            fail(loc,
                 fmt::format("{} has {} {}, {} has {}", who, a.size(), plural, s_who, b.size()));
        for (size_t i = 0; i < a.size(); ++i)
            if (!same(a[i], b[i]))
                fail(loc, fmt::format("{} {} of {} is {}, of {} {}", singular, i, who, show(a[i]),
                                      s_who, show(b[i])));
    }

    void compare_meshes() const {
        if (t_.meshes.size() != s_.meshes.size())
            fail(t_file(), fmt::format("T has {} triangle meshes, S has {}", t_.meshes.size(),
                                       s_.meshes.size()));
        for (size_t k = 0; k < t_.meshes.size(); ++k) {
            const TriangleMeshDesc& a = t_.meshes[k];
            const TriangleMeshDesc& b = s_.meshes[k];
            const std::string who = fmt::format("T's mesh {}", k);
            const std::string s_who = fmt::format("S's mesh {} ({})", k, b.loc.str());
            compare_array(who, a.loc, a.p, b.p, s_who, "vertices", "vertex");
            compare_array(who, a.loc, a.n, b.n, s_who, "shading normals", "normal");
            compare_array(who, a.loc, a.uv, b.uv, s_who, "uv coordinates", "uv");
            if (a.indices.size() != b.indices.size())
                fail(a.loc, fmt::format("{} has {} triangles, {} has {}", who, a.indices.size() / 3,
                                        s_who, b.indices.size() / 3));
            for (size_t i = 0; i < a.indices.size(); ++i)
                if (a.indices[i] != b.indices[i])
                    fail(a.loc,
                         fmt::format("triangle {} of {} has vertex indices ({} {} {}), {} "
                                     "has ({} {} {})",
                                     i / 3, who, a.indices[i / 3 * 3], a.indices[i / 3 * 3 + 1],
                                     a.indices[i / 3 * 3 + 2], s_who, b.indices[i / 3 * 3],
                                     b.indices[i / 3 * 3 + 1], b.indices[i / 3 * 3 + 2]));
            compare_common(who, a, b, s_who);
        }
    }

    void compare_spheres() const {
        if (t_.spheres.size() != s_.spheres.size())
            fail(t_file(),
                 fmt::format("T has {} spheres, S has {}", t_.spheres.size(), s_.spheres.size()));
        for (size_t k = 0; k < t_.spheres.size(); ++k) {
            const SphereDesc& a = t_.spheres[k];
            const SphereDesc& b = s_.spheres[k];
            const std::string who = fmt::format("T's sphere {}", k);
            const std::string s_who = fmt::format("S's sphere {} ({})", k, b.loc.str());
            if (!same(a.center, b.center))
                fail(a.loc, who + " is centred at " + show(a.center) + ", " + s_who + " at " +
                                show(b.center));
            if (!same(a.radius, b.radius))
                fail(a.loc,
                     who + " has radius " + show(a.radius) + ", " + s_who + " " + show(b.radius));
            compare_common(who, a, b, s_who);
        }
    }

    const SceneDesc& s_;
    const SceneDesc& t_;
    std::vector<int> t_of_s_; // T's material index for each of S's
    std::vector<std::string> warnings_;
};

} // namespace

SceneDesc match_scene(const SceneDesc& source, const SceneDesc& loaded) {
    return Matcher(source, loaded).run();
}

} // namespace mltedit
