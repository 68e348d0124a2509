// params.h: pbrt's typed parameter lists, `"type name" [ values ]`, with checked lookups.
//
// A directive's parameters are read into a ParamList; the directive's handler then asks for each
// parameter it understands by name and expected type. Every lookup checks the type, the number
// of values and the allowed range and throws a SceneError pointing at the parameter's
// declaration. Whatever was never asked for is reported by unused(), which the parser turns into
// pbrt's warning "parameter X of Y is not used".
#pragma once

#include "meshio/lexer.h"

#include <cstdint>
#include <string>
#include <vector>

namespace mltedit {

enum class ParamType {
    Integer,
    Float,
    Point2,
    Vector2,
    Point3,
    Vector3,
    Normal3,
    Rgb,       // also pbrt-v3's "color"
    Spectrum,  // a named spectrum (one string) or (wavelength, value) pairs
    Blackbody, // temperature in K (pbrt-v4), or temperature and scale (pbrt-v3)
    Bool,
    String,
    Texture, // the name of a texture
};

// The canonical pbrt-v4 spelling of a type ("normal" -> "normal3", "color" -> "rgb", ...).
const char* param_type_name(ParamType type);

struct Param {
    ParamType type = ParamType::Float;
    std::string type_name; // as written in the file
    std::string name;
    SourceLoc loc;                    // of the `"type name"` string
    std::vector<double> numbers;      // numeric types
    std::vector<std::string> strings; // String, Texture, and Spectrum given by name
    std::vector<bool> bools;
    mutable bool used = false;

    std::string decl() const { return type_name + " " + name; } // `float radius`
    size_t count() const { return numbers.size() + strings.size() + bools.size(); }
};

// Allowed range of a numeric parameter.
enum class Range { Any, NonNegative, Positive };

class ParamList {
  public:
    // Reads parameters while the next token is a string. Checks the declaration, the value
    // kinds and counts of every type; rejects duplicated names.
    static ParamList parse(Lexer& lexer);

    // Names the directive in messages, e.g. `Shape "sphere"`.
    void set_context(const std::string& context) { context_ = context; }
    const std::string& context() const { return context_; }

    // The parameter called `name`, marked used; nullptr when absent.
    const Param* find(const std::string& name) const;
    bool has(const std::string& name) const { return find(name) != nullptr; }

    // Single values; `def` when absent.
    float get_float(const std::string& name, float def, Range range = Range::Any) const;
    int get_int(const std::string& name, int def, Range range = Range::Any) const;
    bool get_bool(const std::string& name, bool def) const;
    std::string get_string(const std::string& name, const std::string& def) const;

    // Arrays; empty when absent.
    std::vector<float> get_floats(const std::string& name, Range range = Range::Any) const;
    std::vector<int> get_ints(const std::string& name, Range range = Range::Any) const;
    std::vector<float3> get_point3s(const std::string& name) const; // point3 (also "point")
    std::vector<float3> get_normals(const std::string& name) const; // normal3 (also "normal")
    // point2, or pbrt-v3's "float uv" with an even number of values.
    std::vector<float2> get_point2s(const std::string& name) const;

    // Checks for `p`: type among `types`, value count `count` (0: any non-zero count).
    void expect_type(const Param& p, std::initializer_list<ParamType> types) const;
    void expect_count(const Param& p, size_t count) const;
    void check_range(const Param& p, Range range) const;

    // Throws SceneError at p: `parameter "float radius" of Shape "sphere" <what>`.
    [[noreturn]] void fail(const Param& p, const std::string& what) const;

    void mark_all_used() const;
    std::vector<const Param*> unused() const;
    const std::vector<Param>& all() const { return params_; }

  private:
    std::vector<Param> params_;
    std::string context_;
};

} // namespace mltedit
