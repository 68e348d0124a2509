// transform.h: 4x4 matrix math for the pbrt transform directives, in double precision.
//
// Conventions follow pbrt: matrices are row-major and act on column vectors (p' = M p), and a
// directive post-multiplies the current transform (CTM = CTM * T), so the transform written last
// is applied to the geometry first. The parser keeps matrices in double and rounds to the float
// Transform of scene_desc.h only when it hands a camera over.
#pragma once

#include "meshio/scene_desc.h"

namespace mltedit {

struct Mat4 {
    double m[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
};

struct Vec3d {
    double x = 0, y = 0, z = 0;
};

Mat4 operator*(const Mat4& a, const Mat4& b);
Mat4 transpose(const Mat4& a);
// Inverse by Gauss-Jordan elimination with partial pivoting; false when singular.
bool inverse(const Mat4& a, Mat4& out);
// Determinant of the upper-left 3x3 block: negative when the transform swaps handedness.
double det3x3(const Mat4& a);

Mat4 translate(Vec3d d);
Mat4 scale(Vec3d s);
// Rotation by `degrees` about `axis` (normalized here), right-handed as pbrt's Rotate.
Mat4 rotate(double degrees, Vec3d axis);
// pbrt's LookAt: the camera-from-world matrix of a camera at `eye` looking at `look`. Camera +x
// is normalize(cross(up, dir)) (pbrt's left-handed camera space), +y the orthogonalized up, +z
// the viewing direction. False when dir is zero or parallel to up.
bool look_at(Vec3d eye, Vec3d look, Vec3d up, Mat4& out);
// pbrt's Transform/ConcatTransform argument: 16 numbers, column by column.
Mat4 from_pbrt_columns(const double v[16]);

Vec3d apply_point(const Mat4& m, Vec3d p);  // includes translation (and the projective divide)
Vec3d apply_vector(const Mat4& m, Vec3d v); // ignores translation
// Normals transform by the inverse transpose; pass the inverse of the point transform.
Vec3d apply_normal(const Mat4& inverse_of_m, Vec3d n);

Transform to_transform(const Mat4& m);

inline Vec3d to_vec3d(float3 v) {
    return Vec3d{v.x, v.y, v.z};
}
inline float3 to_float3(Vec3d v) {
    return make_float3(float(v.x), float(v.y), float(v.z));
}

} // namespace mltedit
