// fuzz_ply.cpp: libFuzzer target for mesh files: the PLY check (meshio/ply_check.h) and,
// for what passes it, OpenMesh's reader behind it (meshio/mesh_loader.h). Every input must load or
// be refused with a SceneError; a crash, sanitizer report, other exception, hang or runaway
// allocation is a bug. The bytes go through a file because the loader reads files.
#include "meshio/mesh_loader.h"

#include <cstdint>
#include <cstdio>
#include <string>
#include <unistd.h>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const std::string path = [] {
        const char* tmp = std::getenv("TMPDIR");
        return std::string(tmp ? tmp : "/tmp") + "/mltedit-fuzz-" + std::to_string(getpid()) +
               ".ply";
    }();
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return 0;
    std::fwrite(data, 1, size, f);
    std::fclose(f);
    try {
        mltedit::load_mesh_file(path, mltedit::SourceLoc{"fuzz.pbrt", 1, 1});
    } catch (const mltedit::SceneError&) {
    }
    std::remove(path.c_str());
    return 0;
}
