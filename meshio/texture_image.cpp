// texture_image.cpp: imagemap images (texture_image.h).
#include "meshio/texture_image.h"

#include "meshio/image_io.h"

#include <stb_image.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace mltedit {

namespace {

float decode(float v, ImageEncoding e) {
    if (e.kind == ImageEncoding::Linear) return v;
    if (e.kind == ImageEncoding::Gamma) return std::pow(v, e.gamma);
    return srgb_decode(v);
}

// 8- or 16-bit images through stb_image, always as 3 channels, decoded by a lookup table (every
// code decodes to one value).
void read_integer_image(const std::string& path, const SourceLoc& where, const std::string& what,
                        ImageEncoding encoding, RgbFile& image) {
    int w = 0, h = 0, channels = 0;
    bool sixteen = stbi_is_16_bit(path.c_str()) != 0;
    void* data = sixteen ? (void*)stbi_load_16(path.c_str(), &w, &h, &channels, 3)
                         : (void*)stbi_load(path.c_str(), &w, &h, &channels, 3);
    if (!data)
        throw SceneError(where,
                         "cannot read " + what + " '" + path + "': " + stbi_failure_reason());
    image.width = w, image.height = h;
    image.rgb.resize(size_t(3) * w * h);
    const int levels = sixteen ? 65536 : 256;
    std::vector<float> table(levels);
    for (int i = 0; i < levels; ++i)
        table[i] = decode(float(i) / float(levels - 1), encoding);
    for (size_t i = 0; i < image.rgb.size(); ++i)
        image.rgb[i] =
            sixteen ? table[((const uint16_t*)data)[i]] : table[((const uint8_t*)data)[i]];
    stbi_image_free(data);
}

void read_hdr(const std::string& path, const SourceLoc& where, const std::string& what,
              RgbFile& image) {
    int w = 0, h = 0, channels = 0;
    float* data = stbi_loadf(path.c_str(), &w, &h, &channels, 3);
    if (!data)
        throw SceneError(where,
                         "cannot read " + what + " '" + path + "': " + stbi_failure_reason());
    image.width = w, image.height = h;
    image.rgb.assign(data, data + size_t(3) * w * h);
    stbi_image_free(data);
}

// OpenEXR or PFM: floats, linear, through read_image_file.
void read_exr_image(const std::string& path, const SourceLoc& where, const std::string& what,
                    RgbFile& image) {
    Image exr;
    try {
        exr = read_image_file(path);
    } catch (const ImageError& e) {
        throw SceneError(where, "cannot read " + what + ": " + e.what());
    }
    const ImageLayer* main = exr.find_layer("");
    if (!main)
        throw SceneError(where,
                         what + " '" + path + "' has no R, G, B or Y channels (expected an RGB or a grey image)");
    image.width = exr.width, image.height = exr.height;
    image.rgb = main->rgb;
}

} // namespace

void read_rgb_file(const std::string& path, const SourceLoc& where, const std::string& what,
                   ImageEncoding encoding, RgbFile& image) {
    const std::string ext = lower_extension(path);
    if (ext == ".exr" || ext == ".pfm")
        read_exr_image(path, where, what, image);
    else if (ext == ".hdr")
        read_hdr(path, where, what, image);
    else
        read_integer_image(path, where, what, encoding, image);
}

std::shared_ptr<const TextureImage> load_texture_image(const std::string& path,
                                                       const SourceLoc& where,
                                                       ImageEncoding encoding, bool mean_channels) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw SceneError(where, "texture image '" + path + "' does not exist");
    auto image = std::make_shared<TextureImage>();
    image->path = path;
    const std::string ext = lower_extension(path);
    if (ext == ".exr" || ext == ".pfm" || ext == ".hdr" || ext == ".png" || ext == ".tga" ||
        ext == ".jpg" || ext == ".jpeg" || ext == ".bmp") {
        RgbFile file;
        read_rgb_file(path, where, "the texture image", encoding, file);
        image->width = file.width, image->height = file.height;
        image->rgb = std::move(file.rgb);
    } else
        throw SceneError(where, "texture image '" + path + "' has an unsupported format " +
                                    "(expected .png, .tga, .jpg, .jpeg, .bmp, .hdr, .pfm or .exr)");
    if (image->width <= 0 || image->height <= 0)
        throw SceneError(where, "texture image '" + path + "' has no pixels");
    for (float& v : image->rgb)
        v = std::isfinite(v) && v > 0 ? v : 0.0f; // pbrt-v4 ClampZero; NaN and inf become 0
    if (mean_channels) {
        for (size_t i = 0; i + 2 < image->rgb.size(); i += 3) {
            float m = (image->rgb[i] + image->rgb[i + 1] + image->rgb[i + 2]) / 3.0f;
            image->rgb[i] = image->rgb[i + 1] = image->rgb[i + 2] = m;
        }
    }
    return image;
}

} // namespace mltedit
