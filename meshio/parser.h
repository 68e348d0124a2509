// parser.h: the pbrt directive interpreter behind load_scene (internal to meshio).
//
// SceneParser reads directives from one or more files into a SceneDesc it does not own. Its
// state - the graphics state stack, named coordinate systems, constant textures, the flag that
// says whether WorldBegin was seen - lives in the class, so that an *edit file* (a list of
// MakeNamedMaterial / Texture directives) can later be parsed on top of an already-loaded
// SceneDesc: construct the parser on that scene, call enter_world(), allow redefinitions, and
// parse the edit; MakeNamedMaterial then replaces the definition of an existing name in place
// (same material index, so S and T keep sharing indices).
//
// Object instancing (ObjectBegin / ObjectEnd / ObjectInstance) is flattened: the shapes of an
// object are kept, in the space of the CTM at each Shape (which starts as the CTM at ObjectBegin),
// until finish(); every ObjectInstance then adds a copy of them transformed by the CTM at the
// ObjectInstance, as pbrt-v4's renderFromInstance * renderFromObject. Instances may precede their
// definition, as in pbrt-v4. Memory cost: each instance costs what its triangles would cost
// written out, in SceneDesc and in the device's vertex, primitive and BVH arrays. Measured with
// /usr/bin/time on `mltedit render --spp 1` at 16x16: 1000 instances of a 1000-triangle object
// (546 vertices), i.e. 10^6 triangles, peak RSS 264 MiB against 84 MiB for one instance: about
// 190 bytes per instanced triangle, loading and BVH included (1.5 s).
#pragma once

#include "meshio/lexer.h"
#include "meshio/params.h"
#include "meshio/transform.h"

#include <map>
#include <string>
#include <vector>

namespace mltedit {

class SceneParser {
  public:
    SceneParser(SceneDesc& scene, const LoadOptions& options);

    // Parses a file; relative Include paths resolve against its directory.
    void parse_file(const std::string& path);
    // Parses text from memory named `name` in locations; Includes resolve against `base_dir`.
    void parse_string(const std::string& text, const std::string& name,
                      const std::string& base_dir);
    // Checks what must hold at the end of the input (every AttributeBegin closed).
    void finish();

    // For edit files: start inside the world block (identity transform), and let
    // MakeNamedMaterial / Texture redefine existing names instead of failing.
    void enter_world();
    void allow_redefinitions(bool allow) { allow_redefinitions_ = allow; }

    // The scene's own table (SceneDesc::textures): an edit parsed on a copy of S sees S's textures.
    TextureTable& textures() { return textures_; }

  private:
    struct GraphicsState {
        Mat4 ctm;
        bool reverse_orientation = false;
        int material = -1; // index into scene.materials; -1: the default diffuse
        bool has_area_light = false;
        AreaLightDesc area_light;  // AreaLightSource in force, when has_area_light
        int area_light_index = -1; // its entry in scene.area_lights, once a shape used it
    };
    // AttributeBegin and ObjectBegin save the whole state, TransformBegin only the CTM.
    enum class BlockKind { Attribute, Transform, Object };
    struct Block {
        BlockKind kind;
        SourceLoc loc;
        GraphicsState saved;
    };
    // The shapes of one ObjectBegin .. ObjectEnd, in the space of the CTM at each Shape.
    struct ObjectDef {
        SourceLoc loc;
        std::vector<TriangleMeshDesc> meshes;
        std::vector<SphereDesc> spheres;
    };
    struct InstanceUse {
        std::string name;
        SourceLoc loc; // the ObjectInstance directive
        SourceLoc name_loc;
        Mat4 ctm; // at the ObjectInstance directive
    };

    void parse(Lexer& lexer, const std::string& base_dir, int depth);
    void directive(const Token& word, Lexer& lexer, const std::string& base_dir, int depth);

    // parser.cpp: structure, transforms, rendering options
    void include(const Token& word, Lexer& lexer, const std::string& base_dir, int depth);
    void transform_directive(const Token& word, Lexer& lexer);
    void camera(const Token& word, Lexer& lexer);
    void option_directive(const Token& word, Lexer& lexer);
    void block_begin(const Token& word, BlockKind kind);
    void block_end(const Token& word, BlockKind kind);
    void object_begin(const Token& word, Lexer& lexer);
    void object_instance(const Token& word, Lexer& lexer);
    void flatten_instances(); // at finish(): every ObjectInstance becomes world-space shapes
    void check_instanced_size() const; // before flatten_instances: SceneError if too large

    // shapes.cpp
    void shape(const Token& word, Lexer& lexer, const std::string& base_dir);
    void add_mesh(TriangleMeshDesc mesh, const std::vector<float3>& p, const std::vector<float3>& n,
                  const SourceLoc& loc);
    void add_sphere(const ParamList& params, const SourceLoc& loc);
    void add_disk(const ParamList& params, const SourceLoc& loc);
    void add_cylinder(const ParamList& params, const SourceLoc& loc);
    void add_bilinear_mesh(const ParamList& params, const SourceLoc& loc);
    void check_shape_area_light(const SourceLoc& loc);
    std::vector<TriangleMeshDesc>& mesh_target(); // the scene's, or the open object's
    std::vector<SphereDesc>& sphere_target();

    // lights.cpp
    void light_source(const Token& word, Lexer& lexer, const std::string& base_dir);
    void area_light_source(const Token& word, Lexer& lexer);
    void medium_directive(const Token& word, Lexer& lexer);
    void spot_light(const ParamList& params, const Token& word, LightDesc& light, float scale);
    void infinite_light(const ParamList& params, const Token& word, LightDesc& light, float scale,
                        const std::string& base_dir);
    // "string medium" / "interior" / "exterior" on any directive: media are not supported.
    void reject_media_params(const ParamList& params);

    // materials.cpp
    void material_directive(const Token& word, Lexer& lexer, bool named);
    void named_material(const Token& word, Lexer& lexer);
    // textures.cpp
    void texture_directive(const Token& word, Lexer& lexer, const std::string& base_dir);

    // Helpers shared by the files above.
    Token expect_string(Lexer& lexer, const Token& word, const char* what);
    double expect_number(Lexer& lexer, const Token& word, const char* what);
    void require_world(const Token& word) const;
    void require_options(const Token& word) const;
    void warn(const SourceLoc& loc, const std::string& message);
    void report_unused(const ParamList& params);
    int current_material();
    int current_area_light();
    bool shape_flips() const; // ReverseOrientation xor a handedness-swapping CTM

    SceneDesc& scene_;
    LoadOptions options_;
    GraphicsState state_;
    std::vector<Block> blocks_;
    std::map<std::string, Mat4> coordinate_systems_;
    TextureTable& textures_; // scene_.textures
    bool in_world_ = false;
    bool allow_redefinitions_ = false;
    int default_material_ = -1;
    std::map<std::string, ObjectDef> objects_;
    std::string open_object_; // name of the ObjectBegin being defined; "" outside one
    std::vector<InstanceUse> instances_;
};

// Is the linear part of m a similarity (orthogonal columns of one length s, no projection)? Then
// *s is that length.
bool is_similarity(const Mat4& m, double* s);

} // namespace mltedit
