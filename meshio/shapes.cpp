// shapes.cpp: the Shape directive - triangle meshes (inline, PLY, OBJ) and spheres, to world space.
//
// Parameters understood (pbrt-v4 names, pbrt-v3 aliases in parentheses):
//   trianglemesh  point3 P (required), normal N, point2 uv (st; or pbrt-v3 float arrays),
//                 integer indices (may be omitted for exactly 3 vertices)
//   plymesh       string filename (required); displacement/edgelength warn: not honoured
//   objmesh       string filename (required); mltedit's extension, pbrt has no OBJ shape
//   sphere        float radius = 1; zmin/zmax/phimax only at their full-sphere values
//   disk          float height = 0, radius = 1, innerradius = 0, phimax = 360
//   cylinder      float radius = 1, zmin = -1, zmax = 1, phimax = 360
//   bilinearmesh  point3 P (required), integer indices (4 per patch: p00 p10 p01 p11; may be
//                 omitted for exactly 4 vertices), normal N, point2 uv
//   every shape   float/texture alpha: ignored with a warning (no alpha masks), unless float 1
// Positions go through the CTM, normals through its inverse transpose (then normalized).
// flip_normals = ReverseOrientation xor (det of the CTM's 3x3 < 0), as pbrt's
// transformSwapsHandedness.
//
// Disks and cylinders are tessellated on the host: kSegmentsPerTurn = 256 segments per full turn
// of phi (at least one), one ring of quads (both are ruled surfaces, exact along the other
// parameter). The polygon inscribed in a circle of radius r with N = 256 segments per turn
// deviates from it by at most r (1 - cos(pi / N)) = 7.5e-5 r and has the area
// (N / 2) r^2 sin(2 pi / N), 1 - 1.0e-4 of pi r^2 (a cylinder's lateral area: 1 - 2.5e-5 of
// 2 pi r h). Cylinders carry smooth shading normals (the exact ones at the vertices); disks are
// flat. pbrt-v4 orients quadrics by their object-space normal (+z for disks, outwards for
// cylinders) flipped by ReverseOrientation xor transformSwapsHandedness *before* the normal
// transform, which differs from a triangle mesh's rule under a reflection; the tessellation
// reproduces pbrt-v4's orientation. Bilinear patches become two triangles each, (p00, p10, p11)
// and (p00, p11, p01), oriented as pbrt-v4's patch normal cross(dp/du, dp/dv).
#include "meshio/material_make.h"
#include "meshio/mesh_loader.h"
#include "meshio/parser.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace mltedit {

