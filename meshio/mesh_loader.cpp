// mesh_loader.cpp: PLY and OBJ through OpenMesh's readers into a polygon soup (see mesh_loader.h).
#include "meshio/mesh_loader.h"

#include "meshio/ply_check.h"

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <cstring>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <sstream>
#include <map>
#include <tuple>

namespace mltedit {

namespace {

using OpenMesh::EdgeHandle;
using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::Vec2f;
using OpenMesh::Vec3d;
using OpenMesh::Vec3f;
using OpenMesh::Vec3uc;
using OpenMesh::Vec4f;
using OpenMesh::Vec4uc;
using OpenMesh::VertexHandle;
using OpenMesh::Attributes::StatusInfo;

// Collects what a reader reports, with no topology: faces are kept as raw vertex indices (even
// invalid ones, which load_mesh_file reports with the file's face number).
class SoupImporter : public OpenMesh::IO::BaseImporter {
  public:
    std::vector<Vec3f> points;
    std::vector<Vec3f> normals;
    std::vector<Vec2f> texcoords;
    bool has_normals = false, has_texcoords = false;
    std::vector<int> corners;          // vertex index of every face corner
    std::vector<size_t> face_begin{0}; // face f has corners [face_begin[f], face_begin[f + 1])
    std::vector<Vec2f> corner_uv;      // per corner, valid where corner_has_uv
    std::vector<bool> corner_has_uv;

    VertexHandle add_vertex(const Vec3f& p) override {
        points.push_back(p);
        normals.emplace_back(0, 0, 0);
        texcoords.emplace_back(0, 0);
        return VertexHandle(int(points.size()) - 1);
    }
    VertexHandle add_vertex() override { return add_vertex(Vec3f(0, 0, 0)); }
    FaceHandle add_face(const VHandles& v) override {
        for (const VertexHandle& h : v) {
            corners.push_back(h.idx());
            corner_uv.emplace_back(0, 0);
            corner_has_uv.push_back(false);
        }
        face_begin.push_back(corners.size());
        return FaceHandle(int(face_begin.size()) - 2);
    }
    void add_face_texcoords(FaceHandle fh, VertexHandle, const std::vector<Vec2f>& uv) override {
        if (!fh.is_valid() || size_t(fh.idx()) + 1 >= face_begin.size()) return;
        size_t begin = face_begin[fh.idx()], end = face_begin[fh.idx() + 1];
        if (uv.size() != end - begin)
            return; // the reader dropped corners; keep the per-vertex coordinates
        for (size_t i = begin; i < end; ++i) {
            corner_uv[i] = uv[i - begin];
            corner_has_uv[i] = true;
        }
    }
    void set_point(VertexHandle v, const Vec3f& p) override {
        if (valid(v)) points[v.idx()] = p;
    }
    void set_normal(VertexHandle v, const Vec3f& n) override {
        if (valid(v)) {
            normals[v.idx()] = n;
            has_normals = true;
        }
    }
    void set_normal(VertexHandle v, const Vec3d& n) override { set_normal(v, Vec3f(n)); }
    void set_texcoord(VertexHandle v, const Vec2f& t) override {
        if (valid(v)) {
            texcoords[v.idx()] = t;
            has_texcoords = true;
        }
    }
    size_t n_vertices() const override { return points.size(); }
    size_t n_faces() const override { return face_begin.size() - 1; }
    size_t n_edges() const override { return 0; }

    // Everything else a reader may report (colours, status, half-edge data) is not needed.
    HalfedgeHandle add_edge(VertexHandle, VertexHandle) override { return HalfedgeHandle(); }
    FaceHandle add_face(HalfedgeHandle) override { return FaceHandle(); }
    void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<Vec3f>&) override {}
    void set_face_texindex(FaceHandle, int) override {}
    void set_halfedge(VertexHandle, HalfedgeHandle) override {}
    void set_color(VertexHandle, const Vec3uc&) override {}
    void set_color(VertexHandle, const Vec4uc&) override {}
    void set_color(VertexHandle, const Vec3f&) override {}
    void set_color(VertexHandle, const Vec4f&) override {}
    void set_status(VertexHandle, const StatusInfo&) override {}
    void set_next(HalfedgeHandle, HalfedgeHandle) override {}
    void set_face(HalfedgeHandle, FaceHandle) override {}
    void request_face_texcoords2D() override {}
    void set_texcoord(HalfedgeHandle, const Vec2f&) override {}
    void set_texcoord(VertexHandle, const Vec3f&) override {}
    void set_texcoord(HalfedgeHandle, const Vec3f&) override {}
    void set_status(HalfedgeHandle, const StatusInfo&) override {}
    void set_color(EdgeHandle, const Vec3uc&) override {}
    void set_color(EdgeHandle, const Vec4uc&) override {}
    void set_color(EdgeHandle, const Vec3f&) override {}
    void set_color(EdgeHandle, const Vec4f&) override {}
    void set_status(EdgeHandle, const StatusInfo&) override {}
    void set_normal(FaceHandle, const Vec3f&) override {}
    void set_normal(FaceHandle, const Vec3d&) override {}
    void set_color(FaceHandle, const Vec3uc&) override {}
    void set_color(FaceHandle, const Vec4uc&) override {}
    void set_color(FaceHandle, const Vec3f&) override {}
    void set_color(FaceHandle, const Vec4f&) override {}
    void set_status(FaceHandle, const StatusInfo&) override {}
    void add_texture_information(int, std::string) override {}

