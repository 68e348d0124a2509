// `mltedit diff A.exr B.exr`: compares two images' main R,G,B layers like pbrt's `imgtool diff`:
// MSE, RMSE, relMSE = mean((a - b)^2 / (b^2 + eps)) with eps = 0.01 (B is the reference), and
// per-channel means of both, and, when B has a variance layer, the RMSE with B's own noise removed
// (ALGORITHM.md §6). `--layer NAME` tests A's layer NAME instead of its main image, so that the
// estimates a re-render stores (cv, reuse, rerender) can be compared with a reference one by one.
// `--region D.exr` adds the same figures inside the edited region that a long difference render D
// marks (host/render/image_stats.h, edited_region; threshold `--region-threshold`).
// Exit status 0; 1 if the images cannot be compared.
#include "host/cli/commands.h"
#include "host/cli/common_options.h"
#include "host/render/image_stats.h"
#include "meshio/image_io.h"

#include <fmt/format.h>

#include <algorithm>

namespace mltedit::cli {

namespace {

struct DiffCli {
    std::string a, b, layer, region;
    double threshold = 0.05;
};

// A's layer `name` as its main image, or throws listing the layers it has.
void select_layer(Image& image, const std::string& name, const std::string& path) {
    const ImageLayer* l = image.find_layer(name);
    if (!l) {
        std::string names;
        for (const ImageLayer& x : image.layers)
            if (!x.name.empty()) names += (names.empty() ? "" : ", ") + x.name;
        throw ImageError(fmt::format("{}: no layer '{}' (layers: {})", path, name,
                                     names.empty() ? "none" : names));
    }
    ImageLayer main{"", l->rgb};
    image.layers = {main};
}

void print_diff(const DiffCli& c, const ImageDiff& d) {
    fmt::print("{}: mean ({:.6g}, {:.6g}, {:.6g})\n", c.a, d.mean_a[0], d.mean_a[1], d.mean_a[2]);
    fmt::print("{}: mean ({:.6g}, {:.6g}, {:.6g})\n", c.b, d.mean_b[0], d.mean_b[1], d.mean_b[2]);
    fmt::print("MSE {:.6g}  RMSE {:.6g}  relMSE {:.6g}\n", d.mse, d.rmse, d.rel_mse);
    if (d.rmse_denoised >= 0)
        fmt::print("RMSE with the reference's noise removed {:.6g}\nreference noise {:.6g}\n",
                   d.rmse_denoised, d.b_noise);
}

// The same figures inside the edited region that --region's difference image marks.
void print_region(const DiffCli& c, const Image& ia, const Image& ib) {
    Image id = read_image_file(c.region);
    std::vector<uint8_t> mask = edited_region(id, ib, c.threshold, c.region, c.b);
    ImageDiff r = diff_images(ia, ib, c.a, c.b, &mask);
    fmt::print("region pixels {} of {}\n", r.pixels, mask.size());
    int x0 = ib.width, y0 = ib.height, x1 = -1, y1 = -1;
    for (size_t i = 0; i < mask.size(); ++i) {
        if (!mask[i]) continue;
        int x = (int)(i % ib.width), y = (int)(i / ib.width);
        x0 = std::min(x0, x), y0 = std::min(y0, y);
        x1 = std::max(x1, x), y1 = std::max(y1, y);
    }
    if (r.pixels > 0) fmt::print("region box {} {} {} {}\n", x0, y0, x1, y1);
    if (r.pixels > 0) {
        fmt::print("region MSE {:.6g}  RMSE {:.6g}  relMSE {:.6g}\n", r.mse, r.rmse, r.rel_mse);
        if (r.rmse_denoised >= 0)
            fmt::print("region RMSE with the reference's noise removed {:.6g}\n", r.rmse_denoised);
    }
}

int run_diff(const DiffCli& c) {
    Image ia = read_image_file(c.a), ib = read_image_file(c.b);
    if (!c.layer.empty()) select_layer(ia, c.layer, c.a);
    print_diff(c, diff_images(ia, ib, c.a, c.b));
    if (!c.region.empty()) print_region(c, ia, ib);
    return 0;
}

} // namespace

Command add_diff_command(CLI::App& app) {
    auto c = std::make_shared<DiffCli>();
    CLI::App* sub = app.add_subcommand("diff", "Compare two images, EXR or PFM (B is the reference)");
    sub->add_option("A", c->a, "Image to test")->required()->check(CLI::ExistingFile);
    sub->add_option("B", c->b, "Reference image")->required()->check(CLI::ExistingFile);
    sub->add_option("--layer", c->layer,
                    "Compare this layer of A (e.g. cv, reuse, rerender) instead of its main image");
    sub->add_option("--region", c->region,
                    "Difference image D (mltedit render --integrator difference): also compare "
                    "inside the edited region it marks")
        ->check(CLI::ExistingFile);
    sub->add_option("--region-threshold", c->threshold,
                    "Edited region: Y(|D|) above this fraction of the reference's luminance (0.05)")
        ->check(finite_number(false));
    return [c] { return run_diff(*c); };
}

} // namespace mltedit::cli
