// image_io.h: reading and writing images: multi-layer float EXR, and 8-bit PNG previews.
//
// Pixels are row-major from the top-left, three floats (R, G, B) per pixel. Every write goes to
// "path.tmp-<pid>" in the target folder and is renamed into place only when complete, so a failed
// or interrupted write never leaves a partial file under the final name.
#pragma once

#include "meshio/atomic_file.h"

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace mltedit {

// One RGB layer. Name "" is the main image (EXR channels R, G, B); any other name maps to the
// channels name.R, name.G, name.B.
struct ImageLayer {
    std::string name;
    std::vector<float> rgb; // 3 * width * height
};

struct Image {
    int width = 0, height = 0;
    std::vector<ImageLayer> layers;
    std::map<std::string, std::string> metadata; // EXR string attributes
    bool half =
        false; // write_exr: 16-bit half channels instead of 32-bit float (read: always float)

    const ImageLayer* find_layer(const std::string& name) const; // nullptr when absent
};

// Any failure to read or write an image; what() names the file.
class ImageError : public std::runtime_error {
    using runtime_error::runtime_error;
};

// 32-bit float (or, with Image.half, 16-bit half) channels for every layer, metadata as string
// attributes, ZIP compression.
// With `set`, the file is only written to its temporary name; set->commit_all() puts it in place.
void write_exr(const std::string& path, const Image& image, OutputSet* set = nullptr);

// Threads that compress and decompress EXR line blocks (OpenEXR's global pool): by default one
// per hardware thread. The file's bytes do not depend on it. bench_exr_write sets it to compare.
int exr_threads();
void set_exr_threads(int threads);

// Groups the channels X.R, X.G, X.B into layer X (and R, G, B into layer ""), in channel-name
// order. A group with a Y channel and none of R, G, B (a luminance-only image, 1 channel) becomes
// a grey layer, Y in all three. Other groups (alpha, depth, positions) are ignored.
Image read_exr(const std::string& path);

// An image file by its extension: .pfm (pfm_io.h) or, otherwise, OpenEXR (read_exr). For the
// commands that take images (--source, diff).
Image read_image_file(const std::string& path);

// The extension of `path`, lower case, with its dot ("" when none).
std::string lower_extension(const std::string& path);

// The sRGB transfer function (IEC 61966-2-1) of a linear value clamped to [0, 1]; NaN gives 0.
float srgb_encode(float linear);
// Its inverse, for a value in [0, 1] (8- and 16-bit images).
float srgb_decode(float encoded);
// srgb_encode, quantised to 8 bits with rounding.
uint8_t srgb_encode_8bit(float linear);

// Linear RGB to an 8-bit sRGB PNG.
void write_png_srgb(const std::string& path, const std::vector<float>& rgb, int width, int height,
                    OutputSet* set = nullptr);

// A signed image (its luminance) to a blue-white-red PNG: 0 is white, -scale and below full blue,
// +scale and above full red, linear in between; non-finite pixels are black. scale > 0.
void write_png_diverging(const std::string& path, const std::vector<float>& rgb, int width,
                         int height, float scale, OutputSet* set = nullptr);

} // namespace mltedit
