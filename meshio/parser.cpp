// parser.cpp: directive dispatch, block structure, Include and transforms.
//
// Shapes, lights, materials, object instancing and the render options have their own files
// (shapes.cpp, lights.cpp, materials.cpp, instances.cpp, render_options.cpp); this one holds the
// directive loop and everything that shapes the graphics state.
#include "meshio/parser.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace mltedit {

namespace {

// Include depth beyond which a file is assumed to include itself.
constexpr int kMaxIncludeDepth = 32;

// Only regular files: a directory reads as nothing, and /dev/zero or a FIFO never ends.
std::string read_text_file(const std::string& path, bool& ok) {
    std::error_code ec;
    ok = std::filesystem::is_regular_file(path, ec);
    if (!ok) return {};
    std::ifstream in(path, std::ios::binary);
    ok = bool(in);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

std::string resolve_path(const std::string& base_dir, const std::string& path) {
    std::filesystem::path p(path);
    if (p.is_absolute() || base_dir.empty()) return p.lexically_normal().string();
    return (std::filesystem::path(base_dir) / p).lexically_normal().string();
}

std::string parent_dir(const std::string& path) {
    return std::filesystem::path(path).parent_path().string();
}

} // namespace

SceneParser::SceneParser(SceneDesc& scene, const LoadOptions& options)
    : scene_(scene), options_(options), textures_(scene.textures) {}

void SceneParser::enter_world() {
    in_world_ = true;
    state_ = GraphicsState();
    coordinate_systems_["world"] = Mat4();
}

void SceneParser::parse_file(const std::string& path) {
    bool ok = false;
    std::string text = read_text_file(path, ok);
    if (!ok)
        throw SceneError(SourceLoc{path, 0, 0},
                         "cannot open scene file '" + path + "' (expected a readable regular file)");
    Lexer lexer(std::move(text), path);
    parse(lexer, parent_dir(path), 0);
}

void SceneParser::parse_string(const std::string& text, const std::string& name,
                               const std::string& base_dir) {
    Lexer lexer(text, name);
    parse(lexer, base_dir, 0);
}

namespace {

const char* begin_name(int kind) {
    static const char* const kNames[] = {"AttributeBegin", "TransformBegin", "ObjectBegin"};
    return kNames[kind];
}

const char* end_name(int kind) {
    static const char* const kNames[] = {"AttributeEnd", "TransformEnd", "ObjectEnd"};
    return kNames[kind];
}

} // namespace

void SceneParser::finish() {
    if (!blocks_.empty()) {
        const Block& open = blocks_.back();
        int kind = int(open.kind);
        std::string what = open.kind == BlockKind::Object ? "ObjectBegin \"" + open_object_ + "\""
                                                          : std::string(begin_name(kind));
        throw SceneError(open.loc, what + " is never closed (missing " + end_name(kind) + ")");
    }
    flatten_instances();
}

void SceneParser::parse(Lexer& lexer, const std::string& base_dir, int depth) {
    while (true) {
        Token t = lexer.next();
        if (t.kind == Token::End) return;
        if (t.kind != Token::Word)
            throw SceneError(t.loc, "expected a directive (such as Shape or WorldBegin), found " +
                                        t.describe());
        directive(t, lexer, base_dir, depth);
    }
}

void SceneParser::directive(const Token& word, Lexer& lexer, const std::string& base_dir,
                            int depth) {
    const std::string& d = word.text;
    if (d == "Include" || d == "Import") {
        include(word, lexer, base_dir, depth);
    } else if (d == "LookAt" || d == "Translate" || d == "Scale" || d == "Rotate" ||
               d == "Transform" || d == "ConcatTransform" || d == "Identity" ||
               d == "CoordinateSystem" || d == "CoordSysTransform") {
        transform_directive(word, lexer);
    } else if (d == "WorldBegin") {
        if (in_world_) throw SceneError(word.loc, "WorldBegin appears twice");
        enter_world();
    } else if (d == "WorldEnd") {
        require_world(word); // pbrt-v3; nothing to do
    } else if (d == "AttributeBegin" || d == "TransformBegin") {
        block_begin(word, d == "AttributeBegin" ? BlockKind::Attribute : BlockKind::Transform);
    } else if (d == "AttributeEnd" || d == "TransformEnd") {
        block_end(word, d == "AttributeEnd" ? BlockKind::Attribute : BlockKind::Transform);
    } else if (d == "ReverseOrientation") {
        require_world(word);
        state_.reverse_orientation = !state_.reverse_orientation;
    } else if (d == "Camera") {
        camera(word, lexer);
    } else if (d == "Film" || d == "Sampler" || d == "Integrator" || d == "PixelFilter" ||
               d == "Accelerator" || d == "ColorSpace" || d == "Option" || d == "Attribute") {
        option_directive(word, lexer);
    } else if (d == "Shape") {
        shape(word, lexer, base_dir);
    } else if (d == "Material" || d == "MakeNamedMaterial") {
        material_directive(word, lexer, d == "MakeNamedMaterial");
    } else if (d == "NamedMaterial") {
        named_material(word, lexer);
    } else if (d == "Texture") {
        texture_directive(word, lexer, base_dir);
    } else if (d == "LightSource") {
        light_source(word, lexer, base_dir);
    } else if (d == "AreaLightSource") {
        area_light_source(word, lexer);
    } else if (d == "MakeNamedMedium" || d == "MediumInterface") {
        medium_directive(word, lexer);
    } else if (d == "ObjectBegin") {
        object_begin(word, lexer);
    } else if (d == "ObjectEnd") {
        block_end(word, BlockKind::Object);
    } else if (d == "ObjectInstance") {
        object_instance(word, lexer);
    } else if (d == "TransformTimes" || d == "ActiveTransform") {
        throw SceneError(word.loc, d + " is not supported by mltedit (no motion blur)");
    } else {
        throw SceneError(word.loc, "unknown directive '" + d + "'");
    }
}

void SceneParser::include(const Token& word, Lexer& lexer, const std::string& base_dir, int depth) {
    Token file = expect_string(lexer, word, "a file name");
    if (depth + 1 > kMaxIncludeDepth)
        throw SceneError(word.loc, word.text + " is nested more than " +
                                       std::to_string(kMaxIncludeDepth) +
                                       " files deep (does a file include itself?)");
    std::string path = resolve_path(base_dir, file.text);
    bool ok = false;
    std::string text = read_text_file(path, ok);
    if (!ok)
        throw SceneError(file.loc, "cannot open included file '" + path +
                                       "' (expected a readable regular file)");
    Lexer inner(std::move(text), path);
    parse(inner, parent_dir(path), depth + 1);
}

void SceneParser::transform_directive(const Token& word, Lexer& lexer) {
    const std::string& d = word.text;
    auto numbers = [&](int count, const char* what, bool brackets_allowed) {
        std::vector<double> v;
        bool bracketed = brackets_allowed && lexer.peek().kind == Token::LeftBracket;
        if (bracketed) lexer.next();
        for (int i = 0; i < count; ++i)
            v.push_back(expect_number(lexer, word, what));
        if (bracketed && lexer.next().kind != Token::RightBracket)
            throw SceneError(word.loc, d + " needs exactly " + std::to_string(count) +
                                           " numbers inside '[' ']'");
        return v;
    };

    if (d == "Identity") {
        state_.ctm = Mat4();
    } else if (d == "Translate") {
        auto v = numbers(3, "3 numbers (dx dy dz)", false);
        state_.ctm = state_.ctm * translate(Vec3d{v[0], v[1], v[2]});
    } else if (d == "Scale") {
        auto v = numbers(3, "3 numbers (sx sy sz)", false);
        state_.ctm = state_.ctm * scale(Vec3d{v[0], v[1], v[2]});
    } else if (d == "Rotate") {
        auto v = numbers(4, "4 numbers (angle in degrees, axis x y z)", false);
        if (v[1] == 0 && v[2] == 0 && v[3] == 0)
            throw SceneError(word.loc, "Rotate needs a non-zero axis");
        state_.ctm = state_.ctm * rotate(v[0], Vec3d{v[1], v[2], v[3]});
    } else if (d == "LookAt") {
        auto v = numbers(9, "9 numbers (eye, look-at point, up vector)", false);
        Mat4 m;
        if (!look_at(Vec3d{v[0], v[1], v[2]}, Vec3d{v[3], v[4], v[5]}, Vec3d{v[6], v[7], v[8]}, m))
            throw SceneError(word.loc, "LookAt is degenerate (eye equals the look-at point, or "
                                       "the up vector is zero or parallel to the view direction)");
        state_.ctm = state_.ctm * m;
    } else if (d == "Transform" || d == "ConcatTransform") {
        auto v = numbers(16, "16 numbers (a 4x4 matrix, column by column)", true);
        Mat4 m = from_pbrt_columns(v.data());
        state_.ctm = d == "Transform" ? m : state_.ctm * m;
    } else if (d == "CoordinateSystem") {
        coordinate_systems_[expect_string(lexer, word, "a name").text] = state_.ctm;
    } else if (d == "CoordSysTransform") {
        Token name = expect_string(lexer, word, "a name");
        auto it = coordinate_systems_.find(name.text);
        if (it == coordinate_systems_.end())
            throw SceneError(name.loc, "unknown coordinate system \"" + name.text +
                                           "\" (define it with CoordinateSystem; \"camera\" "
                                           "exists after Camera, \"world\" after WorldBegin)");
        state_.ctm = it->second;
    }
}

void SceneParser::block_begin(const Token& word, BlockKind kind) {
    if (kind != BlockKind::Transform) require_world(word);
    blocks_.push_back(Block{kind, word.loc, state_});
}

void SceneParser::block_end(const Token& word, BlockKind kind) {
    if (kind != BlockKind::Transform) require_world(word);
    if (blocks_.empty() || (kind == BlockKind::Object && open_object_.empty()))
        throw SceneError(word.loc, word.text + " without a matching " + begin_name(int(kind)));
    Block open = blocks_.back();
    if (open.kind != kind)
        throw SceneError(word.loc,
                         fmt::format("{} does not match the {} at line {}, column {}", word.text,
                                     begin_name(int(open.kind)), open.loc.line, open.loc.column));
    blocks_.pop_back();
    if (kind == BlockKind::Transform) {
        state_.ctm = open.saved.ctm;
    } else {
        state_ = open.saved;
    }
    if (kind == BlockKind::Object) open_object_.clear();
}

Token SceneParser::expect_string(Lexer& lexer, const Token& word, const char* what) {
    Token t = lexer.next();
    if (t.kind != Token::String)
        throw SceneError(t.loc, word.text + " needs " + what + " in quotes, found " + t.describe());
    return t;
}

double SceneParser::expect_number(Lexer& lexer, const Token& word, const char* what) {
    Token t = lexer.next();
    if (t.kind != Token::Number)
        throw SceneError(t.loc, word.text + " needs " + what + ", found " + t.describe());
    return t.number;
}

void SceneParser::require_world(const Token& word) const {
    if (!in_world_) throw SceneError(word.loc, word.text + " is only allowed after WorldBegin");
}

void SceneParser::require_options(const Token& word) const {
    if (in_world_) throw SceneError(word.loc, word.text + " is not allowed after WorldBegin");
}

void SceneParser::warn(const SourceLoc& loc, const std::string& message) {
    scene_.warnings.push_back(loc.str() + ": warning: " + message);
}

void SceneParser::report_unused(const ParamList& params) {
    reject_media_params(params);
    for (const Param* p : params.unused())
        warn(p->loc, "parameter \"" + p->decl() + "\" of " + params.context() + " is not used");
}

} // namespace mltedit
