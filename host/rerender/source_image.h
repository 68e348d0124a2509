// source_image.h: the high-quality source image H_M of S that every re-render starts from
// (ALGORITHM.md §4): read from an EXR written by `mltedit render` and checked against the scene,
// or path traced and cached under mltedit's cache folder (cache_root_dir()/sources), keyed by the
// scene's hash (resolution and maxdepth included), spp, seed, roulette, and the path tracer's
// kernels and device, so the next edit of the same scene reuses it where it would render the same.
#pragma once

#include "host/cl/device.h"
#include "host/util/image.h"
#include "host/upload/scene_setup.h"

#include <string>
#include <vector>

namespace mltedit {

// H_M with its per-pixel variance (empty: taken as exact).
struct SourceImage : RgbImage {
    std::vector<float> variance;
};

struct SourceRequest {
    std::string path;   // --source; "" = render (or reuse the cached render) at spp and seed
    int spp = 4096;     // --source-spp
    uint32_t seed = 0;  // --seed
    bool force = false; // --force-source: accept a file of unknown or different origin
    bool russian_roulette = true; // --rr, for the path tracing of S (part of the cache's name)
    bool quiet = false;
};

// The source image of `s_host` (a single-scene preparation of S), as `request` asks. Throws
// std::runtime_error naming the file when it does not fit the scene (size, scene hash) or holds
// NaN or infinite pixels; reports the cache's use on stderr unless quiet.
SourceImage obtain_source_image(Device& device, const cl::Program& program, const HostScene& s_host,
                                const SourceRequest& request);

} // namespace mltedit
