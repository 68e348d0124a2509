// The command line: bad input gets a clear error naming file, line and what was expected, and
// never leaves an output file behind; devices and diff work.
#include "meshio/image_io.h"
#include "tests/support/run_cli.h"

#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sys/wait.h>
#include <thread>
#include <vector>


using namespace mltedit;
namespace fs = std::filesystem;

namespace {

const std::string kBox = MLTEDIT_SOURCE_DIR "/scenes/cornell-box/scene.pbrt";

void write_file(const std::string& path, const std::string& text) {
    std::ofstream(path) << text;
}

} // namespace

TEST_CASE("render writes an EXR with variance layers and metadata, and a PNG", "[cli]") {
    test::TempDir dir;
    test::CliResult r = test::run_mltedit("render " + kBox + " --resolution 24x16 --spp 4 -o " +
                                          dir.str("box.exr"));
    INFO(r.output);
    REQUIRE(r.status == 0);
    REQUIRE(fs::exists(dir.str("box.png")));
    Image img = read_exr(dir.str("box.exr"));
    CHECK(img.width == 24);
    CHECK(img.height == 16);
    REQUIRE(img.layers.size() == 2);
    CHECK(img.metadata.at("mltedit:spp") == "4");
    CHECK(img.metadata.count("mltedit:device") == 1);
    CHECK(img.metadata.count("mltedit:render_seconds") == 1);
    double sum = 0;
    for (float v : img.layers[0].rgb)
        sum += v;
    CHECK(sum > 0); // the box is lit: never a silent black image
}

TEST_CASE("scene errors name file, line and column and leave no output", "[cli]") {
    test::TempDir dir;
    std::string scene = dir.str("bad.pbrt");
    write_file(scene, "Film \"rgb\"\nWorldBegin\n  Shape \"sphere\"\n  FooBar 1 2 3\n");
    test::CliResult r = test::run_mltedit("render " + scene + " -o " + dir.str("out.exr"));
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains("bad.pbrt:4:3"));
    CHECK_THAT(r.output, Catch::Contains("FooBar"));
    CHECK_FALSE(fs::exists(dir.str("out.exr")));
    CHECK_FALSE(fs::exists(dir.str("out.png")));
}

TEST_CASE("a preview that cannot be written fails the run and leaves neither file", "[cli]") {
    // Issue 13: a disk that filled during the PNG write gave exit 0, "wrote", a truncated PNG,
    // and the EXR kept. MLTEDIT_FAULT_PNG_BYTES stops the PNG write as a full disk would.
    test::TempDir dir;
    fs::create_directories(dir.str("out"));
    for (const std::string& cmd :
         {"render " + kBox + " --resolution 16x16 --spp 2",
          "render " + kBox + " --resolution 16x16 --spp 2 --integrator difference --edit " +
              MLTEDIT_SOURCE_DIR "/scenes/cornell-box/edits/tallbox-gold.pbrt"}) {
        INFO(cmd);
        test::CliResult r = test::run_mltedit(cmd + " -o " + dir.str("out/x.exr"),
                                              "MLTEDIT_FAULT_PNG_BYTES=100");
        CHECK(r.status != 0);
        CHECK_THAT(r.output, Catch::Contains("x.png") && Catch::Contains("no space left"));
        CHECK_THAT(r.output, !Catch::Contains("wrote"));
        CHECK(fs::is_empty(dir.str("out"))); // no EXR, no PNG, no temporary file
    }
    test::CliResult ok = test::run_mltedit("render " + kBox + " --resolution 16x16 --spp 2 -o " +
                                           dir.str("out/x.exr"));
    CHECK(ok.status == 0);
    CHECK(fs::exists(dir.str("out/x.exr")));
    CHECK(fs::exists(dir.str("out/x.png")));
}

