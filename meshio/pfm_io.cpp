#include "meshio/pfm_io.h"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

namespace mltedit {

namespace {

// The header's tokens, each followed by whitespace; `at` is left on the byte after the one
// whitespace character that ends the last token (PFM allows exactly one before the pixels).
class HeaderReader {
  public:
    HeaderReader(const std::string& path, const std::string& bytes) : path_(path), bytes_(bytes) {}

    std::string token(const char* what) {
        while (at_ < bytes_.size() && std::isspace((unsigned char)bytes_[at_]))
            ++at_;
        const size_t start = at_;
        while (at_ < bytes_.size() && !std::isspace((unsigned char)bytes_[at_]) && at_ - start < 64)
            ++at_;
        if (start == at_ || at_ >= bytes_.size() ||
            !std::isspace((unsigned char)bytes_[at_]))
            throw ImageError(fmt::format("cannot read '{}': expected {} in the PFM header", path_,
                                         what));
        std::string t = bytes_.substr(start, at_ - start);
        ++at_; // the one whitespace character after it
        return t;
    }
    size_t offset() const { return at_; }

  private:
    const std::string& path_;
    const std::string& bytes_;
    size_t at_ = 0;
};

long long parse_size(const std::string& path, const std::string& text, const char* what) {
    char* end = nullptr;
    const long long v = std::strtoll(text.c_str(), &end, 10);
    if (*end != '\0' || v <= 0 || v > 1000000)
        throw ImageError(fmt::format("cannot read '{}': the PFM {} is '{}' (expected a whole "
                                     "number from 1 to 1000000)",
                                     path, what, text));
    return v;
}

} // namespace

Image read_pfm(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw ImageError(fmt::format("cannot read '{}': {}", path, std::strerror(errno)));
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    HeaderReader header(path, bytes);
    const std::string magic = header.token("the magic number PF or Pf");
    if (magic != "PF" && magic != "Pf")
        throw ImageError(fmt::format("cannot read '{}': not a PFM file (it starts with '{}', "
                                     "expected PF or Pf)",
                                     path, magic.substr(0, 16)));
    const int channels = magic == "PF" ? 3 : 1;
    const long long width = parse_size(path, header.token("the width"), "width");
    const long long height = parse_size(path, header.token("the height"), "height");
    const std::string scale_text = header.token("the scale");
    char* end = nullptr;
    const double scale = std::strtod(scale_text.c_str(), &end);
    if (*end != '\0' || !std::isfinite(scale) || scale == 0)
        throw ImageError(fmt::format("cannot read '{}': the PFM scale is '{}' (expected a "
                                     "non-zero number; its sign gives the byte order)",
                                     path, scale_text));
    const size_t count = size_t(width) * size_t(height) * channels;
    const size_t available = bytes.size() - header.offset();
    if (available < count * 4)
        throw ImageError(fmt::format("cannot read '{}': the PFM is truncated ({}x{}x{} floats "
                                     "need {} bytes, the file has {})",
                                     path, width, height, channels, count * 4, available));
    const bool little = scale < 0;
    const float factor = std::fabs(scale) == 1.0 ? 1.0f : (float)std::fabs(scale);
    const unsigned char* data = (const unsigned char*)bytes.data() + header.offset();
    Image image;
    image.width = (int)width;
    image.height = (int)height;
    image.layers.push_back({"", std::vector<float>(3 * size_t(width) * size_t(height))});
    std::vector<float>& rgb = image.layers[0].rgb;
    for (long long y = 0; y < height; ++y) {
        // The file's row y (from the bottom) is the image's row height - 1 - y (from the top).
        const size_t row = size_t(height - 1 - y) * size_t(width);
        for (long long x = 0; x < width; ++x)
            for (int c = 0; c < 3; ++c) {
                const size_t i = (size_t(y) * size_t(width) + size_t(x)) * channels +
                                 (channels == 3 ? c : 0);
                const unsigned char* b = data + 4 * i;
                const uint32_t bits =
                    little ? uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 |
                                 uint32_t(b[3]) << 24
                           : uint32_t(b[3]) | uint32_t(b[2]) << 8 | uint32_t(b[1]) << 16 |
                                 uint32_t(b[0]) << 24;
                float v;
                std::memcpy(&v, &bits, 4);
                rgb[(row + size_t(x)) * 3 + c] = v * factor;
            }
    }
    return image;
}

} // namespace mltedit
