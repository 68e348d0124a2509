// test_scene_files.cpp: the shared public scenes and the bundled Cornell box load as expected.
//
// The shared scenes live outside the repository (MLTEDIT_SHARED_SCENES); tests that need them
// are skipped with a message when the folder is missing.
#include "tests/support/render_harness.h"
#include "tests/support/scene_text.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

using namespace mltedit;

namespace {

const std::string kShared = MLTEDIT_SHARED_SCENES;

bool shared_available() {
    if (std::filesystem::exists(kShared + "/cornell-box/scene-v4.pbrt")) return true;
    WARN("shared scenes not found at " << kShared << "; skipped");
    return false;
}

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

struct PlyCounts {
    size_t vertices = 0, faces = 0, triangles = 0;
};

// Reads a binary little-endian PLY independently of OpenMesh: the header's counts, and the
// triangles a fan triangulation of its face lists gives.
PlyCounts read_ply_counts(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    REQUIRE(in);
    const std::map<std::string, size_t> sizes = {
        {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
        {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
        {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
    PlyCounts c;
    size_t vertex_stride = 0, list_count_size = 0, list_entry_size = 0;
    std::string line, element;
    while (std::getline(in, line) && line != "end_header") {
        std::istringstream words(line);
        std::string key;
        words >> key;
        if (key == "format") {
            std::string fmt;
            words >> fmt;
            REQUIRE(fmt == "binary_little_endian");
        } else if (key == "element") {
            size_t n = 0;
            words >> element >> n;
            (element == "vertex" ? c.vertices : c.faces) = n;
        } else if (key == "property") {
            std::string type;
            words >> type;
            if (type == "list") {
                std::string count_type, entry_type;
                words >> count_type >> entry_type;
                REQUIRE(element == "face");
                list_count_size = sizes.at(count_type);
                list_entry_size = sizes.at(entry_type);
            } else if (element == "vertex") {
                vertex_stride += sizes.at(type);
            }
        }
    }
    REQUIRE(list_count_size == 1);
    in.seekg(std::streamoff(c.vertices * vertex_stride), std::ios::cur);
    for (size_t f = 0; f < c.faces; ++f) {
        unsigned char n = 0;
        in.read(reinterpret_cast<char*>(&n), 1);
        in.seekg(std::streamoff(n * list_entry_size), std::ios::cur);
        if (n >= 3) c.triangles += n - 2;
    }
    REQUIRE(in.good());
    return c;
}

float3 to_camera(const SceneDesc& s, float3 p) {
    // camera_to_world is a rigid motion (maybe mirrored): invert by transposing the 3x3.
    const Transform& t = s.camera.camera_to_world;
    float3 d = make_float3(p.x - t.m[0][3], p.y - t.m[1][3], p.z - t.m[2][3]);
    return make_float3(t.m[0][0] * d.x + t.m[1][0] * d.y + t.m[2][0] * d.z,
                       t.m[0][1] * d.x + t.m[1][1] * d.y + t.m[2][1] * d.z,
                       t.m[0][2] * d.x + t.m[1][2] * d.y + t.m[2][2] * d.z);
}

float3 centroid(const TriangleMeshDesc& m) {
    float3 c = make_float3(0, 0, 0);
    for (float3 p : m.p)
        c += p;
    return c / float(m.p.size());
}

const TriangleMeshDesc& mesh_with(const SceneDesc& s, const std::string& material) {
    int id = s.named_materials.at(material);
    for (const TriangleMeshDesc& m : s.meshes)
        if (m.material == id) return m;
    FAIL("no mesh uses " << material);
    return s.meshes.front();
}

} // namespace

TEST_CASE("shared cornell-box/scene-v4.pbrt loads", "[scenes]") {
    if (!shared_available()) return;
    SceneDesc s = load_scene(kShared + "/cornell-box/scene-v4.pbrt");
    CHECK(s.width == 64);
    CHECK(s.height == 64);
    CHECK(s.spp == 1);
    CHECK(s.max_depth == 4);
    CHECK(s.camera.fov_degrees == 19.5f);
    // Transform [ 1 0 0 0  0 1 0 0  0 0 -1 0  0 -1 6.8 1 ]: the eye sits at (0, 1, 6.8).
    CHECK(s.camera.camera_to_world.m[0][3] == Approx(0).margin(1e-6));
    CHECK(s.camera.camera_to_world.m[1][3] == Approx(1));
    CHECK(s.camera.camera_to_world.m[2][3] == Approx(6.8));
    CHECK(s.meshes.size() == 8);
    CHECK(s.named_materials.size() == 8);
    REQUIRE(s.area_lights.size() == 1);
    CHECK(s.area_lights[0].L.x == 17);
    const TriangleMeshDesc& light = mesh_with(s, "Light");
    CHECK(light.area_light == 0);
    CHECK(light.indices.size() == 6);
    CHECK(light.n.size() == 4);
    CHECK(light.uv.size() == 4);
    CHECK(s.materials[s.named_materials.at("LeftWall")].reflectance[0] == 0.63f);
}

TEST_CASE("shared veach-mis/scene-v4.pbrt loads", "[scenes]") {
    if (!shared_available()) return;
    SceneDesc s = load_scene(kShared + "/veach-mis/scene-v4.pbrt");
    CHECK(s.width == 1280);
    CHECK(s.height == 720);
    REQUIRE(s.spheres.size() == 3);
    CHECK(s.spheres[0].radius == 1);
    CHECK(s.spheres[0].center.y == 6.5f);
    CHECK(s.spheres[0].center.z == -2.8f);
    CHECK(s.spheres[2].radius == 0.05f);
    CHECK(s.area_lights.size() == 3);
    for (const SphereDesc& sp : s.spheres)
        CHECK(sp.area_light >= 0);
    // remaproughness false: alpha is the roughness itself.
    const Material& glossy = s.materials[s.named_materials.at("Glossy")];
    CHECK(glossy.type == MLT_MAT_CONDUCTOR);
    CHECK(glossy.alpha_x == 0.05f);
    CHECK(glossy.alpha_y == 0.05f);
    CHECK(s.materials[s.named_materials.at("SuperRough")].alpha_x == 0.25f);
    CHECK(s.meshes.size() == 6);
}

TEST_CASE("shared coffee/scene-v4.pbrt loads without --lenient, with its PLY meshes, and renders",
          "[scenes]") {
    if (!shared_available()) return;
    const std::string path = kShared + "/coffee/scene-v4.pbrt";
    const std::string text = read_file(path);
    SceneDesc s = load_scene(path);
    // The PLY shapes come first, in file order; the three emitters are inline quads.
    std::vector<std::string> plys;
    std::regex ply_name("\"(models/Mesh[0-9]+\\.ply)\"");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), ply_name);
         it != std::sregex_iterator(); ++it)
        plys.push_back((*it)[1]);
    REQUIRE(plys.size() == 20);
    REQUIRE(s.meshes.size() == plys.size() + 3);
    size_t total_triangles = 0;
    for (size_t i = 0; i < plys.size(); ++i) {
        INFO(plys[i]);
        PlyCounts c = read_ply_counts(kShared + "/coffee/" + plys[i]);
        const TriangleMeshDesc& m = s.meshes[i];
        CHECK(m.p.size() == c.vertices);
        CHECK(m.indices.size() == 3 * c.triangles);
        CHECK(c.triangles >= c.faces);
        total_triangles += c.triangles;
        uint32_t max_index = 0;
        for (uint32_t idx : m.indices)
            max_index = std::max(max_index, idx);
        CHECK(max_index < m.p.size());
    }
    CHECK(total_triangles > 100000);
    const Material& metal = s.materials[s.named_materials.at("Metal")];
    CHECK(metal.type == MLT_MAT_CONDUCTOR);
    CHECK(metal.cond_k[0] == Approx(4.8283433224f));
    const Material& glass = s.materials[s.named_materials.at("Glass")];
    CHECK(glass.type == MLT_MAT_DIELECTRIC);
    CHECK(glass.eta == 1.5f);
    CHECK(s.area_lights.size() == 3);
    // The three coateddiffuse materials, as written: remaproughness false keeps alpha = roughness.
    const Material& orange = s.materials[s.named_materials.at("Plastic_Orange")];
    CHECK(orange.type == MLT_MAT_COATED_DIFFUSE);
    CHECK(orange.reflectance[1] == Approx(0.378676f));
    CHECK(orange.alpha_x == 0.001f);
    CHECK(orange.eta == 1.5f);
    const Material& black = s.materials[s.named_materials.at("Plastic_Black")];
    CHECK(black.type == MLT_MAT_COATED_DIFFUSE);
    CHECK(black.alpha_y == 0.1f);
    CHECK(s.materials[s.named_materials.at("Floor")].type == MLT_MAT_COATED_DIFFUSE);
    for (const std::string& w : s.warnings)
        CHECK(w.find("material") == std::string::npos); // nothing substituted

    // 8 spp at 96x120 (maxdepth as the file: 17; under a second): finite everywhere and not
    // black, and no sample was dropped as NaN or infinite (the kernel drops them, so the mean
    // alone would not tell). Grazing chains of reflections on the orange cup's alpha-0.001 coat
    // once overflowed the path sampler's products, in about 1 sample in 12 000: this render had 7.
    SceneOverrides small;
    small.width = 96;
    small.height = 120;
    RenderedImage img = test::render_desc(s, 8, 7, small);
    REQUIRE(img.mean.size() >= size_t(96 * 120 * 3));
    CHECK(img.nonfinite_samples == 0);
    double sum = 0.0;
    size_t nonfinite = 0;
    for (float v : img.mean) {
        nonfinite += !std::isfinite(v);
        sum += std::isfinite(v) ? v : 0.0;
    }
    CHECK(nonfinite == 0);
    CHECK(sum > 0.0);
}

TEST_CASE("bundled scenes/cornell-box/scene.pbrt", "[scenes]") {
    SceneDesc s = load_scene(std::string(MLTEDIT_SOURCE_DIR) + "/scenes/cornell-box/scene.pbrt");
    CHECK(s.warnings.empty());
    CHECK(s.width == 256);
    CHECK(s.height == 256);
    CHECK(s.spp == 64);
    CHECK(s.max_depth == 5);
    CHECK(s.integrator == "path");
    // Focal length 35 mm over a 25 mm film: 2 atan(12.5 / 35).
    CHECK(s.camera.fov_degrees == Approx(2 * std::atan(12.5 / 35) * 180 / M_PI).epsilon(1e-5));

    std::map<std::string, int> expected = {{"LeftWall", 0}, {"RightWall", 0}, {"Floor", 0},
                                           {"Ceiling", 0},  {"BackWall", 0},  {"ShortBox", 0},
                                           {"TallBox", 0},  {"Light", 0}};
    CHECK(s.named_materials.size() == expected.size());
    for (const auto& [name, unused] : expected)
        CHECK(s.named_materials.count(name) == 1);
    CHECK(s.materials.size() == 8); // no anonymous or default material
    const Material& red = s.materials[s.named_materials.at("LeftWall")];
    const Material& green = s.materials[s.named_materials.at("RightWall")];
    CHECK(red.reflectance[0] > 2 * red.reflectance[1]);
    CHECK(green.reflectance[1] > 2 * green.reflectance[0]);
    for (const char* white : {"Floor", "Ceiling", "BackWall", "ShortBox", "TallBox"})
        CHECK(s.materials[s.named_materials.at(white)].reflectance[0] == Approx(0.73).margin(0.01));
    const Material& black = s.materials[s.named_materials.at("Light")];
    CHECK(black.reflectance[0] == 0);

    // Exactly one emitter: the light quad, just below the ceiling, facing down.
    REQUIRE(s.area_lights.size() == 1);
    CHECK(s.area_lights[0].L.x == 17);
    CHECK(s.area_lights[0].L.y == 12);
    CHECK(s.area_lights[0].L.z == 4);
    int emitters = 0;
    for (const TriangleMeshDesc& m : s.meshes)
        emitters += m.area_light >= 0;
    CHECK(emitters == 1);
    const TriangleMeshDesc& light = mesh_with(s, "Light");
    const TriangleMeshDesc& ceiling = mesh_with(s, "Ceiling");
    CHECK(light.area_light == 0);
    for (float3 p : light.p)
        CHECK(p.y < ceiling.p[0].y);
    CHECK(ceiling.p[0].y - light.p[0].y < 0.002f); // within 2 mm (world unit: metre)
    float3 a = light.p[light.indices[0]], b = light.p[light.indices[1]],
           c = light.p[light.indices[2]];
    CHECK(cross(b - a, c - a).y < 0); // winding faces down
    REQUIRE(light.n.size() == 4);
    CHECK(light.n[0].y == -1);

    // The camera sits at (278, 273, -800) mm looking +z; the red wall appears on the left of
    // the image (camera x < 0), the green wall on the right.
    CHECK(s.camera.camera_to_world.m[0][3] == Approx(0.278f));
    CHECK(s.camera.camera_to_world.m[2][3] == Approx(-0.8f));
    float3 red_cam = to_camera(s, centroid(mesh_with(s, "LeftWall")));
    float3 green_cam = to_camera(s, centroid(mesh_with(s, "RightWall")));
    CHECK(red_cam.z > 0);
    CHECK(red_cam.x < 0);
    CHECK(green_cam.x > 0);
    // The floor is below the image centre, the ceiling above.
    CHECK(to_camera(s, centroid(mesh_with(s, "Floor"))).y < 0);
    CHECK(to_camera(s, centroid(ceiling)).y > 0);
}
