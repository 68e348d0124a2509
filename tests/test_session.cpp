// `mltedit session` (issue 15, host/cli/session.cpp): it picks up a saved edit, survives a
// broken one with a file:line:col message, and SIGINT ends it with exit 0 and nothing but its
// outputs left.
#include "meshio/image_io.h"
#include "tests/support/run_cli.h"

#include <catch2/catch.hpp>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>
#include <thread>

using namespace mltedit;
namespace fs = std::filesystem;

namespace {

const std::string kBox = MLTEDIT_SOURCE_DIR "/scenes/cornell-box/scene.pbrt";

// An edit that makes the tall box a diffuse of this reflectance.
void write_edit(const std::string& path, const std::string& rgb) {
    // Written beside and renamed into place, as editors save: the session must see a rename.
    std::ofstream(path + ".new") << "MakeNamedMaterial \"TallBox\"\n"
                                 << "    \"string type\" [ \"diffuse\" ]\n"
                                 << "    \"rgb reflectance\" [ " << rgb << " ]\n";
    fs::rename(path + ".new", path);
}

// Waits up to `seconds` for `text` to appear `count` times in the log.
bool wait_for(const std::string& log, const std::string& text, int count, double seconds) {
    auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
        std::string s = test::read_text(log);
        int n = 0;
        for (size_t at = s.find(text); at != std::string::npos; at = s.find(text, at + 1))
            ++n;
        if (n >= count) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
}

// Kills a session a failed check left running.
struct Reaper {
    pid_t pid;
    ~Reaper() {
        if (pid > 0 && ::waitpid(pid, nullptr, WNOHANG) == 0) {
            ::kill(pid, SIGKILL);
            ::waitpid(pid, nullptr, 0);
        }
    }
};

double mean_of(const std::string& exr) {
    Image im = read_exr(exr);
    double sum = 0;
    for (float v : im.layers.at(0).rgb)
        sum += v;
    return sum / im.layers.at(0).rgb.size();
}

} // namespace

TEST_CASE("a session picks up a saved edit, survives a broken one and ends cleanly on SIGINT",
          "[session][cli]") {
    test::TempDir dir;
    const std::string edit = dir.str("edit.pbrt"), log = dir.str("log"), out = dir.str("out.exr");
    REQUIRE(test::run_mltedit("render " + kBox + " --resolution 32x32 --maxdepth 3 --spp 64 -q -o " +
                              dir.str("h.exr"))
                .status == 0);
    write_edit(edit, "0.9 0.9 0.9");
    pid_t pid = test::spawn_mltedit({"session", kBox, "--edit", edit, "--source", dir.str("h.exr"),
                                     "--resolution", "32x32", "--maxdepth", "3", "--spp", "16",
                                     "-o", out},
                                    log);
    REQUIRE(pid > 0);
    Reaper reaper{pid};
    // The first edit (a white tall box) renders to the end.
    if (!wait_for(log, "(done)", 1, 120)) FAIL(test::read_text(log));
    const double white = mean_of(out);
    // A save: a black tall box. The image gets darker.
    write_edit(edit, "0 0 0");
    if (!wait_for(log, "(done)", 2, 60)) FAIL(test::read_text(log));
    const double black = mean_of(out);
    CHECK(black < 0.95 * white);
    // A broken save: reported with file:line:col, and the session goes on.
    std::ofstream(edit) << "MakeNamedMaterial \"TallBox\"\n    \"string type\" [ \"diffuse\"\n";
    if (!wait_for(log, "keeping the last good edit", 1, 30)) FAIL(test::read_text(log));
    CHECK_THAT(test::read_text(log), Catch::Contains("edit.pbrt:2:"));
    // An edit naming a material the scene lacks: reported the same way.
    std::ofstream(edit) << "MakeNamedMaterial \"NoSuch\"\n    \"string type\" [ \"diffuse\" ]\n";
    if (!wait_for(log, "keeping the last good edit", 2, 30)) FAIL(test::read_text(log));
    CHECK_THAT(test::read_text(log), Catch::Contains("names no material of the scene"));
    // Still alive, and still holding the last good edit's image.
    CHECK(::waitpid(pid, nullptr, WNOHANG) == 0);
    CHECK(mean_of(out) == black);
    // SIGINT: exit 0 and only the outputs left beside the inputs.
    ::kill(pid, SIGINT);
    int status = -1;
    REQUIRE(::waitpid(pid, &status, 0) == pid);
    reaper.pid = -1;
    CHECK(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 0);
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir.path()))
        names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    CHECK(names == std::vector<std::string>{"edit.pbrt", "h.exr", "h.png", "log", "out.exr",
                                            "out.png"});
}

TEST_CASE("SIGINT in the middle of a session's re-render leaves no temporary file",
          "[session][cli]") {
    test::TempDir dir;
    const std::string edit = dir.str("edit.pbrt"), log = dir.str("log");
    REQUIRE(test::run_mltedit("render " + kBox + " --resolution 32x32 --maxdepth 3 --spp 16 -q -o " +
                              dir.str("h.exr"))
                .status == 0);
    write_edit(edit, "0.2 0.8 0.2");
    // A long re-render, refined every 0.1 s: the signal comes while it samples and writes.
    pid_t pid = test::spawn_mltedit({"session", kBox, "--edit", edit, "--source", dir.str("h.exr"),
                                     "--resolution", "32x32", "--maxdepth", "3", "--spp", "100000",
                                     "--progressive", "0.1", "-o", dir.str("out.exr")},
                                    log);
    REQUIRE(pid > 0);
    Reaper reaper{pid};
    if (!wait_for(log, "refinement 3:", 1, 120)) FAIL(test::read_text(log));
    ::kill(pid, SIGINT);
    int status = -1;
    REQUIRE(::waitpid(pid, &status, 0) == pid);
    reaper.pid = -1;
    INFO(test::read_text(log));
    CHECK(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 0);
    for (const auto& e : fs::directory_iterator(dir.path()))
        CHECK(e.path().string().find(".tmp-") == std::string::npos);
    CHECK(fs::exists(dir.str("out.exr")));
    CHECK(fs::exists(dir.str("out.png")));
}
