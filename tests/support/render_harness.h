// render_harness.h: renders pbrt scene text on the default OpenCL device from inside a test, with
// the device and the kernel program built once per test executable.
#pragma once

#include "host/cl/device.h"
#include "host/render/path_tracer.h"
#include "host/render/pssmlt.h"
#include "host/upload/scene_setup.h"
#include "meshio/scene_desc.h"

#include <string>

namespace mltedit::test {

Device& test_device();
const cl::Program& test_program();

// Loads `pbrt_text` (relative paths against MLTEDIT_SOURCE_DIR) and path traces it (with
// Russian roulette unless told otherwise, as the product does).
RenderedImage render_text(const std::string& pbrt_text, int spp, uint32_t seed,
                          const SceneOverrides& overrides = {}, bool russian_roulette = true);

// Path traces an already loaded scene.
RenderedImage render_desc(const SceneDesc& scene, int spp, uint32_t seed,
                          const SceneOverrides& overrides = {}, bool russian_roulette = true);

// Runs the Metropolis chains on a scene (single-scene if target is null, else S = scene, T =
// target).
MltResult mlt_desc(const SceneDesc& scene, const SceneDesc* target, const MltOptions& options,
                   const SceneOverrides& overrides = {});

// Runs the chains on an already prepared host scene (for tests that alter its tables).
MltResult mlt_host(const HostScene& host, const MltOptions& options);

// The bundled Cornell box.
SceneDesc cornell_box();

// The chain tests' small render of it: 32x32, maxdepth 3.
inline SceneOverrides small_box() {
    SceneOverrides ov;
    ov.width = 32;
    ov.height = 32;
    ov.max_depth = 3;
    return ov;
}

} // namespace mltedit::test
