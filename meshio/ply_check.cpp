// ply_check.cpp: check_ply_file (ply_check.h).
#include "meshio/ply_check.h"

#include <fmt/format.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <vector>

namespace mltedit {

namespace {

struct ScalarType {
    size_t bytes = 0; // 0: not a PLY scalar type
    bool is_signed = false;
    bool is_float = false;
};

ScalarType scalar_type(const std::string& name) {
    static const std::map<std::string, ScalarType> types = {
        {"char", {1, true, false}},     {"int8", {1, true, false}},
        {"uchar", {1, false, false}},   {"uint8", {1, false, false}},
        {"short", {2, true, false}},    {"int16", {2, true, false}},
        {"ushort", {2, false, false}},  {"uint16", {2, false, false}},
        {"int", {4, true, false}},      {"int32", {4, true, false}},
        {"uint", {4, false, false}},    {"uint32", {4, false, false}},
        {"float", {4, true, true}},     {"float32", {4, true, true}},
        {"double", {8, true, true}},    {"float64", {8, true, true}}};
    auto it = types.find(name);
    return it == types.end() ? ScalarType{} : it->second;
}

// The largest value of an integer type (list counts).
uint64_t type_max(const ScalarType& t) {
    return t.is_signed ? (uint64_t(1) << (8 * t.bytes - 1)) - 1
                       : (t.bytes == 8 ? ~uint64_t(0) : (uint64_t(1) << (8 * t.bytes)) - 1);
}

struct Property {
    std::string name;
    bool list = false;
    ScalarType count; // lists only
    ScalarType item;  // the scalar's type, or a list's item type
};

struct Element {
    std::string name;
    size_t line = 0; // the header line that declares it
    uint64_t count = 0;
    std::vector<Property> properties;
    uint64_t min_bytes = 0; // per element, binary: scalars and list counts
    bool has_list = false;
};

struct Header {
    bool ascii = false;
    bool big_endian = false;
    std::vector<Element> elements;
    uint64_t body_offset = 0; // bytes before the body
    size_t lines = 0;         // lines before the body
};

using Fail = std::function<void(const std::string&)>;

// The file's bytes from the body on, buffered, with the offset and (for ASCII) the line.
class BodyReader {
  public:
    BodyReader(std::ifstream& in, uint64_t offset, uint64_t file_size)
        : in_(in), offset_(offset), size_(file_size), buf_(1 << 16) {
        in_.clear();
        in_.seekg((std::streamoff)offset);
    }
    uint64_t offset() const { return offset_; }
    uint64_t remaining() const { return size_ > offset_ ? size_ - offset_ : 0; }
    // The next byte, or -1 at the end of the file.
    int get() {
        if (pos_ == len_ && !refill()) return -1;
        ++offset_;
        return (unsigned char)buf_[pos_++];
    }
    bool read(unsigned char* out, size_t n) {
        for (size_t i = 0; i < n; ++i) {
            int c = get();
            if (c < 0) return false;
            out[i] = (unsigned char)c;
        }
        return true;
    }
    bool skip(uint64_t n) {
        if (n > remaining()) return false;
        if (n <= len_ - pos_) {
            pos_ += (size_t)n;
        } else {
            in_.clear();
            in_.seekg((std::streamoff)(offset_ + n));
            pos_ = len_ = 0;
        }
        offset_ += n;
        return true;
    }