namespace {

bool finite3(float3 v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

constexpr int kSegmentsPerTurn = 256;

// Segments for an arc of phimax degrees.
int arc_segments(float phimax) {
    return std::max(1, int(std::ceil(kSegmentsPerTurn * double(phimax) / 360.0 - 1e-9)));
}

// pbrt-v4's phimax parameter: clamped to [0, 360] degrees; 0 is an empty shape, refused here.
float get_phimax(const ParamList& params) {
    float phimax = params.get_float("phimax", 360);
    if (const Param* p = params.find("phimax"); p && !(phimax > 0 && phimax <= 360))
        params.fail(*p, fmt::format("must lie in (0, 360] degrees (got {})", phimax));
    return phimax;
}

} // namespace

bool is_similarity(const Mat4& m, double* s) {
    Vec3d col[3];
    for (int j = 0; j < 3; ++j)
        col[j] = Vec3d{m.m[0][j], m.m[1][j], m.m[2][j]};
    auto dot3 = [](Vec3d a, Vec3d b) { return a.x * b.x + a.y * b.y + a.z * b.z; };
    double s2 = dot3(col[0], col[0]);
    const double tol = 1e-4 * s2;
    bool similarity =
        s2 > 0 && m.m[3][0] == 0 && m.m[3][1] == 0 && m.m[3][2] == 0 && m.m[3][3] == 1;
    for (int j = 1; j < 3 && similarity; ++j)
        similarity = std::fabs(dot3(col[j], col[j]) - s2) <= tol;
    for (int i = 0; i < 3 && similarity; ++i)
        for (int j = i + 1; j < 3 && similarity; ++j)
            similarity = std::fabs(dot3(col[i], col[j])) <= tol;
    *s = std::sqrt(s2);
    return similarity;
}

std::vector<TriangleMeshDesc>& SceneParser::mesh_target() {
    return open_object_.empty() ? scene_.meshes : objects_.at(open_object_).meshes;
}

std::vector<SphereDesc>& SceneParser::sphere_target() {
    return open_object_.empty() ? scene_.spheres : objects_.at(open_object_).spheres;
}

void SceneParser::check_shape_area_light(const SourceLoc& loc) {
    if (open_object_.empty() || !state_.has_area_light) return;
    throw SceneError(loc, "Shape inside the definition of object \"" + open_object_ +
                              "\" with the AreaLightSource of " + state_.area_light.loc.str() +
                              " in force: area lights in object instances are not supported "
                              "(pbrt-v4 does not support them either)");
}

int SceneParser::current_material() {
    if (state_.material >= 0) return state_.material;
    if (default_material_ < 0) {
        // pbrt's default before any Material directive: diffuse, reflectance 0.5.
        default_material_ = int(scene_.materials.size());
        scene_.materials.push_back(diffuse_material(make_float3(0.5f, 0.5f, 0.5f)));
        scene_.material_names.push_back("");
        scene_.material_locs.push_back(SourceLoc{});
    }
    return default_material_;
}

int SceneParser::current_area_light() {
    if (!state_.has_area_light) return -1;
    if (state_.area_light_index < 0) {
        state_.area_light_index = int(scene_.area_lights.size());
        scene_.area_lights.push_back(state_.area_light);
    }
    return state_.area_light_index;
}

bool SceneParser::shape_flips() const {
    return state_.reverse_orientation != (det3x3(state_.ctm) < 0);
}

void SceneParser::shape(const Token& word, Lexer& lexer, const std::string& base_dir) {
    require_world(word);
    Token type = expect_string(lexer, word, "a shape type");
    ParamList params = ParamList::parse(lexer);
    params.set_context("Shape \"" + type.text + "\"");
    const std::string& t = type.text;
    check_shape_area_light(word.loc);
    if (const Param* alpha = params.find("alpha")) {
        bool opaque =
            alpha->type == ParamType::Float && alpha->numbers.size() == 1 && alpha->numbers[0] == 1;
        if (!opaque)
            warn(alpha->loc, "parameter \"" + alpha->decl() + "\" of " + params.context() +
                                 " is ignored: mltedit has no alpha masks (the shape is opaque)");
    }

    if (t == "sphere") {
        add_sphere(params, word.loc);
    } else if (t == "disk") {
        add_disk(params, word.loc);
    } else if (t == "cylinder") {
        add_cylinder(params, word.loc);
    } else if (t == "bilinearmesh") {
        add_bilinear_mesh(params, word.loc);
    } else if (t == "trianglemesh") {
        TriangleMeshDesc mesh;
        std::vector<float3> p = params.get_point3s("P");
        if (p.empty())
            throw SceneError(word.loc, "Shape \"trianglemesh\" needs the parameter \"point3 P\"");
        std::vector<float3> n = params.get_normals("N");
        if (!n.empty() && n.size() != p.size())
            params.fail(*params.find("N"),
                        fmt::format("has {} normals for {} vertices", n.size(), p.size()));
        const char* uv_name = params.has("uv") ? "uv" : "st";
        mesh.uv = params.get_point2s(uv_name);
        if (!mesh.uv.empty() && mesh.uv.size() != p.size())
            params.fail(*params.find(uv_name), fmt::format("has {} coordinates for {} vertices",
                                                           mesh.uv.size(), p.size()));
        if (const Param* idx = params.find("indices")) {
            std::vector<int> indices = params.get_ints("indices");
            if (indices.size() % 3 != 0)
                params.fail(*idx,
                            fmt::format("needs a multiple of 3 values, got {}", indices.size()));
            for (size_t i = 0; i < indices.size(); ++i)
                if (indices[i] < 0 || size_t(indices[i]) >= p.size())
                    params.fail(*idx, fmt::format("has index {} (value {} of {}) outside the {} "
                                                  "vertices",
                                                  indices[i], i + 1, indices.size(), p.size()));
            mesh.indices.assign(indices.begin(), indices.end());
        } else if (p.size() == 3) {
            mesh.indices = {0, 1, 2};
        } else {
            throw SceneError(word.loc, fmt::format("Shape \"trianglemesh\" needs \"integer "
                                                   "indices\" (it has {} vertices, not 3)",
                                                   p.size()));
        }
        add_mesh(std::move(mesh), p, n, word.loc);
    } else if (t == "plymesh" || t == "objmesh") {
        const Param* file = params.find("filename");
        if (!file)
            throw SceneError(word.loc, "Shape \"" + t +
                                           "\" needs the parameter \"string "
                                           "filename\"");
        std::string name = params.get_string("filename", "");
        std::filesystem::path path(name);
        if (!path.is_absolute() && !base_dir.empty()) path = std::filesystem::path(base_dir) / path;
        for (const char* unsupported : {"displacement", "edgelength"})
            if (const Param* p = params.find(unsupported))
                warn(p->loc, "parameter \"" + p->decl() + "\" of " + params.context() +
                                 " is not honoured (no displacement)");
        MeshData data = load_mesh_file(path.lexically_normal().string(), file->loc);
        TriangleMeshDesc mesh;
        mesh.uv = std::move(data.uv);
        mesh.indices = std::move(data.indices);
        add_mesh(std::move(mesh), data.p, data.n, word.loc);
    } else {
        std::string message = "Shape \"" + t +
                              "\" is not supported (supported: trianglemesh, "
                              "plymesh, objmesh, bilinearmesh, sphere, disk, cylinder)";
        if (!options_.lenient) throw SceneError(type.loc, message);
        params.mark_all_used();
        warn(type.loc, message + "; skipped");
    }
    report_unused(params);
}

void SceneParser::add_mesh(TriangleMeshDesc mesh, const std::vector<float3>& p,
                           const std::vector<float3>& n, const SourceLoc& loc) {
    Mat4 inv;
    if (!inverse(state_.ctm, inv))
        throw SceneError(loc, "the current transform is singular (a zero scale?)");
    mesh.p.reserve(p.size());
    for (float3 v : p) {
        float3 w = to_float3(apply_point(state_.ctm, to_vec3d(v)));
        if (!finite3(v) || !finite3(w))
            throw SceneError(loc, "mesh has a non-finite vertex position");
        mesh.p.push_back(w);
    }
    bool normals_ok = true;
    for (float3 v : n) {
        Vec3d w = apply_normal(inv, to_vec3d(v));
        double len = std::sqrt(w.x * w.x + w.y * w.y + w.z * w.z);
        if (!(len > 0) || !std::isfinite(len)) {
            normals_ok = false;
            break;
        }
        mesh.n.push_back(to_float3(Vec3d{w.x / len, w.y / len, w.z / len}));
    }
    if (!normals_ok) {
        mesh.n.clear();
        warn(loc, "mesh has zero-length or non-finite normals; its shading normals are dropped");
    }
    mesh.material = current_material();
    mesh.area_light = current_area_light();
    mesh.flip_normals = shape_flips();
    mesh.loc = loc;
    mesh_target().push_back(std::move(mesh));
}

void SceneParser::add_sphere(const ParamList& params, const SourceLoc& loc) {
    float radius = params.get_float("radius", 1, Range::Positive);
    float zmin = params.get_float("zmin", -radius);
    float zmax = params.get_float("zmax", radius);
    float phimax = params.get_float("phimax", 360);
    if (zmin > -radius || zmax < radius || phimax < 360)
        throw SceneError(loc, "partial spheres (zmin, zmax, phimax) are not supported; only the "
                              "full sphere");

    // A sphere stays a sphere only under a similarity: orthogonal columns of equal length.
    const Mat4& m = state_.ctm;
    double scale_factor = 0;
    if (!is_similarity(m, &scale_factor))
        throw SceneError(loc, "Shape \"sphere\" under a non-uniform scale, shear or projection "
                              "is not supported (the current transform must be a similarity)");

    SphereDesc sphere;
    sphere.center = to_float3(apply_point(m, Vec3d{0, 0, 0}));
    sphere.radius = float(radius * scale_factor);
    sphere.material = current_material();
    sphere.area_light = current_area_light();
    sphere.flip_normals = shape_flips();
    sphere.loc = loc;
    sphere_target().push_back(sphere);
}

void SceneParser::add_disk(const ParamList& params, const SourceLoc& loc) {
    float height = params.get_float("height", 0);
    float radius = params.get_float("radius", 1, Range::Positive);
    float inner = params.get_float("innerradius", 0, Range::NonNegative);
    if (const Param* p = params.find("innerradius"); p && !(inner < radius))
        params.fail(*p, fmt::format("must be below the radius {} (got {})", radius, inner));
    float phimax = get_phimax(params);
    const int n = arc_segments(phimax);
    const double phi_max = double(phimax) * M_PI / 180.0;

    // Rings of n + 1 vertices (the seam is duplicated, for uv), outer then inner (or the centre).
    // pbrt-v4's disk uv: u = phi / phimax, v = (radius - r) / (radius - innerradius).
    TriangleMeshDesc mesh;
    std::vector<float3> p;
    for (int i = 0; i <= n; ++i) {
        double phi = phi_max * i / n;
        p.push_back(to_float3(Vec3d{radius * std::cos(phi), radius * std::sin(phi), height}));
        mesh.uv.push_back(make_float2(float(double(i) / n), 0));
    }
    const uint32_t ring = uint32_t(n + 1);
    if (inner > 0) {
        for (int i = 0; i <= n; ++i) {
            double phi = phi_max * i / n;
            p.push_back(to_float3(Vec3d{inner * std::cos(phi), inner * std::sin(phi), height}));
            mesh.uv.push_back(make_float2(float(double(i) / n), 1));
        }
        for (uint32_t i = 0; i < uint32_t(n); ++i) {
            uint32_t o0 = i, o1 = i + 1, i0 = ring + i, i1 = ring + i + 1;
            // Counter-clockwise seen from +z: cross(p1 - p0, p2 - p0) points along +z.
            mesh.indices.insert(mesh.indices.end(), {i0, o0, o1, i0, o1, i1});
        }
    } else {
        p.push_back(make_float3(0, 0, height));
        mesh.uv.push_back(make_float2(0.5f, 1));
        for (uint32_t i = 0; i < uint32_t(n); ++i)
            mesh.indices.insert(mesh.indices.end(), {ring, i, i + 1});
    }
    add_mesh(std::move(mesh), p, {}, loc);
    mesh_target().back().flip_normals = state_.reverse_orientation;
}

void SceneParser::add_cylinder(const ParamList& params, const SourceLoc& loc) {
    float radius = params.get_float("radius", 1, Range::Positive);
    float zmin = params.get_float("zmin", -1);
    float zmax = params.get_float("zmax", 1);
    if (zmin == zmax)
        throw SceneError(loc,
                         fmt::format("Shape \"cylinder\" needs zmin != zmax (both are {})", zmin));
    if (zmin > zmax) std::swap(zmin, zmax); // pbrt-v4 takes min and max of the two
    float phimax = get_phimax(params);
    const int n = arc_segments(phimax);
    const double phi_max = double(phimax) * M_PI / 180.0;

    // pbrt-v4 flips a quadric's object-space normal by ReverseOrientation xor handedness; the
    // shading normals carry that orientation (the geometric normal follows them).
    const double sign = shape_flips() ? -1 : 1;
    TriangleMeshDesc mesh;
    std::vector<float3> p, nrm;
    for (int i = 0; i <= n; ++i) {
        double phi = phi_max * i / n;
        double c = std::cos(phi), s = std::sin(phi);
        for (float z : {zmin, zmax}) {
            p.push_back(to_float3(Vec3d{radius * c, radius * s, z}));
            nrm.push_back(to_float3(Vec3d{sign * c, sign * s, 0}));
            // pbrt-v4's cylinder uv: u = phi / phimax, v = (z - zmin) / (zmax - zmin).
            mesh.uv.push_back(make_float2(float(double(i) / n), z == zmin ? 0.0f : 1.0f));
        }
    }
    for (uint32_t i = 0; i < uint32_t(n); ++i) {
        uint32_t a = 2 * i, b = 2 * i + 2, c = 2 * i + 3, d = 2 * i + 1; // (phi, z) corners
        // cross(dp/dphi, dp/dz) points outwards: (a, b, c) and (a, c, d) wind that way.
        mesh.indices.insert(mesh.indices.end(), {a, b, c, a, c, d});
    }
    add_mesh(std::move(mesh), p, nrm, loc);
    mesh_target().back().flip_normals = state_.reverse_orientation;
}

void SceneParser::add_bilinear_mesh(const ParamList& params, const SourceLoc& loc) {
    std::vector<float3> p = params.get_point3s("P");
    if (p.empty()) throw SceneError(loc, "Shape \"bilinearmesh\" needs the parameter \"point3 P\"");
    std::vector<float3> n = params.get_normals("N");
    if (!n.empty() && n.size() != p.size())
        params.fail(*params.find("N"),
                    fmt::format("has {} normals for {} vertices", n.size(), p.size()));
    TriangleMeshDesc mesh;
    mesh.uv = params.get_point2s("uv");
    if (!mesh.uv.empty() && mesh.uv.size() != p.size())
        params.fail(*params.find("uv"),
                    fmt::format("has {} coordinates for {} vertices", mesh.uv.size(), p.size()));
    std::vector<int> indices;
    if (const Param* idx = params.find("indices")) {
        indices = params.get_ints("indices");
        if (indices.size() % 4 != 0)
            params.fail(*idx, fmt::format("needs a multiple of 4 values (p00 p10 p01 p11 per "
                                          "patch), got {}",
                                          indices.size()));
        for (size_t i = 0; i < indices.size(); ++i)
            if (indices[i] < 0 || size_t(indices[i]) >= p.size())
                params.fail(*idx, fmt::format("has index {} (value {} of {}) outside the {} "
                                              "vertices",
                                              indices[i], i + 1, indices.size(), p.size()));
    } else if (p.size() == 4) {
        indices = {0, 1, 2, 3};
    } else {
        throw SceneError(loc, fmt::format("Shape \"bilinearmesh\" needs \"integer indices\" "
                                          "(it has {} vertices, not 4)",
                                          p.size()));
    }
    for (size_t q = 0; q < indices.size(); q += 4) {
        uint32_t p00 = indices[q], p10 = indices[q + 1], p01 = indices[q + 2], p11 = indices[q + 3];
        mesh.indices.insert(mesh.indices.end(), {p00, p10, p11, p00, p11, p01});
    }
    add_mesh(std::move(mesh), p, n, loc);
}

} // namespace mltedit
