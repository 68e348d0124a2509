// rerender_methods.h: the rerender methods, one file each, behind one table that `rerender` and
// the CLI look up (the CLI's --method choices and help come from it).
//
// To add a method: a host/rerender/method_<name>.cpp with a RerenderFn, a RerenderMethod value
// (rerender.h), and a row in the table of rerender_methods.cpp. The steps the methods share
// (the step-2 chain, the 2-estimate blend) are in host/rerender/rerender_steps.h.
#pragma once

#include "host/rerender/rerender.h"

#include <string>
#include <vector>

namespace mltedit {

// What a method runs on: the device, the kernels, the upload its table entry asks for, and H_M.
struct RerenderInput {
    Device& device;
    const cl::Program& program;
    const DeviceScene& scene;
    const SourceImage& source;
};

using RerenderFn = RerenderOutput (*)(const RerenderInput& input, const RerenderOptions& options);

// The upload a method runs on.
enum class MethodScenes {
    SourceAndTarget, // two-scene upload: S's materials and T's (prepare_scene(S, &T))
    TargetOnly,      // T alone (prepare_scene(T, nullptr))
};

struct RerenderMethodInfo {
    RerenderMethod id;
    const char* name; // --method NAME
    const char* help; // its part of --method's help
    MethodScenes scenes;
    bool needs_n1; // refuses N1 = 0: step 2's importance needs the step-1 difference image
    RerenderFn run;
    std::vector<std::string> kernel_files; // the kernels/*.cl it runs (the blend's NL-means too)
};

// Every method, in the order the CLI lists them.
const std::vector<RerenderMethodInfo>& rerender_methods();
const RerenderMethodInfo& rerender_method(RerenderMethod id);
const RerenderMethodInfo* find_rerender_method(const std::string& name); // nullptr if unknown
std::vector<std::string> rerender_method_names();
std::string rerender_methods_help(); // "NAME: help; NAME: help; ..."

RerenderOutput rerender_ours(const RerenderInput& input, const RerenderOptions& options);
RerenderOutput rerender_rjn16(const RerenderInput& input, const RerenderOptions& options);
RerenderOutput rerender_rjn16_mlt(const RerenderInput& input, const RerenderOptions& options);
RerenderOutput rerender_pssmlt(const RerenderInput& input, const RerenderOptions& options);

} // namespace mltedit
