// ply_header.cpp: check_ply_header (ply_header.h).
#include "meshio/ply_header.h"

#include <fmt/format.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

namespace mltedit {

namespace {

// Bytes of a binary PLY scalar type, 0 if the name is not one.
size_t scalar_bytes(const std::string& type) {
    static const std::map<std::string, size_t> sizes = {
        {"char", 1},  {"uchar", 1},  {"int8", 1},    {"uint8", 1},   {"short", 2},
        {"ushort", 2}, {"int16", 2}, {"uint16", 2},  {"int", 4},     {"uint", 4},
        {"int32", 4}, {"uint32", 4}, {"float", 4},   {"float32", 4}, {"double", 8},
        {"float64", 8}};
    auto it = sizes.find(type);
    return it == sizes.end() ? 0 : it->second;
}

struct Element {
    std::string name;
    uint64_t count = 0;
    uint64_t min_bytes = 0; // per element, binary
    uint64_t properties = 0;
};

} // namespace

void check_ply_header(const std::string& path, const SourceLoc& where) {
    auto fail = [&](const std::string& what) {
        throw SceneError(where, fmt::format("mesh file '{}': {}", path, what));
    };
    std::ifstream in(path, std::ios::binary);
    if (!in) fail("cannot be opened");
    std::error_code ec;
    const uint64_t file_size = std::filesystem::file_size(path, ec);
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
    bool ascii = false, have_format = false, have_vertex = false;
    std::vector<Element> elements;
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
        if (words.empty() || words[0] == "comment" || words[0] == "obj_info") continue;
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
            ascii = words[1] == "ascii";
            have_format = true;
        } else if (key == "element") {
            if (words.size() != 3 || words[2].find_first_not_of("0123456789") != std::string::npos ||
                words[2].size() > 12)
                fail(fmt::format("{}: expected 'element NAME COUNT', got '{}'", at, lines[i]));
            Element e;
            e.name = words[1];
            e.count = std::stoull(words[2]);
            have_vertex = have_vertex || e.name == "vertex";
            elements.push_back(e);
        } else if (key == "property") {
            if (elements.empty()) fail(fmt::format("{}: a property before any element", at));
            size_t bytes;
            if (words.size() == 5 && words[1] == "list") { // count type, item type, name
                bytes = scalar_bytes(words[2]);
                if (!bytes || !scalar_bytes(words[3]))
                    fail(fmt::format("{}: unknown list types in '{}'", at, lines[i]));
            } else if (words.size() == 3) {
                bytes = scalar_bytes(words[1]);
                if (!bytes) fail(fmt::format("{}: unknown property type '{}'", at, words[1]));
            } else {
                fail(fmt::format("{}: expected 'property TYPE NAME' or 'property list "
                                 "COUNT_TYPE ITEM_TYPE NAME', got '{}'",
                                 at, lines[i]));
            }
            elements.back().min_bytes += bytes;
            elements.back().properties += 1;
        } else {
            fail(fmt::format("{}: unexpected '{}'", at, lines[i]));
        }
    }
    if (!have_format) fail("the header has no 'format' line");
    if (!have_vertex) fail("the header declares no 'element vertex'");

    // What the declared elements need at the least, against what follows the header.
    const uint64_t body = file_size > header_end ? file_size - header_end : 0;
    long double need = 0;
    std::string declared;
    for (const Element& e : elements) {
        need += (long double)e.count * (ascii ? 2.0L * std::max<uint64_t>(e.properties, 1)
                                              : (long double)e.min_bytes);
        declared += fmt::format("{}{} {}", declared.empty() ? "" : ", ", e.count, e.name);
    }
    if (need > (long double)body)
        fail(fmt::format("the header declares {}, which need at least {:.0f} bytes, but only {} "
                         "follow it: the file is truncated",
                         declared, (double)need, body));
}

} // namespace mltedit
