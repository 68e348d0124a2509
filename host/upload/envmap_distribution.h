// envmap.h (host): an environment map becomes the one float buffer that
// kernels/shared/light/envmap_sampling.h reads - header, pixels, and the luminance-proportional 2D
// piecewise-constant distribution (marginal CDF over rows, one conditional CDF per row).
#pragma once

#include "meshio/scene_desc.h"

#include <vector>

namespace mltedit {

// The buffer for `map` seen through the rotation light_to_world (LightDesc::light_to_world).
// Lat-long rows are weighted by sin(theta) at the row centre (pbrt-v3), so the solid-angle pdf
// is proportional to luminance for both mappings. CDFs are accumulated in double and rounded
// once; each ends at exactly 1.
std::vector<float> build_envmap_buffer(const EnvironmentMap& map, const Transform& light_to_world);

// Mean luminance of the map over the sphere of directions, (1 / 4 pi) * integral of Y d omega,
// for the light's power.
double envmap_mean_luminance(const EnvironmentMap& map);

} // namespace mltedit
