// image_io.cpp: OpenEXR reading and writing (PNG output lives in png_io.cpp).
#include "meshio/image_io.h"

#include "meshio/atomic_file.h"
#include "meshio/pfm_io.h"

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfThreading.h>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <filesystem>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

namespace mltedit {

namespace {

const char* const kRgb[3] = {"R", "G", "B"};

std::string channel_name(const std::string& layer, int c) {
    return layer.empty() ? kRgb[c] : layer + "." + kRgb[c];
}

void validate(const std::string& path, const Image& image) {
    if (image.width <= 0 || image.height <= 0)
        throw ImageError("cannot write '" + path + "': image has no pixels");
    if (image.layers.empty()) throw ImageError("cannot write '" + path + "': image has no layers");
    const size_t size = 3 * size_t(image.width) * size_t(image.height);
    std::set<std::string> names;
    for (const ImageLayer& layer : image.layers) {
        if (!names.insert(layer.name).second)
            throw ImageError("cannot write '" + path + "': duplicate layer '" + layer.name + "'");
        if (layer.rgb.size() != size)
            throw ImageError("cannot write '" + path + "': layer '" + layer.name + "' has " +
                             std::to_string(layer.rgb.size()) + " values, expected " +
                             std::to_string(size));
    }
}

} // namespace

// OpenEXR compresses and decompresses line blocks on its global thread pool, which starts empty.
// Writing a rerender's 27 ZIP channels is otherwise one core's work (bench/README.md,
// "bench_exr_write"). The blocks are compressed independently and written in order, so the
// file's bytes do not depend on the thread count.
namespace {
std::mutex exr_threads_mutex;
int exr_thread_count = 0; // 0: not set yet
} // namespace

void set_exr_threads(int threads) {
    std::lock_guard<std::mutex> lock(exr_threads_mutex);
    exr_thread_count = std::max(1, threads);
    Imf::setGlobalThreadCount(exr_thread_count);
}

int exr_threads() {
    std::lock_guard<std::mutex> lock(exr_threads_mutex);
    if (exr_thread_count == 0) {
        exr_thread_count = std::max(1, (int)std::thread::hardware_concurrency());
        Imf::setGlobalThreadCount(exr_thread_count);
    }
    return exr_thread_count;
}

const ImageLayer* Image::find_layer(const std::string& name) const {
    for (const ImageLayer& layer : layers)
        if (layer.name == name) return &layer;
    return nullptr;
}

void write_exr(const std::string& path, const Image& image, OutputSet* set) {
    validate(path, image);
    std::optional<AtomicFile> own;
    AtomicFile& file = set ? set->add(path) : own.emplace(path);
    try {
        Imf::Header header(image.width, image.height);
        header.compression() = Imf::ZIP_COMPRESSION;
        for (const auto& [key, value] : image.metadata)
            header.insert(key, Imf::StringAttribute(value));
        Imf::FrameBuffer frame;
        // OpenEXR converts pixel types when reading but not when writing: half channels need
        // half buffers, kept alive until writePixels.
        std::vector<std::vector<Imath::half>> halves;
        halves.reserve(image.layers.size());
        for (const ImageLayer& layer : image.layers) {
            const void* base = layer.rgb.data();
            Imf::PixelType type = Imf::FLOAT;
            size_t size = sizeof(float);
            if (image.half) {
                halves.emplace_back(layer.rgb.begin(), layer.rgb.end());
                base = halves.back().data();
                type = Imf::HALF;
                size = sizeof(Imath::half);
            }
            const size_t x_stride = 3 * size, y_stride = x_stride * size_t(image.width);
            for (int c = 0; c < 3; ++c) {
                const std::string name = channel_name(layer.name, c);
                header.channels().insert(name, Imf::Channel(type));
                frame.insert(name, Imf::Slice::Make(type, static_cast<const char*>(base) + c * size,
                                                    header.dataWindow(), x_stride, y_stride));
            }
        }
        Imf::OutputFile out(file.temp_path().c_str(), header, exr_threads());
        out.setFrameBuffer(frame);
        out.writePixels(image.height);
    } catch (const std::exception& e) {
        throw ImageError("cannot write '" + path + "': " + e.what());
    }
    if (!set) file.commit();
}

Image read_exr(const std::string& path) {
    try {
        Imf::InputFile in(path.c_str(), exr_threads());
        const Imf::Header& header = in.header();
        const Imath::Box2i window = header.dataWindow();
        Image image;
        image.width = window.max.x - window.min.x + 1;
        image.height = window.max.y - window.min.y + 1;

        // Layer name -> which of R, G, B and Y it has.
        std::map<std::string, std::array<bool, 4>> groups;
        for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
            const std::string name = it.name();
            const size_t dot = name.rfind('.');
            const std::string layer = dot == std::string::npos ? "" : name.substr(0, dot);
            const std::string suffix = dot == std::string::npos ? name : name.substr(dot + 1);
            for (int c = 0; c < 4; ++c) {
                if (suffix != (c < 3 ? kRgb[c] : "Y")) continue;
                if (it.channel().xSampling != 1 || it.channel().ySampling != 1)
                    throw ImageError("channel '" + name + "' is subsampled");
                groups[layer][c] = true;
            }
        }
        Imf::FrameBuffer frame;
        const size_t x_stride = 3 * sizeof(float);
        const size_t y_stride = x_stride * size_t(image.width);
        image.layers.reserve(groups.size());
        std::vector<size_t> grey; // layers read from Y alone, replicated into G and B below
        for (const auto& [layer, present] : groups) {
            const bool any_rgb = present[0] || present[1] || present[2];
            if (any_rgb) {
                for (int c = 0; c < 3; ++c)
                    if (!present[c])
                        throw ImageError(fmt::format(
                            "layer '{}' has {} of R, G, B but lacks channel {} (expected R, G "
                            "and B, or a single Y channel)",
                            layer, present[0] + present[1] + present[2], channel_name(layer, c)));
            }
            image.layers.push_back(
                ImageLayer{layer, std::vector<float>(3 * size_t(image.width) * image.height)});
            float* data = image.layers.back().rgb.data();
            if (!any_rgb) { // luminance only (pbrt-v4 and OpenEXR's "Y" images): read into R
                grey.push_back(image.layers.size() - 1);
                frame.insert(layer.empty() ? "Y" : layer + ".Y",
                             Imf::Slice::Make(Imf::FLOAT, data, window, x_stride, y_stride));
                continue;
            }
            for (int c = 0; c < 3; ++c)
                frame.insert(channel_name(layer, c),
                             Imf::Slice::Make(Imf::FLOAT, data + c, window, x_stride, y_stride));
        }
        in.setFrameBuffer(frame);
        in.readPixels(window.min.y, window.max.y);
        for (size_t l : grey) {
            std::vector<float>& rgb = image.layers[l].rgb;
            for (size_t i = 0; i < rgb.size(); i += 3)
                rgb[i + 1] = rgb[i + 2] = rgb[i];
        }

        for (auto it = header.begin(); it != header.end(); ++it)
            if (auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
                image.metadata[it.name()] = s->value();
        return image;
    } catch (const std::exception& e) {
        throw ImageError("cannot read '" + path + "': " + e.what());
    }
}

std::string lower_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext)
        c = (char)std::tolower((unsigned char)c);
    return ext;
}

Image read_image_file(const std::string& path) {
    return lower_extension(path) == ".pfm" ? read_pfm(path) : read_exr(path);
}

} // namespace mltedit
