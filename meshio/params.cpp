// params.cpp: reading and checking pbrt parameter lists (see params.h).
#include "meshio/params.h"

#include <fmt/format.h>

#include <climits>
#include <cmath>
#include <sstream>

namespace mltedit {

namespace {

struct TypeSpelling {
    const char* name;
    ParamType type;
};

// pbrt-v4 spellings first, then the pbrt-v3 aliases.
const TypeSpelling kTypeSpellings[] = {
    {"integer", ParamType::Integer},   {"float", ParamType::Float},
    {"point2", ParamType::Point2},     {"vector2", ParamType::Vector2},
    {"point3", ParamType::Point3},     {"vector3", ParamType::Vector3},
    {"normal3", ParamType::Normal3},   {"rgb", ParamType::Rgb},
    {"spectrum", ParamType::Spectrum}, {"blackbody", ParamType::Blackbody},
    {"bool", ParamType::Bool},         {"string", ParamType::String},
    {"texture", ParamType::Texture},   {"point", ParamType::Point3},
    {"vector", ParamType::Vector3},    {"normal", ParamType::Normal3},
    {"color", ParamType::Rgb},
};

bool lookup_type(const std::string& name, ParamType& type) {
    for (const TypeSpelling& s : kTypeSpellings) {
        if (name == s.name) {
            type = s.type;
            return true;
        }
    }
    return false;
}

bool is_numeric(ParamType t) {
    return t == ParamType::Integer || t == ParamType::Float || t == ParamType::Point2 ||
           t == ParamType::Vector2 || t == ParamType::Point3 || t == ParamType::Vector3 ||
           t == ParamType::Normal3 || t == ParamType::Rgb || t == ParamType::Blackbody;
}

bool is_non_finite_word(const std::string& w) {
    std::string lower;
    for (char c : w)
        lower += char(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    return lower == "nan" || lower == "inf" || lower == "infinity";
}

// Appends one value token to p, checking that its kind suits p's type.
void add_value(Param& p, const Token& t) {
    const std::string where = "parameter \"" + p.decl() + "\"";
    if (t.kind == Token::Number) {
        if (is_numeric(p.type) || p.type == ParamType::Spectrum) {
            p.numbers.push_back(t.number);
            return;
        }
        throw SceneError(t.loc, where + " expects " +
                                    (p.type == ParamType::Bool ? "true or false" : "strings") +
                                    ", found " + t.describe());
    }
    if (t.kind == Token::String) {
        if (p.type == ParamType::Bool && (t.text == "true" || t.text == "false")) {
            p.bools.push_back(t.text == "true");
            return;
        }
        if (p.type == ParamType::String || p.type == ParamType::Texture ||
            p.type == ParamType::Spectrum) {
            p.strings.push_back(t.text);
            return;
        }
        throw SceneError(t.loc, where + " expects " +
                                    (p.type == ParamType::Bool ? "true or false" : "numbers") +
                                    ", found " + t.describe());
    }
    if (t.kind == Token::Word && (t.text == "true" || t.text == "false")) {
        if (p.type == ParamType::Bool) {
            p.bools.push_back(t.text == "true");
            return;
        }
        throw SceneError(t.loc, where + " does not take true or false");
    }
    if (t.kind == Token::Word && is_non_finite_word(t.text))
        throw SceneError(t.loc, where + ": " + t.text + " is not allowed (values must be finite)");
    throw SceneError(t.loc, "expected a value for " + where + ", found " + t.describe() +
                                (t.kind == Token::Word ? " (missing ']'?)" : ""));
}

// Checks the value count and content of a fully read parameter.
void validate(const Param& p) {
    auto fail = [&](const std::string& what) {
        throw SceneError(p.loc, "parameter \"" + p.decl() + "\" " + what);
    };
    if (p.count() == 0) fail("has no values");
    size_t n = p.numbers.size();
    switch (p.type) {
    case ParamType::Integer:
        for (double v : p.numbers) {
            if (v != std::floor(v)) fail(fmt::format("has a non-integer value {}", v));
            if (v < double(INT_MIN) || v > double(INT_MAX))
                fail(fmt::format("has a value {} outside the 32-bit integer range", v));
        }
        break;
    case ParamType::Point2:
    case ParamType::Vector2:
        if (n % 2 != 0) fail(fmt::format("needs a multiple of 2 values, got {}", n));
        break;
    case ParamType::Point3:
    case ParamType::Vector3:
    case ParamType::Normal3:
        if (n % 3 != 0) fail(fmt::format("needs a multiple of 3 values, got {}", n));
        break;
    case ParamType::Rgb:
        if (n != 3) fail(fmt::format("needs exactly 3 values (r g b), got {}", n));
        break;
    case ParamType::Blackbody:
        if (n != 1 && n != 2)
            fail(fmt::format("needs a temperature in K (and, pbrt-v3, a scale), got {} values", n));
        if (p.numbers[0] <= 0)
            fail(fmt::format("needs a positive temperature, got {}", p.numbers[0]));
        break;
    case ParamType::Spectrum:
        if (!p.strings.empty() && (p.strings.size() != 1 || n != 0))
            fail("needs one spectrum name or (wavelength, value) pairs, not both");
        if (p.strings.empty()) {
            if (n % 2 != 0 || n < 2)
                fail(fmt::format("needs (wavelength, value) pairs, got {} values", n));
            for (size_t i = 2; i < n; i += 2)
                if (p.numbers[i] <= p.numbers[i - 2]) fail("needs strictly increasing wavelengths");
        }
        break;
    default:
        break;
    }
}

} // namespace

const char* param_type_name(ParamType type) {
    for (const TypeSpelling& s : kTypeSpellings)
        if (s.type == type) return s.name;
    return "?";
}

ParamList ParamList::parse(Lexer& lexer) {
    ParamList list;
    while (lexer.peek().kind == Token::String) {
        Token decl = lexer.next();
        std::istringstream words(decl.text);
        std::string type, name, extra;
        words >> type >> name;
        if (type.empty() || name.empty() || (words >> extra))
            throw SceneError(decl.loc, "malformed parameter declaration \"" + decl.text +
                                           "\" (expected \"type name\")");
        Param p;
        if (!lookup_type(type, p.type))
            throw SceneError(decl.loc,
                             "unknown parameter type \"" + type + "\" in \"" + decl.text +
                                 "\" (expected integer, float, point2, vector2, point3, vector3, "
                                 "normal3, rgb, spectrum, blackbody, bool, string or texture)");
        p.type_name = type;
        p.name = name;
        p.loc = decl.loc;

        if (lexer.peek().kind == Token::LeftBracket) {
            lexer.next();
            while (true) {
                Token t = lexer.next();
                if (t.kind == Token::RightBracket) break;
                if (t.kind == Token::End)
                    throw SceneError(decl.loc, "parameter \"" + p.decl() +
                                                   "\": missing ']' before the end of the file");
                add_value(p, t);
            }
        } else {
            Token t = lexer.next();
            if (t.kind == Token::End || t.kind == Token::RightBracket)
                throw SceneError(t.loc, "expected a value for parameter \"" + p.decl() +
                                            "\", found " + t.describe());
            add_value(p, t);
        }
        validate(p);
        for (const Param& q : list.params_)
            if (q.name == p.name)
                throw SceneError(p.loc, fmt::format("parameter \"{}\" is given twice (first at "
                                                    "line {}, column {})",
                                                    p.name, q.loc.line, q.loc.column));
        list.params_.push_back(std::move(p));
    }
    return list;
}

const Param* ParamList::find(const std::string& name) const {
    for (const Param& p : params_) {
        if (p.name == name) {
            p.used = true;
            return &p;
        }
    }
    return nullptr;
}

void ParamList::fail(const Param& p, const std::string& what) const {
    std::string of = context_.empty() ? "" : " of " + context_;
    throw SceneError(p.loc, "parameter \"" + p.decl() + "\"" + of + " " + what);
}

void ParamList::expect_type(const Param& p, std::initializer_list<ParamType> types) const {
    for (ParamType t : types)
        if (p.type == t) return;
    std::string expected;
    size_t i = 0;
    for (ParamType t : types) {
        if (i > 0) expected += i + 1 == types.size() ? " or " : ", ";
        expected += param_type_name(t);
        ++i;
    }
    fail(p, "has type " + p.type_name + ", expected " + expected);
}

void ParamList::expect_count(const Param& p, size_t count) const {
    if (p.count() != count)
        fail(p, fmt::format("needs {} value{}, got {}", count, count == 1 ? "" : "s", p.count()));
}

void ParamList::check_range(const Param& p, Range range) const {
    for (double v : p.numbers) {
        if (range == Range::NonNegative && v < 0)
            fail(p, fmt::format("must not be negative (got {})", v));
        if (range == Range::Positive && v <= 0)
            fail(p, fmt::format("must be positive (got {})", v));
    }
}

float ParamList::get_float(const std::string& name, float def, Range range) const {
    const Param* p = find(name);
    if (!p) return def;
    expect_type(*p, {ParamType::Float});
    expect_count(*p, 1);
    check_range(*p, range);
    return float(p->numbers[0]);
}

int ParamList::get_int(const std::string& name, int def, Range range) const {
    const Param* p = find(name);
    if (!p) return def;
    expect_type(*p, {ParamType::Integer});
    expect_count(*p, 1);
    check_range(*p, range);
    return int(p->numbers[0]);
}

bool ParamList::get_bool(const std::string& name, bool def) const {
    const Param* p = find(name);
    if (!p) return def;
    expect_type(*p, {ParamType::Bool});
    expect_count(*p, 1);
    return p->bools[0];
}

std::string ParamList::get_string(const std::string& name, const std::string& def) const {
    const Param* p = find(name);
    if (!p) return def;
    expect_type(*p, {ParamType::String});
    expect_count(*p, 1);
    return p->strings[0];
}

std::vector<float> ParamList::get_floats(const std::string& name, Range range) const {
    const Param* p = find(name);
    if (!p) return {};
    expect_type(*p, {ParamType::Float});
    check_range(*p, range);
    return std::vector<float>(p->numbers.begin(), p->numbers.end());
}

std::vector<int> ParamList::get_ints(const std::string& name, Range range) const {
    const Param* p = find(name);
    if (!p) return {};
    expect_type(*p, {ParamType::Integer});
    check_range(*p, range);
    return std::vector<int>(p->numbers.begin(), p->numbers.end());
}

namespace {
std::vector<float3> to_float3s(const std::vector<double>& v) {
    std::vector<float3> out;
    out.reserve(v.size() / 3);
    for (size_t i = 0; i + 2 < v.size(); i += 3)
        out.push_back(make_float3(float(v[i]), float(v[i + 1]), float(v[i + 2])));
    return out;
}
} // namespace

std::vector<float3> ParamList::get_point3s(const std::string& name) const {
    const Param* p = find(name);
    if (!p) return {};
    expect_type(*p, {ParamType::Point3});
    return to_float3s(p->numbers);
}

std::vector<float3> ParamList::get_normals(const std::string& name) const {
    const Param* p = find(name);
    if (!p) return {};
    expect_type(*p, {ParamType::Normal3});
    return to_float3s(p->numbers);
}

std::vector<float2> ParamList::get_point2s(const std::string& name) const {
    const Param* p = find(name);
    if (!p) return {};
    expect_type(*p, {ParamType::Point2, ParamType::Float});
    if (p->numbers.size() % 2 != 0)
        fail(*p, fmt::format("needs (u, v) pairs, got {} values", p->numbers.size()));
    std::vector<float2> out;
    for (size_t i = 0; i + 1 < p->numbers.size(); i += 2)
        out.push_back(make_float2(float(p->numbers[i]), float(p->numbers[i + 1])));
    return out;
}

void ParamList::mark_all_used() const {
    for (const Param& p : params_)
        p.used = true;
}

std::vector<const Param*> ParamList::unused() const {
    std::vector<const Param*> out;
    for (const Param& p : params_)
        if (!p.used) out.push_back(&p);
    return out;
}

} // namespace mltedit
