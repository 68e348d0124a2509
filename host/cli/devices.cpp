// `mltedit devices`: every OpenCL platform and device, with the index --device accepts.
#include "host/cli/commands.h"
#include "host/cl/device.h"

#include <fmt/format.h>

namespace mltedit::cli {

Command add_devices_command(CLI::App& app) {
    app.add_subcommand("devices", "List OpenCL platforms and devices");
    return [] {
        std::vector<DeviceEntry> all = list_devices();
        DeviceEntry def = select_device("");
        for (size_t i = 0; i < all.size(); ++i) {
            const DeviceEntry& e = all[i];
            bool is_default = e.device.get() == def.device.get();
            fmt::print("[{}] {} / {}{}\n", i, e.platform_name, e.device_name,
                       is_default ? "  (default)" : "");
            fmt::print("    {}, driver {}, {} compute units, {} MiB, {}, int64 atomics: {}\n",
                       e.device_version, e.driver_version, e.compute_units, e.global_mem >> 20,
                       e.is_cpu ? "CPU" : "GPU/accelerator", e.has_int64_atomics ? "yes" : "no");
        }
        return 0;
    };
}

} // namespace mltedit::cli