  private:
    bool refill() {
        in_.read(buf_.data(), (std::streamsize)buf_.size());
        len_ = (size_t)std::max<std::streamsize>(in_.gcount(), 0);
        pos_ = 0;
        return len_ > 0;
    }
    std::ifstream& in_;
    uint64_t offset_, size_;
    std::vector<char> buf_;
    size_t pos_ = 0, len_ = 0;
};

Header read_header(std::ifstream& in, uint64_t file_size, const Fail& fail) {
    std::string header(kMaxPlyHeader, '\0');
    in.read(header.data(), (std::streamsize)header.size());
    header.resize((size_t)in.gcount());

    // Lines up to end_header; \r\n endings are accepted.
    std::vector<std::string> lines;
    size_t pos = 0, header_end = std::string::npos;
    while (pos < header.size()) {
        size_t nl = header.find('\n', pos);
        if (nl == std::string::npos) break;
        std::string line = header.substr(pos, nl - pos);
        if (!line.empty() && line.back() == '\r') line.pop_back();
        pos = nl + 1;
        if (line == "end_header") {
            header_end = pos;
            break;
        }
        lines.push_back(line);
    }
    if (lines.empty() || lines[0] != "ply") fail("not a PLY file (it does not start with 'ply')");
    if (header_end == std::string::npos)
        fail(fmt::format("no 'end_header' line within the first {} bytes: the header is "
                         "truncated or damaged",
                         std::min<uint64_t>(file_size, kMaxPlyHeader)));

    // Every line is checked whole, word by word: OpenMesh's own header parser loops forever on
    // a "format" line with trailing bytes ("Unsupported keyword : format", found by tests/fuzz).
    Header h;
    h.body_offset = header_end;
    h.lines = lines.size() + 1;
    bool have_format = false, have_vertex = false;
    for (size_t i = 1; i < lines.size(); ++i) {
        const std::string at = fmt::format("header line {}", i + 1);
        for (unsigned char c : lines[i])
            if ((c < 0x20 && c != '\t') || c > 0x7e)
                fail(fmt::format("{}: a byte 0x{:02x} that is not printable ASCII: the header is "
                                 "damaged",
                                 at, (unsigned)c));
        std::istringstream ls(lines[i]);
        std::vector<std::string> words;
        for (std::string w; ls >> w;)
            words.push_back(w);
        if (words.empty() || words[0] == "comment") continue;
        if (words[0] == "obj_info") {
            // OpenMesh's reader does not skip an obj_info line: it reads on word by word, takes
            // an 'element' there for a declaration, and ran out of memory on one (found by
            // tests/fuzz). A 'comment' word ends that, as a comment line does.
            for (size_t w = 1; w < words.size() && words[w] != "comment"; ++w)
                if (words[w] == "element")
                    fail(fmt::format("{}: an 'obj_info' line with the word 'element' (the mesh "
                                     "reader would take it for a declaration): '{}'",
                                     at, lines[i]));
            continue;
        }
        const std::string& key = words[0];
        if (key == "format") {
            if (have_format) fail(fmt::format("{}: a second 'format' line", at));
            if (words.size() != 3 ||
                (words[1] != "ascii" && words[1] != "binary_little_endian" &&
                 words[1] != "binary_big_endian") ||
                words[2] != "1.0")
                fail(fmt::format("{}: expected 'format ascii|binary_little_endian|"
                                 "binary_big_endian 1.0', got '{}'",
                                 at, lines[i]));
            h.ascii = words[1] == "ascii";
            h.big_endian = words[1] == "binary_big_endian";
            have_format = true;
        } else if (key == "element") {
            if (words.size() != 3 || words[2].find_first_not_of("0123456789") != std::string::npos ||
                words[2].size() > 12)
                fail(fmt::format("{}: expected 'element NAME COUNT', got '{}'", at, lines[i]));
            Element e;
            e.name = words[1];
            e.line = i + 1;
            e.count = std::stoull(words[2]);
            have_vertex = have_vertex || e.name == "vertex";
            h.elements.push_back(e);
        } else if (key == "property") {
            if (h.elements.empty()) fail(fmt::format("{}: a property before any element", at));
            Property p;
            if (words.size() == 5 && words[1] == "list") { // count type, item type, name
                p.list = true;
                p.count = scalar_type(words[2]);
                p.item = scalar_type(words[3]);
                if (!p.count.bytes || !p.item.bytes)
                    fail(fmt::format("{}: unknown list types in '{}'", at, lines[i]));
                if (p.count.is_float)
                    fail(fmt::format("{}: a list count of type '{}': expected an integer type",
                                     at, words[2]));
                p.name = words[4];
            } else if (words.size() == 3) {
                p.item = scalar_type(words[1]);
                if (!p.item.bytes)
                    fail(fmt::format("{}: unknown property type '{}'", at, words[1]));
                p.name = words[2];
            } else {
                fail(fmt::format("{}: expected 'property TYPE NAME' or 'property list "
                                 "COUNT_TYPE ITEM_TYPE NAME', got '{}'",
                                 at, lines[i]));
            }
            Element& e = h.elements.back();
            e.min_bytes += p.list ? p.count.bytes : p.item.bytes;
            e.has_list = e.has_list || p.list;
            e.properties.push_back(p);
        } else {
            fail(fmt::format("{}: unexpected '{}'", at, lines[i]));
        }
    }
    if (!have_format) fail("the header has no 'format' line");
    if (!have_vertex) fail("the header declares no 'element vertex'");
    // Items without properties have nothing to read, so the walk below cannot check the body
    // against them, and OpenMesh's reader behind it ran out of memory on one (a 135-byte file of
    // 7 property-less vertices, found by tests/fuzz). Vertices also need their positions.
    for (const Element& e : h.elements) {
        if (e.count > 0 && e.properties.empty())
            fail(fmt::format("header line {}: element '{}' has {} items but no properties", e.line,
                             e.name, e.count));
        if (e.name != "vertex" || e.count == 0) continue;
        for (const char* axis : {"x", "y", "z"}) {
            bool found = false;
            for (const Property& p : e.properties)
                found = found || (p.name == axis && !p.list);
            if (!found)
                fail(fmt::format("header line {}: element 'vertex' has no 'property TYPE {}': "
                                 "the loader needs positions x, y and z",
                                 e.line, axis));
        }
    }

    // What the declared elements need at the least, against what follows the header: the
    // quick refusal of a truncated file, before the walk finds where it ends.
    const uint64_t body = file_size > header_end ? file_size - header_end : 0;
    long double need = 0;
    std::string declared;
    for (const Element& e : h.elements) {
        need += (long double)e.count *
                (h.ascii ? 2.0L * e.properties.size() : (long double)e.min_bytes);
        declared += fmt::format("{}{} {}", declared.empty() ? "" : ", ", e.count, e.name);
    }
    if (h.ascii && need > 0) need -= 1; // the file's last value needs no separator after it
    if (need > (long double)body)
        fail(fmt::format("the header declares {}, which need at least {:.0f} bytes, but only {} "
                         "follow it: the file is truncated",
                         declared, (double)need, body));
    return h;
}

void walk_binary(BodyReader& r, const Header& h, const Fail& fail) {
    for (const Element& e : h.elements) {
        if (!e.has_list) { // fixed size: one skip
            if (!r.skip(e.count * e.min_bytes))
                fail(fmt::format("the file ends inside its {} {} elements (binary, {} bytes "
                                 "each): it is truncated",
                                 e.count, e.name, e.min_bytes));
            continue;
        }
        for (uint64_t i = 0; i < e.count; ++i) {
            for (const Property& p : e.properties) {
                const uint64_t at = r.offset();
                auto truncated = [&] {
                    fail(fmt::format("the file ends in {} {} of {} (byte {}, property '{}'): it "
                                     "is truncated",
                                     e.name, i, e.count, at, p.name));
                };
                if (!p.list) {
                    if (!r.skip(p.item.bytes)) truncated();
                    continue;
                }
                unsigned char b[8] = {};
                if (!r.read(b, p.count.bytes)) truncated();
                uint64_t raw = 0;
                for (size_t k = 0; k < p.count.bytes; ++k) {
                    const size_t byte = h.big_endian ? k : p.count.bytes - 1 - k;
                    raw = (raw << 8) | b[byte];
                }
                const bool negative =
                    p.count.is_signed && (raw >> (8 * p.count.bytes - 1)) != 0;
                if (negative)
                    fail(fmt::format("{} {} (byte {}): list '{}' has a negative count", e.name, i,
                                     at, p.name));
                if ((long double)raw * p.item.bytes > (long double)r.remaining())
                    fail(fmt::format("{} {} (byte {}): list '{}' of {} items needs {} bytes, but "
                                     "only {} are left in the file",
                                     e.name, i, at, p.name, raw, raw * p.item.bytes,
                                     r.remaining()));
                r.skip(raw * p.item.bytes);
            }
        }
    }
}

// The next whitespace-separated token of an ASCII body, with the line it starts on; false at the
// end of the file.
bool next_token(BodyReader& r, size_t& line, std::string& token, const Fail& fail) {
    token.clear();
    int c = r.get();
    while (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
        if (c == '\n') ++line;
        c = r.get();
    }
    if (c < 0) return false;
    constexpr size_t kMaxToken = 64;
    while (c >= 0 && c != ' ' && c != '\t' && c != '\r' && c != '\n') {
        if (token.size() == kMaxToken)
            fail(fmt::format("line {}: a value longer than {} characters", line, kMaxToken));
        token.push_back((char)c);
        c = r.get();
    }
    if (c == '\n') ++line; // the separator that ended the token, consumed with it
    return true;
}

// A token that reads whole as a number of the type: decimal digits and signs for integers, and
// also a point and an exponent for floats. Shown in messages as printable text.
bool parses_as(const std::string& token, const ScalarType& t, long double& value) {
    const char* allowed = t.is_float ? "0123456789+-.eE" : "0123456789+-";
    if (token.empty() || token.find_first_not_of(allowed) != std::string::npos) return false;
    char* end = nullptr;
    value = std::strtold(token.c_str(), &end);
    return end == token.c_str() + token.size();
}

std::string printable(const std::string& token) {
    std::string out;
    for (unsigned char c : token)
        out += (c >= 0x20 && c <= 0x7e) ? std::string(1, (char)c) : fmt::format("\\x{:02x}", c);
    return out;
}

void walk_ascii(BodyReader& r, const Header& h, const Fail& fail) {
    size_t line = h.lines + 1;
    std::string token;
    for (const Element& e : h.elements) {
        for (uint64_t i = 0; i < e.count; ++i) {
            for (const Property& p : e.properties) {
                auto value = [&](const ScalarType& t, const char* what) -> long double {
                    if (!next_token(r, line, token, fail))
                        fail(fmt::format("the file ends in {} {} of {} (property '{}'): it is "
                                         "truncated",
                                         e.name, i, e.count, p.name));
                    long double v = 0;
                    if (!parses_as(token, t, v))
                        fail(fmt::format("line {}: {} {}: expected {} for '{}', got '{}'", line,
                                         e.name, i, what, p.name, printable(token)));
                    return v;
                };
                if (!p.list) {
                    value(p.item, p.item.is_float ? "a number" : "an integer");
                    continue;
                }
                const long double n = value(p.count, "a list count");
                if (n < 0 || n > (long double)type_max(p.count))
                    fail(fmt::format("line {}: {} {}: list '{}' has count {}: expected 0 to {}",
                                     line, e.name, i, p.name, printable(token),
                                     type_max(p.count)));
                // Each item needs a digit and, but for the file's last, a separator.
                if (n > 0 && 2 * n - 1 > (long double)r.remaining())
                    fail(fmt::format("line {}: {} {}: list '{}' of {} items, but only {} bytes "
                                     "are left in the file",
                                     line, e.name, i, p.name, printable(token), r.remaining()));
                for (uint64_t k = 0; k < (uint64_t)n; ++k)
                    value(p.item, p.item.is_float ? "a number" : "an integer");
            }
        }
    }
}

} // namespace

void check_ply_file(const std::string& path, const SourceLoc& where) {
    const Fail fail = [&](const std::string& what) {
        throw SceneError(where, fmt::format("mesh file '{}': {}", path, what));
    };
    std::ifstream in(path, std::ios::binary);
    if (!in) fail("cannot be opened");
    std::error_code ec;
    const uint64_t file_size = std::filesystem::file_size(path, ec);
    const Header h = read_header(in, file_size, fail);
    BodyReader reader(in, h.body_offset, file_size);
    if (h.ascii)
        walk_ascii(reader, h, fail);
    else
        walk_binary(reader, h, fail);
}

} // namespace mltedit
