// fuzz_scene.cpp: libFuzzer target for the pbrt-v4 scene parser. Every input must either load or
// be refused with a SceneError (file:line:col and what was expected); anything else (a crash, a
// sanitizer report, another exception, a hang past -timeout, memory past -rss_limit_mb) is a bug.
// Each input is parsed twice, strict and --lenient. Relative file names resolve against
// FUZZ_SCENE_DIR, which run.sh fills with a few small files the corpus names (a PLY, a PNG).
#include "meshio/scene_desc.h"

#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const std::string base = [] {
        const char* dir = std::getenv("FUZZ_SCENE_DIR");
        return std::string(dir ? dir : "");
    }();
    const std::string text(reinterpret_cast<const char*>(data), size);
    for (bool lenient : {false, true}) {
        mltedit::LoadOptions options;
        options.lenient = lenient;
        try {
            mltedit::load_scene_from_string(text, "fuzz.pbrt", base, options);
        } catch (const mltedit::SceneError&) {
            // the documented answer to bad input
        }
    }
    return 0;
}
