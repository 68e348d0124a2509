// edit_scan.cpp: token-level checks of edit files (see edit_scan.h).
#include "meshio/edit_scan.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace mltedit {

namespace {

// Material parameters that perturb the shading normal: pbrt-v4's displacement and normalmap,
// pbrt-v3's bumpmap, and "bump" as some exporters write it.
const char* const kGeometryMaps[] = {"displacement", "normalmap", "bumpmap", "bump"};

// Include depth beyond which a file is assumed to include itself (as the parser).
constexpr int kMaxIncludeDepth = 32;

// Inside parameter values the only bare words are true and false; every other word is a directive.
bool is_directive(const Token& t) {
    return t.kind == Token::Word && t.text != "true" && t.text != "false";
}

Token expect_string(Lexer& lexer, const Token& word, const char* what) {
    Token t = lexer.next();
    if (t.kind != Token::String)
        throw SceneError(t.loc, word.text + " needs " + what + " in quotes, found " + t.describe());
    return t;
}

std::string warning(const SourceLoc& loc, const std::string& message) {
    return loc.str() + ": warning: " + message;
}

// "A, B, C" in S's definition order (the order a reader of S's file sees).
std::string named_material_list(const SceneDesc& s) {
    std::string list;
    for (const std::string& name : s.material_names) {
        if (name.empty()) continue;
        list += (list.empty() ? "" : ", ") + name;
    }
    return list.empty() ? "(none)" : list;
}

void scan_scene_file(const std::string& path, int depth) {
    Lexer lexer(read_text(path, "scene file"), path);
    const std::string dir = std::filesystem::path(path).parent_path().string();
    while (true) {
        Token t = lexer.next();
        if (t.kind == Token::End) return;
        if (!is_directive(t)) continue; // a value of the previous directive
        if (t.text == "Material" || t.text == "MakeNamedMaterial") {
            Token first = expect_string(lexer, t, "a name");
            ParamList params = ParamList::parse(lexer);
            params.set_context(t.text + " \"" + first.text + "\"");
            refuse_geometry_maps(params);
        } else if ((t.text == "Include" || t.text == "Import") && depth < kMaxIncludeDepth) {
            Token file = expect_string(lexer, t, "a file name");
            std::filesystem::path p(file.text);
            if (p.is_relative() && !dir.empty()) p = std::filesystem::path(dir) / p;
            scan_scene_file(p.lexically_normal().string(), depth + 1);
        }
    }
}

} // namespace

std::string read_text(const std::string& path, const char* what) {
    std::error_code ec; // only regular files: /dev/zero or a FIFO would never end
    std::ifstream in;
    if (std::filesystem::is_regular_file(path, ec)) in.open(path, std::ios::binary);
    if (!in.is_open() || !in)
        throw SceneError(SourceLoc{path, 0, 0},
                         std::string("cannot open ") + what + " '" + path + "'");
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

bool is_complete_scene(const std::string& text, const std::string& name) {
    Lexer lexer(text, name);
    bool world = false, shapes = false;
    for (Token t = lexer.next(); t.kind != Token::End; t = lexer.next()) {
        if (t.kind != Token::Word) continue;
        world = world || t.text == "WorldBegin";
        shapes = shapes || t.text == "Shape" || t.text == "Include" || t.text == "Import";
    }
    return world && shapes;
}

void refuse_geometry_maps(const ParamList& params) {
    for (const char* name : kGeometryMaps) {
        if (const Param* p = params.find(name))
            params.fail(*p, "is a bump, normal or displacement map: it changes the geometry "
                            "(shading normals), which S and T share, so mltedit refuses to "
                            "render edits with it");
    }
}

void refuse_geometry_maps_in_scene(const std::string& path) {
    scan_scene_file(path, 0);
}

std::vector<std::string> check_edit_file(const std::string& text, const std::string& name,
                                         const SceneDesc& source) {
    std::vector<std::string> warnings;
    std::map<std::string, SourceLoc> redefined; // material name -> first MakeNamedMaterial here
    std::map<std::string, SourceLoc> textures;  // "float:name" -> first Texture here
    Lexer lexer(text, name);
    while (true) {
        Token word = lexer.next();
        if (word.kind == Token::End) break;
        if (word.kind != Token::Word)
            throw SceneError(word.loc,
                             "expected a directive (MakeNamedMaterial or Texture), found " +
                                 word.describe());
        const std::string& d = word.text;
        if (d == "AttributeBegin" || d == "AttributeEnd") continue; // the parser checks nesting
        if (d == "MakeNamedMaterial") {
            Token material = expect_string(lexer, word, "a material name");
            ParamList params = ParamList::parse(lexer);
            params.set_context("MakeNamedMaterial \"" + material.text + "\"");
            if (!source.named_materials.count(material.text))
                throw SceneError(word.loc, "MakeNamedMaterial \"" + material.text +
                                               "\" names no material of the scene " + source.path +
                                               " (an edit file may only redefine existing named "
                                               "materials); the scene's named materials are: " +
                                               named_material_list(source));
            refuse_geometry_maps(params);
            auto first = redefined.emplace(material.text, word.loc);
            if (!first.second)
                warnings.push_back(warning(word.loc, "material \"" + material.text +
                                                         "\" is redefined twice in this edit "
                                                         "file (first at " +
                                                         first.first->second.str() +
                                                         "); the later definition wins"));
        } else if (d == "Texture") {
            Token texture = expect_string(lexer, word, "a texture name");
            Token type = expect_string(lexer, word, "a texture type (\"spectrum\" or \"float\")");
            expect_string(lexer, word, "a texture class");
            ParamList::parse(lexer); // checked again, with the texture's own rules, by the parser
            std::string key = (type.text == "float" ? "float:" : "spectrum:") + texture.text;
            auto in_source = source.textures.locs.find(key);
            if (!textures.emplace(key, word.loc).second)
                warnings.push_back(warning(word.loc, "texture \"" + texture.text +
                                                         "\" is defined twice in this edit file; "
                                                         "materials after this line use the "
                                                         "later definition"));
            else if (in_source != source.textures.locs.end())
                warnings.push_back(warning(
                    word.loc, "texture \"" + texture.text + "\" redefines the one of the scene (" +
                                  in_source->second.str() +
                                  "); only materials this edit redefines after this line use "
                                  "the new value"));
        } else {
            std::string hint = d == "Include" || d == "Import"
                                   ? " (a complete second scene must contain WorldBegin itself)"
                                   : "";
            throw SceneError(word.loc,
                             "'" + d +
                                 "' is not allowed in an edit file: an edit file may only "
                                 "hold MakeNamedMaterial and Texture directives (and "
                                 "AttributeBegin/AttributeEnd)" +
                                 hint);
        }
    }
    return warnings;
}

} // namespace mltedit