TEST_CASE("a signal during the output write leaves no file behind", "[cli]") {
    // Issue 13: SIGINT while the EXR and PNG were being written left "x.exr.tmp-PID" behind.
    // MLTEDIT_FAULT_COMMIT_DELAY_MS holds the run with both temporary files written; the test
    // waits for that, sends the signal, and checks the signal ended the process. The child is
    // spawned with default signal dispositions: a shell's background job would ignore SIGINT.
    for (int sig : {SIGINT, SIGTERM}) {
        INFO("signal " << sig);
        test::TempDir dir;
        fs::create_directories(dir.str("out"));
        const std::string log = dir.str("log"), out = dir.str("out/x.exr");
        pid_t pid = test::spawn_mltedit(
            {"render", kBox, "--resolution", "16x16", "--spp", "2", "-o", out}, log,
            {"MLTEDIT_FAULT_COMMIT_DELAY_MS=60000"});
        REQUIRE(pid > 0);
        auto logged = [&] { return test::read_text(log); };
        for (int i = 0; i < 2400 && logged().find("pausing before commit") == std::string::npos;
             ++i)
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        int temporaries = 0;
        for (const auto& e : fs::directory_iterator(dir.str("out")))
            temporaries += e.path().string().find(".tmp-") != std::string::npos;
        ::kill(pid, sig);
        int status = 0;
        REQUIRE(::waitpid(pid, &status, 0) == pid);
        INFO(logged());
        CHECK(temporaries == 2); // the EXR and the PNG were both written to their temporaries
        CHECK(WIFSIGNALED(status));
        CHECK(WTERMSIG(status) == sig); // a shell reports 128 + sig, as for any interrupted tool
        CHECK_THAT(logged(), Catch::Contains("interrupted; no output written"));
        CHECK(fs::is_empty(dir.str("out")));
    }
}

TEST_CASE("numeric options out of range say the range in a line", "[cli]") {
    // Issue 13: the --spp bound printed DBL_MAX, a 309-digit number.
    test::TempDir dir;
    for (const std::string bad : {"--spp 1e400", "--spp 99999999999999999999", "--spp 0",
                                  "--chains -4 --integrator pssmlt", "--maxdepth 2.5"}) {
        INFO(bad);
        test::CliResult r = test::run_mltedit("render " + kBox + " --resolution 8x8 " + bad +
                                              " -o " + dir.str("x.exr"));
        INFO(r.output);
        CHECK(r.status != 0);
        CHECK_THAT(r.output, Catch::Contains("expected a whole number from"));
        CHECK(r.output.size() < 300);
    }
    test::CliResult r = test::run_mltedit("diff " + kBox + " " + kBox + " --region-threshold nan");
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains("expected a finite number above 0, got 'nan'"));
    // Step 2's relative factor: 0 turns it off, a negative or NaN floor is refused.
    for (const std::string bad : {"nan", "-0.5"}) {
        test::CliResult ri = test::run_mltedit(
            "rerender " + kBox +
            " --edit " MLTEDIT_SOURCE_DIR
            "/scenes/cornell-box/edits/tallbox-gold.pbrt --resolution 8x8 --importance-relative " +
            bad + " -o " + dir.str("x.exr"));
        INFO(ri.output);
        CHECK(ri.status != 0);
        CHECK_THAT(ri.output, Catch::Contains("--importance-relative: expected a finite number of "
                                              "0 or more, got '" +
                                              bad + "'"));
    }
    CHECK(fs::is_empty(dir.path()));
}

TEST_CASE("an image too large fails at once and says what it needs", "[cli]") {
    // Issue 13: --resolution 99999x99999 gave "clCreateBuffer failed: CL_INVALID_BUFFER_SIZE".
    test::TempDir dir;
    test::CliResult r = test::run_mltedit("render " + kBox + " --resolution 99999x99999 -o " +
                                          dir.str("x.exr"));
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains("the image of 99999x99999 has 9999800001 pixels; mltedit "
                                         "renders at most 715827882"));
    // 1024 batch films of 4000x4000 need 366 GiB in one buffer: more than any device allows
    // (the total counts the bootstrap pool, 8 samples a pixel, with their pixel indices and
    // contributions, and the pixel CDF).
    r = test::run_mltedit("render " + kBox + " --integrator pssmlt --resolution 4000x4000 "
                          "--batches 1024 --spp 1 -o " + dir.str("x.exr"));
    INFO(r.output);
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains("16384 Markov chains in 1024 batches on a 4000x4000 image "
                                         "needs 736.4 GiB of device memory (366.2 GiB for the "
                                         "batch films, the largest buffer)"));
    CHECK_THAT(r.output, Catch::Contains("per buffer") && Catch::Contains("in all"));
    CHECK(fs::is_empty(dir.path()));
}

