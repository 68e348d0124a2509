#include "host/cl/kernel_sources.h"

#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace mltedit {
namespace {

std::string read_kernel_file(const std::string& name, const std::string& included_from) {
    if (const char* dir = std::getenv("MLTEDIT_KERNEL_DIR"); dir && *dir) {
        std::ifstream in(std::string(dir) + "/" + name, std::ios::binary);
        if (in) {
            std::ostringstream ss;
            ss << in.rdbuf();
            return ss.str();
        }
    } else {
        for (const EmbeddedKernelFile& f : embedded_kernel_files())
            if (name == f.name) return f.text;
    }
    throw std::runtime_error(
        "kernel source \"" + name + "\" not found" +
        (included_from.empty() ? "" : " (included from " + included_from + ")"));
}

// Directory part of a relative kernel file name ("shared/bsdf/bsdf.h" -> "shared/bsdf/").
std::string dir_of(const std::string& name) {
    size_t slash = name.rfind('/');
    return slash == std::string::npos ? "" : name.substr(0, slash + 1);
}

// Collapses "shared/../shared/x.h" style paths.
std::string normalize_path(const std::string& path) {
    std::vector<std::string> parts;
    std::stringstream ss(path);
    std::string part;
    while (std::getline(ss, part, '/')) {
        if (part == "..") {
            if (!parts.empty()) parts.pop_back();
        } else if (!part.empty() && part != ".") {
            parts.push_back(part);
        }
    }
    std::string out;
    for (size_t i = 0; i < parts.size(); ++i)
        out += (i ? "/" : "") + parts[i];
    return out;
}

void expand(const std::string& name, const std::string& included_from, std::set<std::string>& done,
            std::string& out) {
    if (!done.insert(name).second) return;
    std::istringstream in(read_kernel_file(name, included_from));
    std::string line;
    int line_no = 0;
    out += "#line 1 \"" + name + "\"\n";
    while (std::getline(in, line)) {
        ++line_no;
        size_t pos = line.find_first_not_of(" \t");
        if (pos != std::string::npos && line.compare(pos, 8, "#include") == 0) {
            size_t q1 = line.find('"', pos);
            size_t q2 = q1 == std::string::npos ? q1 : line.find('"', q1 + 1);
            if (q2 != std::string::npos) {
                std::string inc = line.substr(q1 + 1, q2 - q1 - 1);
                // Kernel files spell includes from the repository root, as the host's C++ does
                // ("kernels/shared/core/types.h"); embedded names are relative to kernels/. A
                // relative include resolves against the including file's folder, as a C
                // compiler would.
                const std::string root = "kernels/";
                std::string resolved = inc.compare(0, root.size(), root) == 0
                                           ? normalize_path(inc.substr(root.size()))
                                           : normalize_path(dir_of(name) + inc);
                expand(resolved, name + ":" + std::to_string(line_no), done, out);
                out += "#line " + std::to_string(line_no + 1) + " \"" + name + "\"\n";
                continue;
            }
        }
        out += line;
        out += '\n';
    }
}

} // namespace

std::string assemble_kernel_program(const std::vector<std::string>& entry_files) {
    std::set<std::string> done;
    std::string out;
    for (const std::string& f : entry_files)
        expand(f, "", done, out);
    return out;
}

std::vector<std::string> embedded_kernel_entry_files() {
    std::vector<std::string> names;
    for (const EmbeddedKernelFile& f : embedded_kernel_files()) {
        std::string n = f.name;
        if (n.size() > 3 && n.compare(n.size() - 3, 3, ".cl") == 0) names.push_back(n);
    }
    return names;
}

} // namespace mltedit
