// camera.h: pbrt's perspective camera. Camera space has +z forward, +y up, +x right; the screen
// window maps raster (0, 0) to (xmin, ymax), as pbrt's screenFromRaster does, and fov spans the
// shorter image axis.
#ifndef MLTEDIT_CAMERA_H
#define MLTEDIT_CAMERA_H

#include "kernels/shared/geometry/intersect.h"
#include "kernels/shared/core/types.h"

// Primary ray through raster position (x, y) in [0, width) x [0, height).
MLT_FN Ray camera_ray(const SceneInfo* info, float2 raster) {
    float sx =
        info->screen[0] + (raster.x / (float)info->width) * (info->screen[1] - info->screen[0]);
    float sy =
        info->screen[3] - (raster.y / (float)info->height) * (info->screen[3] - info->screen[2]);
    float3 d = normalize(make_float3(sx * info->tan_half_fov, sy * info->tan_half_fov, 1.0f));
    const float* m = info->cam_to_world;
    Ray ray;
    ray.o = make_float3(m[3], m[7], m[11]);
    ray.d = normalize(make_float3(m[0] * d.x + m[1] * d.y + m[2] * d.z,
                                  m[4] * d.x + m[5] * d.y + m[6] * d.z,
                                  m[8] * d.x + m[9] * d.y + m[10] * d.z));
    ray.tmax = MLT_INF;
    return ray;
}

#endif // MLTEDIT_CAMERA_H