TEST_CASE("variances past the float range are +inf with a warning, never NaN", "[cli]") {
    // Issue 13: an emitter of 1e30 gave NaN variance layers (inf - inf in Welford's update).
    test::TempDir dir;
    std::ifstream in(kBox);
    std::string text((std::istreambuf_iterator<char>(in)), {});
    const std::string light = "\"rgb L\" [ 17 12 4 ]";
    REQUIRE(text.find(light) != std::string::npos);
    text.replace(text.find(light), light.size(), "\"rgb L\" [ 1e30 1e30 1e30 ]");
    write_file(dir.str("bright.pbrt"), text);
    for (const char* integrator : {"path", "pssmlt"}) {
        INFO(integrator);
        test::CliResult r = test::run_mltedit(
            "render " + dir.str("bright.pbrt") + " --resolution 16x16 --spp 4 --chains 64 "
            "--integrator " + integrator + " -o " + dir.str("b.exr"));
        INFO(r.output);
        REQUIRE(r.status == 0);
        CHECK_THAT(r.output, Catch::Contains("of layer 'variance' are beyond the range of 32-bit "
                                             "floats and are stored as inf"));
        Image img = read_exr(dir.str("b.exr"));
        size_t inf = 0;
        for (const ImageLayer& layer : img.layers)
            for (float v : layer.rgb) {
                REQUIRE_FALSE(std::isnan(v));
                inf += std::isinf(v);
            }
        CHECK(inf > 0);
        for (float v : img.find_layer("")->rgb)
            CHECK(std::isfinite(v)); // the image itself is fine: 1e30 fits a float
    }
}

TEST_CASE("a scene without a light source gets a warning", "[cli]") {
    test::TempDir dir;
    std::string scene = dir.str("dark.pbrt");
    write_file(scene, "Film \"rgb\" \"integer xresolution\" [8] \"integer yresolution\" [8]\n"
                      "WorldBegin\n  Shape \"sphere\"\n");
    test::CliResult r = test::run_mltedit("render " + scene + " --spp 1 -o " + dir.str("d.exr"));
    CHECK(r.status == 0);
    CHECK_THAT(r.output, Catch::Contains("dark.pbrt: warning: the scene has no light source"));
    test::CliResult lit =
        test::run_mltedit("render " + kBox + " --resolution 8x8 --spp 1 -o " + dir.str("b.exr"));
    CHECK(lit.status == 0);
    CHECK_THAT(lit.output, !Catch::Contains("no light source"));
}

TEST_CASE("missing mesh file is an error naming the including line", "[cli]") {
    test::TempDir dir;
    std::string scene = dir.str("mesh.pbrt");
    write_file(scene, "WorldBegin\nShape \"plymesh\" \"string filename\" \"nope.ply\"\n");
    test::CliResult r = test::run_mltedit("render " + scene + " -o " + dir.str("out.exr"));
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains("mesh.pbrt:2"));
    CHECK_THAT(r.output, Catch::Contains("nope.ply"));
}

TEST_CASE("bad options are refused before rendering", "[cli]") {
    test::TempDir dir;
    test::CliResult r = test::run_mltedit("render " + kBox + " -o " + dir.str("x.png"));
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains(".exr"));
    r = test::run_mltedit("render " + kBox + " --resolution 12by4 -o " + dir.str("x.exr"));
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains("WIDTHxHEIGHT"));
    r = test::run_mltedit("render " + kBox + " --spp 0");
    CHECK(r.status != 0);
    r = test::run_mltedit("render " + dir.str("missing.pbrt"));
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains("missing.pbrt"));
    // An output folder that does not exist: a clear error and nothing written.
    r = test::run_mltedit("render " + kBox + " --resolution 8x8 --spp 1 -o " +
                          dir.str("no/such/dir/x.exr"));
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains("no/such/dir"));
}

