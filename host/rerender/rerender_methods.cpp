#include "host/rerender/rerender_methods.h"

#include <fmt/format.h>

#include <stdexcept>

namespace mltedit {

const std::vector<RerenderMethodInfo>& rerender_methods() {
    using S = MethodScenes;
    static const std::vector<RerenderMethodInfo> methods = {
        {RerenderMethod::Ours, "ours", "the paper's method", S::SourceAndTarget, true,
         rerender_ours, {"pssmlt.cl", "nlmeans.cl"}},
        {RerenderMethod::Rjn16, "rjn16", "image-space control variates with independent samples",
         S::SourceAndTarget, false, rerender_rjn16, {"rjn16.cl", "nlmeans.cl"}},
        {RerenderMethod::Rjn16Mlt, "rjn16-mlt", "the paper's baseline", S::SourceAndTarget, false,
         rerender_rjn16_mlt, {"pssmlt.cl", "nlmeans.cl"}},
        {RerenderMethod::Pssmlt, "pssmlt", "T from scratch", S::TargetOnly, false, rerender_pssmlt,
         {"pssmlt.cl", "nlmeans.cl"}},
    };
    return methods;
}

const RerenderMethodInfo& rerender_method(RerenderMethod id) {
    for (const RerenderMethodInfo& m : rerender_methods())
        if (m.id == id) return m;
    throw std::logic_error("rerender: a method missing from the table");
}

const RerenderMethodInfo* find_rerender_method(const std::string& name) {
    for (const RerenderMethodInfo& m : rerender_methods())
        if (name == m.name) return &m;
    return nullptr;
}

std::vector<std::string> rerender_method_names() {
    std::vector<std::string> names;
    for (const RerenderMethodInfo& m : rerender_methods())
        names.push_back(m.name);
    return names;
}

std::string rerender_methods_help() {
    std::string help;
    for (const RerenderMethodInfo& m : rerender_methods())
        help += fmt::format("{}{}: {}", help.empty() ? "" : "; ", m.name, m.help);
    return help;
}

} // namespace mltedit
