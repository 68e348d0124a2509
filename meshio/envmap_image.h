// envmap.h: reading the image of LightSource "infinite" "string filename".
//
// Formats: OpenEXR (the R, G, B channels of the main layer), PNG (8 or 16 bits, decoded from sRGB
// to linear as pbrt-v4 does for non-float images) and Radiance .hdr (linear). Negative values are
// clamped to zero (pbrt-v4's ClampZero).
//
// Which parameterisation: pbrt-v4's ImageInfiniteLight accepts only square images, which it maps
// with the equal-area octahedral mapping (Clarberg 2008; EqualAreaSquareToSphere); pbrt-v3's
// InfiniteAreaLight maps any image as latitude-longitude (u = phi / 2 pi, v = theta / pi, theta
// from +z). So a square image is equal-area and any other image lat-long - the only reading under
// which both versions' scenes load unchanged.
#pragma once

#include "meshio/scene_desc.h"

#include <memory>
#include <string>

namespace mltedit {

// Throws SceneError at `where` when the file is missing, unreadable, of an unknown format, or
// has no pixels.
std::shared_ptr<const EnvironmentMap> load_environment_map(const std::string& path,
                                                           const SourceLoc& where);

} // namespace mltedit
