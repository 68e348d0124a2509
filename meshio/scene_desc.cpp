// scene_desc.cpp: SourceLoc, SceneError and the load_scene entry points (scene_desc.h).
#include "meshio/scene_desc.h"

#include "meshio/parser.h"

namespace mltedit {

std::string SourceLoc::str() const {
    if (line <= 0) return file;
    return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

SceneError::SceneError(const SourceLoc& where, const std::string& message)
    : std::runtime_error(where.str() + ": error: " + message), loc(where) {}

SceneDesc load_scene(const std::string& path, const LoadOptions& options) {
    SceneDesc scene;
    scene.path = path;
    SceneParser parser(scene, options);
    parser.parse_file(path);
    parser.finish();
    return scene;
}

SceneDesc load_scene_from_string(const std::string& text, const std::string& name,
                                 const std::string& base_dir, const LoadOptions& options) {
    SceneDesc scene;
    scene.path = name;
    SceneParser parser(scene, options);
    parser.parse_string(text, name, base_dir);
    parser.finish();
    return scene;
}

} // namespace mltedit
