// scene_text.h: helpers for the parser tests - load inline scene text, temporary folders.
#pragma once

#include "meshio/scene_desc.h"

#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

namespace mltedit_test {

// The name inline scenes carry in their error locations.
inline const char* kSceneName = "test.pbrt";

inline mltedit::SceneDesc load_text(const std::string& text, bool lenient = false,
                                    const std::string& base_dir = "") {
    mltedit::LoadOptions options;
    options.lenient = lenient;
    return mltedit::load_scene_from_string(text, kSceneName, base_dir, options);
}

// The material a scene names `name`.
inline const Material& named(const mltedit::SceneDesc& s, const std::string& name) {
    return s.materials.at(s.named_materials.at(name));
}

inline bool has_warning(const mltedit::SceneDesc& s, const std::string& text) {
    for (const std::string& w : s.warnings)
        if (w.find(text) != std::string::npos) return true;
    return false;
}

inline void check_rgb(const float* v, float r, float g, float b) {
    CHECK(v[0] == Approx(r).epsilon(1e-6));
    CHECK(v[1] == Approx(g).epsilon(1e-6));
    CHECK(v[2] == Approx(b).epsilon(1e-6));
}

// For values quoted to 6 decimals: equal up to that rounding.
inline void check_rgb_6(const float* v, float r, float g, float b) {
    CHECK(v[0] == Approx(r).margin(6e-7));
    CHECK(v[1] == Approx(g).margin(6e-7));
    CHECK(v[2] == Approx(b).margin(6e-7));
}

inline void check_near(float3 a, float3 b, float eps = 1e-5f) {
    INFO("got (" << a.x << ", " << a.y << ", " << a.z << "), expected (" << b.x << ", " << b.y
                 << ", " << b.z << ")");
    CHECK(std::fabs(a.x - b.x) <= eps);
    CHECK(std::fabs(a.y - b.y) <= eps);
    CHECK(std::fabs(a.z - b.z) <= eps);
}

// A one-triangle mesh at the given points, for transform tests.
inline std::string triangle(float3 a, float3 b, float3 c) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "Shape \"trianglemesh\" \"point3 P\" [ %g %g %g %g %g %g %g %g %g ]\n", a.x, a.y,
                  a.z, b.x, b.y, b.z, c.x, c.y, c.z);
    return buf;
}

// Everything before the world block that a scene needs, so tests can write only the world.
inline std::string world(const std::string& body) {
    return "WorldBegin\n" + body;
}

// A fresh folder under the system temporary directory, removed when the object goes away.
class TempDir {
  public:
    TempDir() {
        static std::atomic<int> counter{0};
        auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
        path_ = std::filesystem::temp_directory_path() /
                ("mltedit-test-" + std::to_string(stamp) + "-" + std::to_string(counter++));
        std::filesystem::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;

    const std::filesystem::path& path() const { return path_; }
    std::string file(const std::string& name) const { return (path_ / name).string(); }

    // Writes `content` to `name` (creating sub-folders) and returns the full path.
    std::string write(const std::string& name, const std::string& content) const {
        std::filesystem::path p = path_ / name;
        std::filesystem::create_directories(p.parent_path());
        std::ofstream out(p, std::ios::binary);
        out << content;
        return p.string();
    }

  private:
    std::filesystem::path path_;
};

} // namespace mltedit_test
