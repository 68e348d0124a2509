// transform.cpp: 4x4 matrix math (see transform.h).
#include "meshio/transform.h"

#include <cmath>
#include <utility>

namespace mltedit {

namespace {

double length(Vec3d v) {
    return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
}

Vec3d normalized(Vec3d v) {
    double l = length(v);
    return Vec3d{v.x / l, v.y / l, v.z / l};
}

Vec3d cross(Vec3d a, Vec3d b) {
    return Vec3d{a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

} // namespace

Mat4 operator*(const Mat4& a, const Mat4& b) {
    Mat4 r;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            double s = 0;
            for (int k = 0; k < 4; ++k)
                s += a.m[i][k] * b.m[k][j];
            r.m[i][j] = s;
        }
    return r;
}

Mat4 transpose(const Mat4& a) {
    Mat4 r;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            r.m[i][j] = a.m[j][i];
    return r;
}

bool inverse(const Mat4& a, Mat4& out) {
    double w[4][8];
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            w[i][j] = a.m[i][j];
            w[i][j + 4] = i == j ? 1 : 0;
        }
    for (int col = 0; col < 4; ++col) {
        int pivot = col;
        for (int r = col + 1; r < 4; ++r)
            if (std::fabs(w[r][col]) > std::fabs(w[pivot][col])) pivot = r;
        if (w[pivot][col] == 0 || !std::isfinite(w[pivot][col])) return false;
        if (pivot != col)
            for (int j = 0; j < 8; ++j)
                std::swap(w[pivot][j], w[col][j]);
        double inv = 1 / w[col][col];
        for (int j = 0; j < 8; ++j)
            w[col][j] *= inv;
        for (int r = 0; r < 4; ++r) {
            if (r == col || w[r][col] == 0) continue;
            double f = w[r][col];
            for (int j = 0; j < 8; ++j)
                w[r][j] -= f * w[col][j];
        }
    }
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            out.m[i][j] = w[i][j + 4];
    return true;
}

double det3x3(const Mat4& a) {
    const double(*m)[4] = a.m;
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

Mat4 translate(Vec3d d) {
    Mat4 r;
    r.m[0][3] = d.x;
    r.m[1][3] = d.y;
    r.m[2][3] = d.z;
    return r;
}

Mat4 scale(Vec3d s) {
    Mat4 r;
    r.m[0][0] = s.x;
    r.m[1][1] = s.y;
    r.m[2][2] = s.z;
    return r;
}

Mat4 rotate(double degrees, Vec3d axis) {
    Vec3d a = normalized(axis);
    double theta = degrees * (M_PI / 180.0);
    double s = std::sin(theta), c = std::cos(theta);
    Mat4 r;
    // Rodrigues' formula, rows of R = c I + s [a]x + (1 - c) a a^T.
    r.m[0][0] = a.x * a.x + (1 - a.x * a.x) * c;
    r.m[0][1] = a.x * a.y * (1 - c) - a.z * s;
    r.m[0][2] = a.x * a.z * (1 - c) + a.y * s;
    r.m[1][0] = a.x * a.y * (1 - c) + a.z * s;
    r.m[1][1] = a.y * a.y + (1 - a.y * a.y) * c;
    r.m[1][2] = a.y * a.z * (1 - c) - a.x * s;
    r.m[2][0] = a.x * a.z * (1 - c) - a.y * s;
    r.m[2][1] = a.y * a.z * (1 - c) + a.x * s;
    r.m[2][2] = a.z * a.z + (1 - a.z * a.z) * c;
    return r;
}

bool look_at(Vec3d eye, Vec3d look, Vec3d up, Mat4& out) {
    Vec3d d{look.x - eye.x, look.y - eye.y, look.z - eye.z};
    if (length(d) == 0 || length(up) == 0) return false;
    Vec3d dir = normalized(d);
    Vec3d right_unnormalized = cross(normalized(up), dir);
    if (length(right_unnormalized) < 1e-12) return false;
    Vec3d right = normalized(right_unnormalized);
    Vec3d new_up = cross(dir, right);
    // world-from-camera has the camera axes and position as its columns.
    Mat4 world_from_camera;
    const Vec3d cols[4] = {right, new_up, dir, eye};
    for (int j = 0; j < 4; ++j) {
        world_from_camera.m[0][j] = cols[j].x;
        world_from_camera.m[1][j] = cols[j].y;
        world_from_camera.m[2][j] = cols[j].z;
        world_from_camera.m[3][j] = j == 3 ? 1 : 0;
    }
    return inverse(world_from_camera, out);
}

Mat4 from_pbrt_columns(const double v[16]) {
    Mat4 r;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            r.m[i][j] = v[j * 4 + i];
    return r;
}

Vec3d apply_point(const Mat4& m, Vec3d p) {
    double x = m.m[0][0] * p.x + m.m[0][1] * p.y + m.m[0][2] * p.z + m.m[0][3];
    double y = m.m[1][0] * p.x + m.m[1][1] * p.y + m.m[1][2] * p.z + m.m[1][3];
    double z = m.m[2][0] * p.x + m.m[2][1] * p.y + m.m[2][2] * p.z + m.m[2][3];
    double w = m.m[3][0] * p.x + m.m[3][1] * p.y + m.m[3][2] * p.z + m.m[3][3];
    if (w == 1 || w == 0) return Vec3d{x, y, z};
    return Vec3d{x / w, y / w, z / w};
}

Vec3d apply_vector(const Mat4& m, Vec3d v) {
    return Vec3d{m.m[0][0] * v.x + m.m[0][1] * v.y + m.m[0][2] * v.z,
                 m.m[1][0] * v.x + m.m[1][1] * v.y + m.m[1][2] * v.z,
                 m.m[2][0] * v.x + m.m[2][1] * v.y + m.m[2][2] * v.z};
}

Vec3d apply_normal(const Mat4& inv, Vec3d n) {
    // (M^-1)^T n: column i of the inverse dotted with n.
    return Vec3d{inv.m[0][0] * n.x + inv.m[1][0] * n.y + inv.m[2][0] * n.z,
                 inv.m[0][1] * n.x + inv.m[1][1] * n.y + inv.m[2][1] * n.z,
                 inv.m[0][2] * n.x + inv.m[1][2] * n.y + inv.m[2][2] * n.z};
}

Transform to_transform(const Mat4& m) {
    Transform t;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            t.m[i][j] = float(m.m[i][j]);
    return t;
}

} // namespace mltedit
