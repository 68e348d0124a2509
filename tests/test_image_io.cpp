// test_image_io.cpp: EXR layers and metadata round trip, PNG output, and atomic writes.
#include "meshio/image_io.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>

#include <catch2/catch.hpp>
#include <stb_image.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

using namespace mltedit;
namespace fs = std::filesystem;

namespace {

// A fresh folder under the system temporary directory, removed afterwards.
struct TempDir {
    fs::path path;
    TempDir() {
        std::random_device rd;
        path = fs::temp_directory_path() / ("mltedit_test_image_io_" + std::to_string(rd()));
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    std::string file(const std::string& name) const { return (path / name).string(); }
    size_t entries() const {
        return static_cast<size_t>(std::distance(fs::directory_iterator(path), {}));
    }
};

std::vector<float> random_rgb(int w, int h, uint32_t seed, float lo, float hi) {
    std::mt19937 gen(seed);
    std::uniform_real_distribution<float> dist(lo, hi);
    std::vector<float> rgb(3 * size_t(w) * h);
    for (float& v : rgb)
        v = dist(gen);
    return rgb;
}

struct Png {
    int w = 0, h = 0, channels = 0;
    std::vector<uint8_t> pixels;
};

Png decode_png(const std::string& path) {
    Png png;
    uint8_t* data = stbi_load(path.c_str(), &png.w, &png.h, &png.channels, 3);
    REQUIRE(data != nullptr);
    png.pixels.assign(data, data + 3 * size_t(png.w) * png.h);
    stbi_image_free(data);
    return png;
}

} // namespace

TEST_CASE("image_io: EXR round trip keeps every layer and the metadata", "[image_io]") {
    TempDir dir;
    Image image;
    image.width = 37; // odd sizes catch stride mistakes
    image.height = 23;
    image.layers.push_back({"", random_rgb(37, 23, 1, -5.0f, 100.0f)});
    image.layers.push_back({"variance", random_rgb(37, 23, 2, 0.0f, 1e-3f)});
    image.layers.push_back({"weights.cv", random_rgb(37, 23, 3, -1.0f, 2.0f)});
    image.layers[0].rgb[5] = 1e30f; // float32, not half: no overflow, no rounding
    image.metadata["mltedit:method"] = "ours";
    image.metadata["mltedit:spp"] = "128,128";
    image.metadata["empty"] = "";
    const std::string path = dir.file("round.exr");
    write_exr(path, image);

    Image back = read_exr(path);
    CHECK(back.width == image.width);
    CHECK(back.height == image.height);
    REQUIRE(back.layers.size() == image.layers.size());
    for (const ImageLayer& layer : image.layers) {
        INFO("layer '" << layer.name << "'");
        const ImageLayer* read = back.find_layer(layer.name);
        REQUIRE(read != nullptr);
        CHECK(read->rgb == layer.rgb); // bit-exact
    }
    for (const auto& [key, value] : image.metadata) {
        REQUIRE(back.metadata.count(key) == 1);
        CHECK(back.metadata.at(key) == value);
    }
    CHECK(dir.entries() == 1); // no temporary file left next to it
}

TEST_CASE("image_io: half-float EXRs round to 11 bits and are half the size", "[image_io]") {
    TempDir dir;
    Image image;
    image.width = 64;
    image.height = 48;
    image.layers.push_back({"", random_rgb(64, 48, 4, 0.0f, 4.0f)});
    image.layers.push_back({"variance", random_rgb(64, 48, 5, 1e-4f, 1e-3f)});
    write_exr(dir.file("full.exr"), image);
    image.half = true;
    write_exr(dir.file("half.exr"), image);
    Image back = read_exr(dir.file("half.exr"));
    REQUIRE(back.layers.size() == 2);
    for (const ImageLayer& layer : image.layers) {
        const ImageLayer* read = back.find_layer(layer.name);
        REQUIRE(read != nullptr);
        double worst = 0;
        int changed = 0;
        for (size_t i = 0; i < layer.rgb.size(); ++i) {
            worst = std::max(worst, (double)std::fabs(read->rgb[i] - layer.rgb[i]) / layer.rgb[i]);
            changed += read->rgb[i] != layer.rgb[i];
        }
        // Round to nearest with a 10-bit stored mantissa: relative error at most 2^-11.
        CHECK(worst <= std::ldexp(1.0, -11));
        CHECK(changed > 0); // it really is stored as half
    }
    const auto full = std::filesystem::file_size(dir.file("full.exr"));
    const auto half = std::filesystem::file_size(dir.file("half.exr"));
    CHECK(half < 0.6 * full);
}

TEST_CASE("image_io: EXR errors name the file", "[image_io]") {
    TempDir dir;
    const std::string missing = dir.file("missing.exr");
    try {
        read_exr(missing);
        FAIL("read_exr accepted a missing file");
    } catch (const ImageError& e) {
        CHECK_THAT(e.what(), Catch::Contains(missing));
    }
    const std::string garbage = dir.file("garbage.exr");
    std::ofstream(garbage) << "not an exr file";
    CHECK_THROWS_WITH(read_exr(garbage), Catch::Contains(garbage));
}

TEST_CASE("image_io: sRGB transfer function", "[image_io]") {
    // Reference values of IEC 61966-2-1.
    CHECK(srgb_encode(0.0f) == 0.0f);
    CHECK(srgb_encode(1.0f) == 1.0f);
    CHECK(srgb_encode(0.0031308f) == Approx(0.04045f).epsilon(1e-3));
    CHECK(srgb_encode(0.5f) == Approx(0.735357f).epsilon(1e-5));
    CHECK(srgb_encode(0.18f) == Approx(0.461356f).epsilon(1e-5));
    CHECK(srgb_encode(0.001f) == Approx(0.01292f).epsilon(1e-5));
    // Clamping, and NaN as black.
    CHECK(srgb_encode(-1.0f) == 0.0f);
    CHECK(srgb_encode(7.0f) == 1.0f);
    CHECK(srgb_encode(NAN) == 0.0f);
    CHECK(srgb_encode_8bit(0.2158605f) == 128); // sRGB 128/255 decodes to 0.2158605
    CHECK(srgb_encode_8bit(1.0f) == 255);
    // Monotone over the whole range.
    float prev = 0.0f;
    for (int i = 1; i <= 1000; ++i) {
        float v = srgb_encode(i / 1000.0f);
        CHECK(v > prev);
        prev = v;
    }
}

TEST_CASE("image_io: PNGs are written and decode to the expected pixels", "[image_io]") {
    TempDir dir;
    const int w = 5, h = 3;
    std::vector<float> rgb(3 * w * h, 0.0f);
    rgb[0] = 1.0f;                   // pixel (0,0) red
    rgb[3 * (w + 1) + 1] = 0.5f;     // pixel (1,1) green at half
    rgb[3 * (2 * w + 4) + 2] = 9.0f; // pixel (4,2) blue, clamped
    const std::string path = dir.file("srgb.png");
    write_png_srgb(path, rgb, w, h);
    Png png = decode_png(path);
    REQUIRE(png.w == w);
    REQUIRE(png.h == h);
    CHECK(png.pixels[0] == 255);
    CHECK(png.pixels[1] == 0);
    CHECK(png.pixels[3 * (w + 1) + 1] == srgb_encode_8bit(0.5f));
    CHECK(png.pixels[3 * (2 * w + 4) + 2] == 255);
    CHECK(png.pixels[3 * 2] == 0);

    // Diverging: negative luminance blue, zero white, positive red, saturating at the scale.
    std::vector<float> diff = {-2.0f, -2.0f, -2.0f, 0, 0, 0, 0.25f, 0.25f, 0.25f, 10, 10, 10};
    const std::string dpath = dir.file("diff.png");
    write_png_diverging(dpath, diff, 4, 1, 1.0f);
    Png d = decode_png(dpath);
    REQUIRE(d.w == 4);
    auto px = [&](int x, int c) { return int(d.pixels[3 * x + c]); };
    CHECK(px(0, 0) == 59); // saturated: the map's blue end, (59, 76, 192)
    CHECK(px(0, 1) == 76);
    CHECK(px(0, 2) == 192);
    CHECK((px(1, 0) == 255 && px(1, 1) == 255 && px(1, 2) == 255));
    CHECK(px(3, 0) == 180); // saturated: the map's red end, (180, 4, 38)
    CHECK(px(3, 1) == 4);
    CHECK(px(3, 2) == 38);
    CHECK(px(2, 0) == 236); // a quarter of the way from white to that red
    CHECK(px(2, 1) == 192);
    CHECK(px(2, 2) == 201);
    CHECK(dir.entries() == 2);
}

TEST_CASE("image_io: failed writes leave nothing behind", "[image_io]") {
    TempDir dir;
    Image image;
    image.width = 4;
    image.height = 4;
    image.layers.push_back({"", std::vector<float>(48, 1.0f)});
    std::vector<float> rgb(48, 0.5f);

    SECTION("missing folder: the error names the path") {
        const std::string path = dir.file("no/such/folder/out.exr");
        CHECK_THROWS_WITH(write_exr(path, image), Catch::Contains(path));
        const std::string png = dir.file("no/such/folder/out.png");
        CHECK_THROWS_WITH(write_png_srgb(png, rgb, 4, 4), Catch::Contains(png));
    }
    SECTION("encoder failure: an attribute name OpenEXR reserves for another type") {
        image.metadata["compression"] = "zip";
        const std::string path = dir.file("bad.exr");
        CHECK_THROWS_AS(write_exr(path, image), ImageError);
        CHECK(!fs::exists(path));
    }
    SECTION("size mismatch") {
        image.layers[0].rgb.pop_back();
        CHECK_THROWS_AS(write_exr(dir.file("short.exr"), image), ImageError);
        CHECK_THROWS_AS(write_png_srgb(dir.file("short.png"), rgb, 5, 4), ImageError);
    }
    SECTION("rename onto a folder fails after the file was written") {
        const std::string path = dir.file("occupied");
        fs::create_directories(fs::path(path) / "child");
        CHECK_THROWS_WITH(write_png_srgb(path, rgb, 4, 4), Catch::Contains(path));
        CHECK_THROWS_WITH(write_exr(path, image), Catch::Contains(path));
        CHECK(fs::is_directory(path));
    }
    CHECK(dir.entries() <= 1); // at most the "occupied" folder: no temporaries
    for (const auto& entry : fs::directory_iterator(dir.path))
        CHECK(entry.path().filename().string().find(".tmp-") == std::string::npos);
}

TEST_CASE("image_io: a write replaces an existing file", "[image_io]") {
    TempDir dir;
    const std::string path = dir.file("twice.exr");
    Image image;
    image.width = 2;
    image.height = 1;
    image.layers.push_back({"", {1, 2, 3, 4, 5, 6}});
    write_exr(path, image);
    image.layers[0].rgb[0] = 42;
    write_exr(path, image);
    CHECK(read_exr(path).layers.at(0).rgb[0] == 42);
}

namespace {

// A PFM file: header text, then the floats of `values` (rows bottom-up) in the byte order the
// scale's sign gives, cut to `keep` bytes of pixels when it is smaller.
void write_pfm(const std::string& path, const std::string& header, const std::vector<float>& values,
               bool little, size_t keep = ~size_t(0)) {
    std::string bytes = header;
    for (float v : values) {
        uint32_t b;
        std::memcpy(&b, &v, 4);
        for (int i = 0; i < 4; ++i)
            bytes += char(little ? (b >> (8 * i)) & 0xff : (b >> (8 * (3 - i))) & 0xff);
    }
    if (keep < bytes.size() - header.size()) bytes.resize(header.size() + keep);
    std::ofstream(path, std::ios::binary) << bytes;
}

} // namespace

TEST_CASE("image_io: PFM images in both byte orders, grey and RGB, bottom row first",
          "[image_io][pfm]") {
    TempDir dir;
    // 2x2 RGB, little-endian: file rows bottom-up, so the image's top row is the file's second.
    const std::vector<float> bottom_up = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
    write_pfm(dir.file("le.pfm"), "PF\n2 2\n-1.0\n", bottom_up, true);
    Image le = read_image_file(dir.file("le.pfm"));
    REQUIRE(le.width == 2);
    REQUIRE(le.height == 2);
    CHECK(le.layers[0].rgb == std::vector<float>{7, 8, 9, 10, 11, 12, 1, 2, 3, 4, 5, 6});
    // Big-endian, with pbrt-v4's |scale| applied.
    write_pfm(dir.file("be.pfm"), "PF\n2 2\n2\n", bottom_up, false);
    CHECK(read_image_file(dir.file("be.pfm")).layers[0].rgb ==
          std::vector<float>{14, 16, 18, 20, 22, 24, 2, 4, 6, 8, 10, 12});
    // Grey: one value per pixel, replicated.
    write_pfm(dir.file("grey.pfm"), "Pf 1 2 -1 ", {0.25f, 0.75f}, true);
    CHECK(read_image_file(dir.file("grey.pfm")).layers[0].rgb ==
          std::vector<float>{0.75f, 0.75f, 0.75f, 0.25f, 0.25f, 0.25f});
    // Bad input names the file and what was expected.
    write_pfm(dir.file("cut.pfm"), "PF\n2 2\n-1\n", bottom_up, true, 40);
    CHECK_THROWS_WITH(read_image_file(dir.file("cut.pfm")),
                      Catch::Contains("cut.pfm") &&
                          Catch::Contains("truncated (2x2x3 floats need 48 bytes, the file has 40)"));
    write_pfm(dir.file("magic.pfm"), "P6\n2 2\n255\n", {}, true);
    CHECK_THROWS_WITH(read_image_file(dir.file("magic.pfm")),
                      Catch::Contains("not a PFM file (it starts with 'P6'"));
    write_pfm(dir.file("size.pfm"), "PF\n-2 2\n-1\n", bottom_up, true);
    CHECK_THROWS_WITH(read_image_file(dir.file("size.pfm")),
                      Catch::Contains("the PFM width is '-2'"));
    write_pfm(dir.file("scale.pfm"), "PF\n2 2\nnan\n", bottom_up, true);
    CHECK_THROWS_WITH(read_image_file(dir.file("scale.pfm")),
                      Catch::Contains("the PFM scale is 'nan'"));
    write_pfm(dir.file("short.pfm"), "PF\n2", {}, true);
    CHECK_THROWS_WITH(read_image_file(dir.file("short.pfm")),
                      Catch::Contains("expected the width in the PFM header"));
}

TEST_CASE("image_io: a Y-only EXR reads as a grey layer; partial RGB says what it lacks",
          "[image_io]") {
    TempDir dir;
    auto write_channels = [&](const std::string& path, const std::vector<std::string>& names) {
        const int w = 3, h = 2;
        Imf::Header header(w, h);
        std::vector<std::vector<float>> data(names.size());
        Imf::FrameBuffer frame;
        for (size_t c = 0; c < names.size(); ++c) {
            data[c].resize(w * h);
            for (int i = 0; i < w * h; ++i)
                data[c][i] = 0.5f * float(i) + float(c);
            header.channels().insert(names[c], Imf::Channel(Imf::FLOAT));
            frame.insert(names[c], Imf::Slice(Imf::FLOAT, (char*)data[c].data(), sizeof(float),
                                              sizeof(float) * w));
        }
        Imf::OutputFile out(path.c_str(), header);
        out.setFrameBuffer(frame);
        out.writePixels(h);
    };
    write_channels(dir.file("y.exr"), {"Y"});
    Image y = read_exr(dir.file("y.exr"));
    REQUIRE(y.layers.size() == 1);
    CHECK(y.layers[0].name.empty());
    for (int i = 0; i < 6; ++i)
        for (int c = 0; c < 3; ++c)
            CHECK(y.layers[0].rgb[3 * i + c] == 0.5f * float(i));
    write_channels(dir.file("r.exr"), {"R"});
    CHECK_THROWS_WITH(read_exr(dir.file("r.exr")),
                      Catch::Contains("r.exr") &&
                          Catch::Contains("has 1 of R, G, B but lacks channel G (expected R, G "
                                          "and B, or a single Y channel)"));
}
