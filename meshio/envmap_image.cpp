// envmap.cpp: environment map images (envmap.h).
#include "meshio/envmap_image.h"

#include "meshio/texture_image.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace mltedit {

std::shared_ptr<const EnvironmentMap> load_environment_map(const std::string& path,
                                                           const SourceLoc& where) {
    std::error_code ec; // a directory or a device is no image either
    if (!std::filesystem::is_regular_file(path, ec))
        throw SceneError(where, "the environment map '" + path + "' does not exist");
    auto map = std::make_shared<EnvironmentMap>();
    map->path = path;
    std::string ext = lower_extension(path);
    if (ext == ".exr" || ext == ".pfm" || ext == ".png" || ext == ".hdr") {
        // PNG maps are sRGB-encoded colour, as pbrt-v4 reads them.
        RgbFile file;
        read_rgb_file(path, where, "the environment map", ImageEncoding{}, file);
        map->width = file.width, map->height = file.height;
        map->rgb = std::move(file.rgb);
    } else {
        throw SceneError(where, "the environment map '" + path + "' has the extension '" + ext +
                                    "' (supported: .exr, .pfm, .png, .hdr)");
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
