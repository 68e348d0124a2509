// png_io.cpp: 8-bit PNG previews (sRGB and a diverging map for signed images) via stb.
#include "meshio/image_io.h"

#include "kernels/shared/core/vecmath.h"
#include "meshio/atomic_file.h"

#include <stb_image_write.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>

namespace mltedit {

namespace {

void check_size(const std::string& path, const std::vector<float>& rgb, int width, int height) {
    if (width <= 0 || height <= 0)
        throw ImageError("cannot write '" + path + "': image has no pixels");
    if (rgb.size() != 3 * size_t(width) * size_t(height))
        throw ImageError("cannot write '" + path + "': " + std::to_string(rgb.size()) +
                         " values for " + std::to_string(width) + "x" + std::to_string(height) +
                         " RGB pixels");
}

void append_bytes(void* context, void* data, int size) {
    auto* out = static_cast<std::vector<char>*>(context);
    out->insert(out->end(), static_cast<char*>(data), static_cast<char*>(data) + size);
}

// Encodes in memory, then writes and checks every byte: stb's own file output ignores fwrite's
// and fclose's errors, so a full disk left a truncated PNG behind a success (issue 13).
// MLTEDIT_FAULT_PNG_BYTES=N (for tests) makes the write stop after N bytes, as a full disk does.
void write_png_8bit(const std::string& path, const std::vector<uint8_t>& pixels, int width,
                    int height, OutputSet* set) {
    std::vector<char> png;
    if (!stbi_write_png_to_func(append_bytes, &png, width, height, 3, pixels.data(), 3 * width))
        throw ImageError("cannot write '" + path + "': PNG encoding failed");
    std::optional<AtomicFile> own;
    AtomicFile& file = set ? set->add(path) : own.emplace(path);
    size_t limit = png.size();
    if (const char* fault = std::getenv("MLTEDIT_FAULT_PNG_BYTES"))
        limit = std::min<size_t>(limit, std::strtoull(fault, nullptr, 10));
    std::ofstream out(file.temp_path(), std::ios::binary | std::ios::trunc);
    out.write(png.data(), (std::streamsize)limit);
    out.close();
    if (!out || limit < png.size())
        throw ImageError("cannot write '" + path + "': " +
                         (limit < png.size() ? std::string("no space left on device (fault "
                                                           "injected by MLTEDIT_FAULT_PNG_BYTES)")
                                             : std::string(std::strerror(errno))));
    if (!set) file.commit();
}

uint8_t quantise(float v) {
    return static_cast<uint8_t>(std::lround(255.0f * v));
}

} // namespace

float srgb_encode(float linear) {
    if (!(linear > 0.0f)) return 0.0f; // also NaN
    if (linear >= 1.0f) return 1.0f;
    if (linear <= 0.0031308f) return 12.92f * linear;
    return 1.055f * std::pow(linear, 1.0f / 2.4f) - 0.055f;
}

float srgb_decode(float v) {
    return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

uint8_t srgb_encode_8bit(float linear) {
    return quantise(srgb_encode(linear));
}

void write_png_srgb(const std::string& path, const std::vector<float>& rgb, int width, int height,
                    OutputSet* set) {
    check_size(path, rgb, width, height);
    std::vector<uint8_t> pixels(rgb.size());
    std::transform(rgb.begin(), rgb.end(), pixels.begin(), srgb_encode_8bit);
    write_png_8bit(path, pixels, width, height, set);
}

void write_png_diverging(const std::string& path, const std::vector<float>& rgb, int width,
                         int height, float scale, OutputSet* set) {
    check_size(path, rgb, width, height);
    if (!(scale > 0.0f) || !std::isfinite(scale))
        throw ImageError("cannot write '" + path + "': diverging scale must be positive");
    // End colours of Moreland's cool-warm map ("Diverging Color Maps for Scientific
    // Visualization", 2009), as display (sRGB-encoded) values.
    const float blue[3] = {59 / 255.0f, 76 / 255.0f, 192 / 255.0f};
    const float red[3] = {180 / 255.0f, 4 / 255.0f, 38 / 255.0f};
    std::vector<uint8_t> pixels(rgb.size());
    for (size_t i = 0; i < rgb.size(); i += 3) {
        const float y = luminance(make_float3(rgb[i], rgb[i + 1], rgb[i + 2]));
        if (!std::isfinite(y)) continue; // black
        const float s = std::clamp(y / scale, -1.0f, 1.0f);
        const float* end = s < 0.0f ? blue : red;
        const float a = std::fabs(s);
        for (int c = 0; c < 3; ++c)
            pixels[i + c] = quantise(1.0f + (end[c] - 1.0f) * a);
    }
    write_png_8bit(path, pixels, width, height, set);
}

} // namespace mltedit
