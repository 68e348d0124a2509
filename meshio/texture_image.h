// texture_image.h: reading the image of Texture "imagemap" "string filename".
//
// Formats: PNG, TGA, JPEG, BMP (8 bits; PNG also 16) through stb_image, decoded to linear by the
// texture's encoding (pbrt-v4 "encoding": "sRGB", the default, "linear" or "gamma <g>"); Radiance
// .hdr (linear, stb_image) and OpenEXR (the R, G, B channels of the main layer; linear, the
// encoding does not apply, as in pbrt-v4). Grey images are replicated into rgb; alpha is ignored.
// Negative and non-finite values become 0.
#pragma once

#include "scene_desc.h"

#include <memory>
#include <string>

namespace mltedit {

struct ImageEncoding {
    enum Kind { SRGB, Linear, Gamma } kind = SRGB;
    float gamma = 1; // Gamma: encoded = linear^(1 / gamma), so linear = encoded^gamma
};

// Loads `path`; `mean_channels` (float textures) stores the mean of r, g, b in all three. Throws
// SceneError at `where` when the file is missing, unreadable or of an unknown format.
std::shared_ptr<const TextureImage> load_texture_image(const std::string& path,
                                                       const SourceLoc& where,
                                                       ImageEncoding encoding, bool mean_channels);

} // namespace mltedit
