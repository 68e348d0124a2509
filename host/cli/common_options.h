// common_options.h: options every rendering command shares (render now, rerender later), and the
// steps they share: loading the scene with its warnings, resolving overrides, writing outputs.
#pragma once

#include "host/cli/commands.h"
#include "host/render/pssmlt.h"
#include "host/upload/scene_setup.h"
#include "meshio/image_io.h"
#include "meshio/scene_desc.h"

#include <optional>
#include <string>

namespace mltedit::cli {

// Validators whose messages a user can read (CLI11's PositiveNumber prints DBL_MAX, 309 digits,
// as its bound): a whole number in [lo, hi], and a finite number above 0 (or, zero_allowed, of
// 0 or more).
CLI::Validator whole_number(long long lo, long long hi);
CLI::Validator finite_number(bool zero_allowed);

struct CommonOptions {
    std::string scene;
    std::string output; // "" = the scene's Film filename, else mltedit.exr
    int spp = 0;        // 0 = the scene's Sampler pixelsamples
    uint32_t seed = 0;
    std::string device;
    std::string resolution; // "WxH"
    int max_depth = -1;
    bool quiet = false;
    bool lenient = false;
    bool half = false; // write the EXR channels as 16-bit half floats
    std::string rr = "on";   // --rr: on or off, "auto" accepted as on (russian_roulette)
    double time_budget = 0;  // --time: seconds of sampling, 0 = none (sampling_control.h)
    double progressive = 0;  // --progressive: seconds between snapshots, 0 = none
};

// The samples per pixel of a run under --time without --spp: a ceiling it does not reach in
// practice (65536 mutations or samples per pixel).
constexpr int kTimedSampleCeiling = 65536;

// The samples per pixel to render: --spp, else (under --time) kTimedSampleCeiling, else the
// scene's pixelsamples.
int sample_ceiling(const CommonOptions& o, int scene_spp);

// Whether --rr turns Russian roulette on: everywhere unless "off". "auto" (on for path tracing,
// off for the chains until the eta scale made roulette pay in the chains too) still parses, so
// that scripts written for it keep working, and now means on.
bool russian_roulette(const CommonOptions& o);

void add_common_options(CLI::App& sub, CommonOptions& o);

// --chains, --batches, --bootstrap, --plarge, --pflip for the Metropolis integrators.
void add_mlt_options(CLI::App& sub, MltOptions& o);

// Loads the scene, printing its warnings to stderr (unless quiet).
SceneDesc load_scene_verbose(const CommonOptions& o);

// --resolution and --maxdepth as SceneOverrides; throws CLI-style errors for a bad WxH.
SceneOverrides scene_overrides(const CommonOptions& o);

// The EXR path to write and the PNG preview beside it. Checks the extension is .exr.
std::string output_exr_path(const CommonOptions& o, const SceneDesc& scene);
std::string png_path_for(const std::string& exr_path);

// Warns on stderr, per layer of `image`, about values its EXR cannot hold: +-inf (a variance
// past the float range: emitters of about 1e19 and brighter) and, with Image.half, finite
// values beyond half's 65504, which the file stores as inf. Nothing is changed.
void warn_unrepresentable(const Image& image, const std::string& exr_path);

} // namespace mltedit::cli
