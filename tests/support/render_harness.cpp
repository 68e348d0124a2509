#include "tests/support/render_harness.h"

#include "host/cl/kernel_program.h"

namespace mltedit::test {

Device& test_device() {
    static Device device("");
    return device;
}

const cl::Program& test_program() {
    static cl::Program program = build_kernel_program(test_device());
    return program;
}

RenderedImage render_desc(const SceneDesc& scene, int spp, uint32_t seed,
                          const SceneOverrides& overrides, bool russian_roulette) {
    HostScene host = prepare_scene(scene, nullptr, overrides);
    DeviceScene dscene = upload_scene(test_device(), host);
    PathTraceOptions opt;
    opt.spp = spp;
    opt.seed = seed;
    opt.quiet = true;
    opt.russian_roulette = russian_roulette;
    return render_path_traced(test_device(), test_program(), dscene, opt);
}

RenderedImage render_text(const std::string& pbrt_text, int spp, uint32_t seed,
                          const SceneOverrides& overrides, bool russian_roulette) {
    SceneDesc scene = load_scene_from_string(pbrt_text, "<test scene>", MLTEDIT_SOURCE_DIR);
    return render_desc(scene, spp, seed, overrides, russian_roulette);
}

MltResult mlt_desc(const SceneDesc& scene, const SceneDesc* target, const MltOptions& options,
                   const SceneOverrides& overrides) {
    HostScene host = prepare_scene(scene, target, overrides);
    DeviceScene dscene = upload_scene(test_device(), host);
    MltOptions o = options;
    o.quiet = true;
    return run_mlt(test_device(), test_program(), dscene, o);
}

MltResult mlt_host(const HostScene& host, const MltOptions& options) {
    DeviceScene dscene = upload_scene(test_device(), host);
    MltOptions o = options;
    o.quiet = true;
    return run_mlt(test_device(), test_program(), dscene, o);
}

SceneDesc cornell_box() {
    return load_scene(MLTEDIT_SOURCE_DIR "/scenes/cornell-box/scene.pbrt");
}

} // namespace mltedit::test
