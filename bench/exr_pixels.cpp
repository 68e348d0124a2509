// bench_exr_pixels FILE.exr: writes the pixel data of every layer to stdout, in layer order
// (read_exr's channel-name order): per layer its name, a newline, then the floats as raw bytes.
// bench/pixel_hashes.py hashes this stream, so two renders compare pixel for pixel while their
// metadata (timings) may differ.
#include "meshio/image_io.h"

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s FILE.exr\n", argv[0]);
        return 2;
    }
    try {
        mltedit::Image img = mltedit::read_exr(argv[1]);
        std::fprintf(stdout, "%dx%d\n", img.width, img.height);
        for (const mltedit::ImageLayer& l : img.layers) {
            std::fprintf(stdout, "%s\n", l.name.c_str());
            std::fwrite(l.rgb.data(), sizeof(float), l.rgb.size(), stdout);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
    return 0;
}