  private:
    bool valid(VertexHandle v) const { return v.idx() >= 0 && size_t(v.idx()) < points.size(); }
};

std::string lowercase_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext)
        c = char(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    return ext;
}

// OpenMesh's error stream, redirected once from stderr into a buffer that our messages quote.
// Once: mostream::disconnect drops its target object without deleting it, 16 bytes a call, which
// connecting and disconnecting around every read leaked (found by tests/fuzz).
std::ostringstream& openmesh_errors() {
    static std::ostringstream* captured = [] {
        auto* s = new std::ostringstream; // reachable for the process's life
        omerr().disconnect(std::cerr);
        omerr().connect(*s);
        return s;
    }();
    return *captured;
}

// Runs OpenMesh's reader with its error stream captured for our message.
bool read_with_openmesh(const std::string& path, SoupImporter& importer, std::string& log) {
    static std::mutex one_reader; // the captured stream is shared
    std::lock_guard<std::mutex> lock(one_reader);
    OpenMesh::IO::Options options;
    options += OpenMesh::IO::Options::VertexNormal;
    options += OpenMesh::IO::Options::VertexTexCoord;
    options += OpenMesh::IO::Options::FaceTexCoord;
    std::ostringstream& captured = openmesh_errors();
    captured.str("");
    bool ok = OpenMesh::IO::IOManager().read(path, importer, options);
    omerr() << std::flush;
    log = captured.str();
    while (!log.empty() && (log.back() == '\n' || log.back() == ' '))
        log.pop_back();
    return ok;
}

float3 to_float3(const Vec3f& v) {
    return make_float3(v[0], v[1], v[2]);
}

} // namespace

MeshData load_mesh_file(const std::string& path, const SourceLoc& where) {
    std::string ext = lowercase_extension(path);
    if (ext != ".ply" && ext != ".obj")
        throw SceneError(where, "unsupported mesh file '" + path + "' (expected .ply or .obj)");
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw SceneError(where, "mesh file '" + path + "' does not exist");

    if (ext == ".ply") check_ply_file(path, where); // before OpenMesh trusts it

    SoupImporter soup;
    std::string log;
    if (!read_with_openmesh(path, soup, log))
        throw SceneError(where, "cannot read mesh file '" + path + "'" +
                                    (log.empty() ? std::string() : " (OpenMesh: " + log + ")"));

    MeshData mesh;
    mesh.polygons = soup.n_faces();
    const size_t num_vertices = soup.points.size();
    bool any_corner_uv = false;
    for (bool b : soup.corner_has_uv)
        any_corner_uv = any_corner_uv || b;

    // With per-corner texture coordinates (OBJ "f v/vt"), a vertex is split for every distinct
    // coordinate it carries, so that no corner loses its own.
    std::map<std::tuple<int, uint32_t, uint32_t>, uint32_t> split;
    auto output_vertex = [&](size_t corner) -> uint32_t {
        int v = soup.corners[corner];
        if (!any_corner_uv) return uint32_t(v);
        Vec2f uv = soup.corner_has_uv[corner] ? soup.corner_uv[corner] : soup.texcoords[v];
        uint32_t ubits, vbits;
        std::memcpy(&ubits, &uv[0], 4);
        std::memcpy(&vbits, &uv[1], 4);
        auto key = std::make_tuple(v, ubits, vbits);
        auto it = split.find(key);
        if (it != split.end()) return it->second;
        uint32_t index = uint32_t(mesh.p.size());
        mesh.p.push_back(to_float3(soup.points[v]));
        if (soup.has_normals) mesh.n.push_back(to_float3(soup.normals[v]));
        mesh.uv.push_back(make_float2(uv[0], uv[1]));
        split.emplace(key, index);
        return index;
    };

    if (!any_corner_uv) {
        for (size_t v = 0; v < num_vertices; ++v) {
            mesh.p.push_back(to_float3(soup.points[v]));
            if (soup.has_normals) mesh.n.push_back(to_float3(soup.normals[v]));
            if (soup.has_texcoords)
                mesh.uv.push_back(make_float2(soup.texcoords[v][0], soup.texcoords[v][1]));
        }
    }

    for (size_t f = 0; f + 1 < soup.face_begin.size(); ++f) {
        size_t begin = soup.face_begin[f], end = soup.face_begin[f + 1];
        for (size_t c = begin; c < end; ++c) {
            int v = soup.corners[c];
            if (v < 0 || size_t(v) >= num_vertices)
                throw SceneError(where, "mesh file '" + path + "': face " + std::to_string(f) +
                                            " uses vertex " + std::to_string(v) +
                                            ", but there are " + std::to_string(num_vertices) +
                                            " vertices");
        }
        if (end - begin < 3) continue;
        // Fan triangulation: exact for the convex polygons scene exporters write.
        uint32_t first = output_vertex(begin);
        for (size_t c = begin + 1; c + 1 < end; ++c) {
            uint32_t b = output_vertex(c), d = output_vertex(c + 1);
            mesh.indices.insert(mesh.indices.end(), {first, b, d});
        }
    }
    if (mesh.indices.empty()) throw SceneError(where, "mesh file '" + path + "' has no triangles");
    return mesh;
}

} // namespace mltedit
