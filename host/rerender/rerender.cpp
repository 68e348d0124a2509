#include "host/rerender/rerender.h"

#include "host/rerender/rerender_methods.h"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

namespace mltedit {
namespace {

void check_input(const RerenderMethodInfo& method, const DeviceScene& scene,
                 const SourceImage& src) {
    if (method.scenes == MethodScenes::SourceAndTarget && scene.info.num_scenes != 2u)
        throw std::logic_error("rerender needs a two-scene upload");
    if (method.scenes == MethodScenes::TargetOnly && scene.info.num_scenes != 1u)
        throw std::logic_error(
            fmt::format("rerender --method {} renders T alone: it needs T's upload", method.name));
    const int w = (int)scene.info.width, h = (int)scene.info.height;
    if (src.width != w || src.height != h || src.rgb.size() != (size_t)w * h * 3)
        throw std::invalid_argument(
            fmt::format("source image is {}x{}, the render is {}x{}", src.width, src.height, w, h));
}

// mltedit:seconds_<stage, spaces as underscores> for every stage the method timed.
void record_stage_seconds(RerenderOutput& out) {
    for (const auto& [stage, seconds] : out.seconds) {
        std::string key = stage;
        std::replace(key.begin(), key.end(), ' ', '_');
        out.metadata["mltedit:seconds_" + key] = fmt::format("{:.3f}", seconds);
    }
}

} // namespace

RerenderOutput rerender(Device& device, const cl::Program& program, const DeviceScene& scene,
                        const SourceImage& source, const RerenderOptions& options) {
    const RerenderMethodInfo& method = rerender_method(options.method);
    check_input(method, scene, source);
    RerenderOutput out = method.run(RerenderInput{device, program, scene, source}, options);
    record_stage_seconds(out);
    return out;
}

std::vector<ImageLayer> rerender_layers(const RerenderOutput& r) {
    const std::pair<const char*, const RgbImage*> layers[] = {{"", &r.final_rgb},
                                                              {"cv", &r.cv},
                                                              {"reuse", &r.reuse},
                                                              {"rerender", &r.rerender},
                                                              {"difference", &r.difference},
                                                              {"weights", &r.weights},
                                                              {"variance", &r.variance},
                                                              {"importance", &r.importance},
                                                              {"samples", &r.samples}};
    std::vector<ImageLayer> out;
    for (const auto& [name, image] : layers)
        if (!image->empty()) out.push_back({name, image->rgb});
    return out;
}

} // namespace mltedit
