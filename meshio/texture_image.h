// texture_image.h: reading the image of Texture "imagemap" "string filename".
//
// Formats: PNG, TGA, JPEG, BMP (8 bits; PNG also 16) through stb_image, decoded to linear by the
// texture's encoding (pbrt-v4 "encoding": "sRGB", the default, "linear" or "gamma <g>"); Radiance
// .hdr (linear, stb_image), PFM (pfm_io.h) and OpenEXR (the R, G, B channels of the main layer,
// or its Y channel; linear, the encoding does not apply, as in pbrt-v4). Grey images (1-channel
// PNG, Y-only EXR, "Pf" PFM) are replicated into rgb; alpha is ignored.
// Negative and non-finite values become 0.
#pragma once

#include "meshio/image_io.h" // lower_extension
#include "meshio/scene_desc.h"

#include <memory>
#include <string>
#include <vector>

namespace mltedit {

struct ImageEncoding {
    enum Kind { SRGB, Linear, Gamma } kind = SRGB;
    float gamma = 1; // Gamma: encoded = linear^(1 / gamma), so linear = encoded^gamma
};

// The pixels of an image file, 3 floats per pixel, row-major from the top-left.
struct RgbFile {
    int width = 0, height = 0;
    std::vector<float> rgb;
};

// Reads `path` by its extension: .exr (the main layer), .pfm, .hdr, anything else through stb_image
// decoded by `encoding`. Errors are SceneErrors at `where` naming `what` ("the texture image",
// "the environment map") and the file. The callers check the extension list they accept first.
void read_rgb_file(const std::string& path, const SourceLoc& where, const std::string& what,
                   ImageEncoding encoding, RgbFile& image);

// Loads `path`; `mean_channels` (float textures) stores the mean of r, g, b in all three. Throws
// SceneError at `where` when the file is missing, unreadable or of an unknown format.
std::shared_ptr<const TextureImage> load_texture_image(const std::string& path,
                                                       const SourceLoc& where,
                                                       ImageEncoding encoding, bool mean_channels);

} // namespace mltedit