TEST_CASE("device selection errors and the no-OpenCL case are clear", "[cli][device]") {
    test::CliResult r = test::run_mltedit("devices");
    INFO(r.output);
    CHECK(r.status == 0);
    CHECK_THAT(r.output, Catch::Contains("[0]"));
    CHECK_THAT(r.output, Catch::Contains("(default)"));

    r = test::run_mltedit("render " + kBox + " --device no-such-device-xyz --spp 1");
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains("no such OpenCL device"));

    // With the ICD loader pointed at an empty vendor folder there is no platform at all.
    test::TempDir empty;
    r = test::run_mltedit("devices", "OCL_ICD_VENDORS=" + empty.path().string());
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains("no OpenCL device found"));
    CHECK_THAT(r.output, Catch::Contains("pocl-opencl-icd"));
}

TEST_CASE("diff reports zero error for an image against itself and a positive one otherwise",
          "[cli]") {
    test::TempDir dir;
    for (int seed : {1, 2}) {
        test::CliResult r = test::run_mltedit("render " + kBox +
                                              " --resolution 16x16 --spp 2 -q "
                                              "--seed " +
                                              std::to_string(seed) + " -o " +
                                              dir.str("s" + std::to_string(seed) + ".exr"));
        REQUIRE(r.status == 0);
    }
    test::CliResult same = test::run_mltedit("diff " + dir.str("s1.exr") + " " + dir.str("s1.exr"));
    CHECK(same.status == 0);
    CHECK_THAT(same.output, Catch::Contains("RMSE 0 "));
    test::CliResult other =
        test::run_mltedit("diff " + dir.str("s1.exr") + " " + dir.str("s2.exr"));
    CHECK(other.status == 0);
    CHECK_THAT(other.output, !Catch::Contains("RMSE 0 "));
    // The reference has a variance layer: the RMSE without its noise is reported too, and is
    // smaller than the raw RMSE.
    CHECK_THAT(other.output, Catch::Contains("RMSE with the reference's noise removed"));
    CHECK_THAT(other.output, Catch::Contains("reference noise"));
    // Issue 13: a NaN pixel gave "noise-removed RMSE 0" and exit 0. Now it names file and pixel.
    Image nan_image = read_exr(dir.str("s1.exr"));
    nan_image.layers[0].rgb[3 * (16 * 2 + 5) + 1] = std::nanf("");
    write_exr(dir.str("nan.exr"), nan_image);
    for (const std::string& args : {dir.str("nan.exr") + " " + dir.str("s2.exr"),
                                    dir.str("s2.exr") + " " + dir.str("nan.exr")}) {
        test::CliResult nan = test::run_mltedit("diff " + args);
        INFO(nan.output);
        CHECK(nan.status != 0);
        CHECK_THAT(nan.output, Catch::Contains("nan.exr: the image has 1 NaN or infinite value "
                                               "(the first at pixel (5, 2))"));
        CHECK_THAT(nan.output, !Catch::Contains("RMSE"));
    }
}

TEST_CASE("edits: a difference render, and bad edit files are refused clearly", "[cli][edit]") {
    test::TempDir dir;
    test::CliResult r =
        test::run_mltedit("render " + kBox +
                          " --integrator difference --resolution 16x16 --spp 4 --chains 64 "
                          "--bootstrap 2000 --edit " MLTEDIT_SOURCE_DIR
                          "/scenes/cornell-box/edits/tallbox-gold.pbrt -o " +
                          dir.str("d.exr"));
    INFO(r.output);
    REQUIRE(r.status == 0);
    CHECK_THAT(r.output, Catch::Contains("changes TallBox"));
    Image d = read_exr(dir.str("d.exr"));
    bool negative = false;
    for (float v : d.layers[0].rgb)
        negative = negative || v < 0;
    CHECK(negative); // signed values survive into the EXR

    r = test::run_mltedit("render " + kBox + " --integrator difference --spp 1");
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains("--edit"));

    std::string edit = dir.str("bad-edit.pbrt");
    write_file(edit, "# an edit\nMakeNamedMaterial \"TalBox\" \"string type\" \"diffuse\"\n");
    r = test::run_mltedit("render " + kBox + " --edit " + edit + " --spp 1 -o " + dir.str("x.exr"));
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains("bad-edit.pbrt:2:"));
    CHECK_THAT(r.output, Catch::Contains("TalBox"));
    CHECK_THAT(r.output, Catch::Contains("TallBox")); // the names that exist are listed
    CHECK_FALSE(fs::exists(dir.str("x.exr")));
}
