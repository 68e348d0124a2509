// Open MPI (issue 16, host/util/world.h): `mpirun -np N mltedit ...` gives the same bits as one
// process for path tracing, PSSMLT, the difference chain and a rerender (and RJN16), and a rank
// that fails ends the job with its message and no output. Runs mpirun on localhost; exits 77
// (skipped, with a notice) where this build has no MPI or mpirun is missing.
#include "host/util/world.h"
#include "meshio/image_io.h"
#include "tests/support/run_cli.h"

#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

using namespace mltedit;
namespace fs = std::filesystem;

namespace {

const std::string kBox = MLTEDIT_SOURCE_DIR "/scenes/cornell-box/scene.pbrt";
const std::string kGold = MLTEDIT_SOURCE_DIR "/scenes/cornell-box/edits/tallbox-gold.pbrt";
const std::string kSmall = " --resolution 32x32 --maxdepth 3 --spp 16 -q";

// One thread per rank (the ranks share this machine's cores), and mpirun allowed as root (CI).
const std::string kMpiEnv = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
                            "OMPI_MCA_rmaps_base_oversubscribe=1 POCL_MAX_PTHREAD_COUNT=1";

bool have_mpirun() { return std::system("command -v mpirun > /dev/null 2>&1") == 0; }

// `mltedit ARGS` with `ranks` ranks (1: a plain process), under a 2-minute limit: a hang fails.
test::CliResult run_ranks(int ranks, const std::string& args, const std::string& env = "") {
    if (ranks == 1) return test::run_mltedit(args, env);
    const std::string cmd = "timeout 120 mpirun -np " + std::to_string(ranks) + " " +
                            MLTEDIT_BINARY + " " + args + " 2>&1";
    test::CliResult r;
    FILE* pipe = ::popen((env + " " + kMpiEnv + " " + cmd).c_str(), "r");
    REQUIRE(pipe);
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0)
        r.output.append(buf, n);
    int st = ::pclose(pipe);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
}

// Every layer's pixels, bit for bit (the metadata differs: times, and mltedit:ranks).
void check_same_pixels(const std::string& a, const std::string& b) {
    Image x = read_exr(a), y = read_exr(b);
    REQUIRE(x.layers.size() == y.layers.size());
    for (size_t i = 0; i < x.layers.size(); ++i) {
        INFO("layer '" << x.layers[i].name << "'");
        REQUIRE(x.layers[i].rgb.size() == y.layers[i].rgb.size());
        CHECK(std::memcmp(x.layers[i].rgb.data(), y.layers[i].rgb.data(),
                          x.layers[i].rgb.size() * sizeof(float)) == 0);
    }
}

struct SkipWithoutMpi {
    SkipWithoutMpi() {
        if (!world::mpi_built() || !have_mpirun()) {
            std::fprintf(stderr, "test_mpi: skipped: %s\n",
                         world::mpi_built() ? "no mpirun on PATH (apt-get install openmpi-bin)"
                                            : "this build has no MPI (libopenmpi-dev)");
            std::exit(77);
        }
    }
} skip_without_mpi;

} // namespace

TEST_CASE("1, 2 and 3 ranks give the same bits for path, pssmlt, difference and rerender",
          "[mpi][cli]") {
    test::TempDir dir;
    REQUIRE(test::run_mltedit("render " + kBox + kSmall + " -o " + dir.str("h.exr")).status == 0);
    const struct {
        const char* name;
        std::string args;
    } cases[] = {
        {"path", "render " + kBox + kSmall},
        {"pssmlt", "render " + kBox + kSmall + " --integrator pssmlt"},
        {"difference", "render " + kBox + kSmall + " --integrator difference --edit " + kGold},
        {"rerender ours", "rerender " + kBox + kSmall + " --edit " + kGold + " --source " +
                              dir.str("h.exr")},
        {"rerender rjn16", "rerender " + kBox + kSmall + " --edit " + kGold + " --source " +
                               dir.str("h.exr") + " --method rjn16"},
    };
    for (const auto& c : cases) {
        INFO(c.name);
        const std::string one = dir.str(std::string("one-") + c.name + ".exr");
        test::CliResult r1 = run_ranks(1, c.args + " -o '" + one + "'");
        INFO(r1.output);
        REQUIRE(r1.status == 0);
        for (int ranks : {2, 3}) {
            if (ranks == 3 && std::string(c.name) != "pssmlt") continue; // 3 ranks: one case
            INFO(ranks << " ranks");
            const std::string many = dir.str(std::string("many-") + c.name + ".exr");
            test::CliResult r = run_ranks(ranks, c.args + " -o '" + many + "'");
            INFO(r.output);
            REQUIRE(r.status == 0);
            check_same_pixels(one, many);
            Image m = read_exr(many);
            CHECK(m.metadata.at("mltedit:ranks") == std::to_string(ranks));
        }
    }
}

TEST_CASE("a failing rank ends the job with its error and no output", "[mpi][cli]") {
    test::TempDir dir;
    test::CliResult r = run_ranks(2, "render " + kBox + kSmall + " -o " + dir.str("x.exr"),
                                  "MLTEDIT_FAULT_RANK=1");
    INFO(r.output);
    CHECK(r.status != 0);
    CHECK(r.status != 124); // not the timeout: no rank waited forever
    CHECK_THAT(r.output, Catch::Contains("rank 1 of 2"));
    CHECK_THAT(r.output, Catch::Contains("fault injected"));
    CHECK(fs::is_empty(dir.path()));
}

TEST_CASE("a clock under mpirun is refused with a reason", "[mpi][cli]") {
    test::TempDir dir;
    test::CliResult r =
        run_ranks(2, "render " + kBox + kSmall + " --time 1 -o " + dir.str("x.exr"));
    INFO(r.output);
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains("--time and --progressive run in one process"));
    CHECK(fs::is_empty(dir.path()));
}
