// envmap.cpp: environment map images (envmap.h).
#include "envmap.h"

#include "image_io.h"

#include <stb_image.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace mltedit {

namespace {

std::string lower_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return (char)std::tolower(c); });
    return ext;
}

// 8- or 16-bit PNG through stb_image, always as 3 channels.
void read_png(const std::string& path, const SourceLoc& where, EnvironmentMap& map) {
    int w = 0, h = 0, channels = 0;
    bool sixteen = stbi_is_16_bit(path.c_str()) != 0;
    void* data = sixteen ? (void*)stbi_load_16(path.c_str(), &w, &h, &channels, 3)
                         : (void*)stbi_load(path.c_str(), &w, &h, &channels, 3);
    if (!data)
        throw SceneError(where, "cannot read the environment map '" + path +
                                    "': " + stbi_failure_reason());
    map.width = w, map.height = h;
    map.rgb.resize(size_t(3) * w * h);
    // A lookup table: every 8-bit code (and 16-bit code) decodes to one value.
    const int levels = sixteen ? 65536 : 256;
    std::vector<float> decode(levels);
    for (int i = 0; i < levels; ++i)
        decode[i] = srgb_decode(float(i) / float(levels - 1));
    for (size_t i = 0; i < map.rgb.size(); ++i)
        map.rgb[i] =
            sixteen ? decode[((const uint16_t*)data)[i]] : decode[((const uint8_t*)data)[i]];
    stbi_image_free(data);
}

void read_hdr(const std::string& path, const SourceLoc& where, EnvironmentMap& map) {
    int w = 0, h = 0, channels = 0;
    float* data = stbi_loadf(path.c_str(), &w, &h, &channels, 3);
    if (!data)
        throw SceneError(where, "cannot read the environment map '" + path +
                                    "': " + stbi_failure_reason());
    map.width = w, map.height = h;
    map.rgb.assign(data, data + size_t(3) * w * h);
    stbi_image_free(data);
}

void read_exr_map(const std::string& path, const SourceLoc& where, EnvironmentMap& map) {
    Image image;
    try {
        image = read_exr(path);
    } catch (const ImageError& e) {
        throw SceneError(where, std::string("cannot read the environment map: ") + e.what());
    }
    const ImageLayer* main = image.find_layer("");
    if (!main)
        throw SceneError(where, "the environment map '" + path +
                                    "' has no R, G, B channels (expected an RGB image)");
    map.width = image.width, map.height = image.height;
    map.rgb = main->rgb;
}

} // namespace

std::shared_ptr<const EnvironmentMap> load_environment_map(const std::string& path,
                                                           const SourceLoc& where) {
    if (!std::filesystem::exists(path))
        throw SceneError(where, "the environment map '" + path + "' does not exist");
    auto map = std::make_shared<EnvironmentMap>();
    map->path = path;
    std::string ext = lower_extension(path);
    if (ext == ".exr") {
        read_exr_map(path, where, *map);
    } else if (ext == ".png") {
        read_png(path, where, *map);
    } else if (ext == ".hdr") {
        read_hdr(path, where, *map);
    } else {
        throw SceneError(where, "the environment map '" + path + "' has the extension '" + ext +
                                    "' (supported: .exr, .png, .hdr)");
    }
    if (map->width <= 0 || map->height <= 0)
        throw SceneError(where, "the environment map '" + path + "' has no pixels");
    for (size_t i = 0; i < map->rgb.size(); ++i) {
        float& v = map->rgb[i];
        if (!std::isfinite(v)) {
            size_t pixel = i / 3;
            throw SceneError(where, "the environment map '" + path +
                                        "' has a non-finite value at pixel (" +
                                        std::to_string(pixel % map->width) + ", " +
                                        std::to_string(pixel / map->width) + ")");
        }
        v = std::max(v, 0.0f);
    }
    map->mapping = map->width == map->height ? EnvironmentMap::EqualArea : EnvironmentMap::LatLong;
    return map;
}

} // namespace mltedit
