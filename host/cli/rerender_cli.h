// rerender_cli.h: the options and steps `mltedit rerender` and `mltedit session` share: every
// rerender option, the split, the source request, the edited scene and the output's layers and
// metadata (host/cli/rerender.cpp).
#pragma once

#include "host/cli/common_options.h"
#include "host/cl/device.h"
#include "host/rerender/rerender_methods.h"
#include "host/rerender/source_image.h"

#include <string>
#include <utility>
#include <vector>

namespace mltedit::cli {

struct RerenderCli {
    CommonOptions common;
    std::string edit, source, split, method = "ours", variance = "batch";
    int source_spp = 4096;
    bool force_source = false, no_shortcut = false;
    MltOptions mlt;
    NlmOptions nlm;
    double importance_noise = 0.0; // RerenderOptions::importance_noise
    double importance_relative = 0.5; // RerenderOptions::importance_relative
};

// --edit, --source, --split, --method and the rest of rerender's own options.
void add_rerender_options(CLI::App& sub, RerenderCli& c);

// N1 and N2 from --split and --spp (default 256, half and half), checked against the method;
// under --time without --spp, ceilings in the split's ratio.
std::pair<double, double> split_of(const RerenderCli& c, const RerenderMethodInfo& method);

RerenderOptions rerender_options(const RerenderCli& c, const RerenderMethodInfo& method, double n1,
                                 double n2);
SourceRequest source_request(const RerenderCli& c);

// Writes the re-render's layers and metadata into `out`; returns the stage-time summary.
std::string take_output(const RerenderOutput& r, Image& out);

// The mutations (samples) per pixel each step reached, as "N1:N2".
std::string reached_split(const RerenderOutput& r);

// S, the EXR to write (checked before the edit is read, as it names S's Film), and T.
struct EditedScene {
    SceneDesc s, t;
    std::string exr;
    std::vector<std::string> edited; // the materials T changes
};
EditedScene load_edit(const RerenderCli& c);

void add_run_metadata(const RerenderCli& c, double n1, double n2, const EditedScene& e,
                      const Device& device, Image& out);

// An edit that changes no material: the source image itself.
void take_source(const RerenderCli& c, const SourceImage& src, Image& out);

} // namespace mltedit::cli
