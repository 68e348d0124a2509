// mltedit: re-render a pbrt scene after a material edit (see README.md).
#include "host/cli/commands.h"
#include "host/cl/device.h"
#include "host/util/world.h"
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
    // Under mpirun, every rank runs the command; a rank that fails ends the whole job
    // (world::abort_job) so that no rank waits forever in a collective call.
    mltedit::world::init(&argc, &argv);
    std::string error;
    try {
        for (auto& [sub, run] : commands)
            if (sub->parsed()) {
                int status = run();
                mltedit::world::finalize();
                return status;
            }
    } catch (const mltedit::SceneError& e) {
        error = e.what();
    } catch (const mltedit::OpenClError& e) {
        error = fmt::format("mltedit: OpenCL: {}", e.what());
    } catch (const cl::Error& e) {
        error = fmt::format("mltedit: OpenCL call {} failed: {}", e.what(),
                            mltedit::cl_error_name(e.err()));
    } catch (const mltedit::ImageError& e) {
        error = fmt::format("mltedit: {}", e.what());
    } catch (const std::exception& e) {
        error = fmt::format("mltedit: error: {}", e.what());
    }
    if (mltedit::world::distributed()) mltedit::world::abort_job(error);
    fmt::print(stderr, "{}\n", error);
    mltedit::world::finalize();
    return 1;
}
