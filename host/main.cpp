// mltedit: re-render a pbrt scene after a material edit (see README.md).
#include "host/cli/commands.h"
#include "host/cl/device.h"
#include "meshio/image_io.h"
#include "meshio/scene_desc.h"

#include <fmt/format.h>

#include <map>

int main(int argc, char** argv) {
    CLI::App app{"mltedit: Metropolis re-rendering of pbrt scenes after material edits"};
    app.require_subcommand(1);
    std::map<CLI::App*, mltedit::cli::Command> commands;
    auto add = [&](auto factory) {
        size_t before = app.get_subcommands({}).size();
        mltedit::cli::Command c = factory(app);
        commands[app.get_subcommands({})[before]] = c;
    };
    add(mltedit::cli::add_devices_command);
    add(mltedit::cli::add_render_command);
    add(mltedit::cli::add_rerender_command);
    add(mltedit::cli::add_session_command);
    add(mltedit::cli::add_diff_command);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }
    try {
        for (auto& [sub, run] : commands)
            if (sub->parsed()) return run();
    } catch (const mltedit::SceneError& e) {
        fmt::print(stderr, "{}\n", e.what());
    } catch (const mltedit::OpenClError& e) {
        fmt::print(stderr, "mltedit: OpenCL: {}\n", e.what());
    } catch (const cl::Error& e) {
        fmt::print(stderr, "mltedit: OpenCL call {} failed: {}\n", e.what(),
                   mltedit::cl_error_name(e.err()));
    } catch (const mltedit::ImageError& e) {
        fmt::print(stderr, "mltedit: {}\n", e.what());
    } catch (const std::exception& e) {
        fmt::print(stderr, "mltedit: error: {}\n", e.what());
    }
    return 1;
}
