// Analytic scenes whose radiance is known in closed form, rendered by the path tracer kernel on the
// default OpenCL device: furnaces (a diffuse sphere under uniform illumination, from an infinite
// light and from an emitting enclosure) and a diffuse plane under a point light. Every pixel is
// z-tested against the expected value with its own variance-of-the-mean estimate, with a Šidák
// correction over the pixels tested.
#include "kernels/shared/geometry/camera.h"
#include "meshio/image_io.h"
#include "tests/support/render_harness.h"
#include "tests/support/run_cli.h"
#include "tests/support/stats.h"

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

using namespace mltedit;
using mltedit::test::TempDir;

namespace {

// Per-pixel z-test of img against expected(x, y); pixels with zero variance must match to 1e-5
// (every sample of such a pixel has the same value). Then the same test on each channel's sum
// over all tested pixels, which detects a small bias that no single pixel's noise would reveal
// (per channel: a pixel's channels come from the same paths, so their errors are correlated and
// the variance of a sum over channels is not the sum of their variances). Returns the number of
// failures.
template <class F>
int z_test_pixels(const RenderedImage& img, F expected, double alpha, int* tested_out = nullptr) {
    int tested = 0, failures = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x)
            if (!std::isnan(expected(x, y, 0))) ++tested;
    // Šidák over every test made: three channels per pixel and the three channel sums.
    double z_crit =
        stats::normal_quantile(1.0 - stats::sidak_alpha(alpha, 3 * tested + 3) / 2.0);
    double sum_err[3] = {0, 0, 0}, sum_var[3] = {0, 0, 0};
    for (int y = 0; y < img.height; ++y) {
        for (int x = 0; x < img.width; ++x) {
            for (int c = 0; c < 3; ++c) {
                double e = expected(x, y, c);
                if (std::isnan(e)) continue;
                size_t i = ((size_t)y * img.width + x) * 3 + c;
                double m = img.mean[i], v = img.variance[i];
                sum_err[c] += m - e;
                sum_var[c] += v;
                bool ok = v > 0 ? std::fabs(m - e) / std::sqrt(v) < z_crit
                                : std::fabs(m - e) <= 1e-5 * std::max(1.0, std::fabs(e));
                if (!ok) {
                    if (failures < 5)
                        UNSCOPED_INFO(fmt::format("pixel ({}, {}) channel {}: {} vs expected {} "
                                                  "(sd {})",
                                                  x, y, c, m, e, std::sqrt(v)));
                    ++failures;
                }
            }
        }
    }
    for (int c = 0; c < 3; ++c) {
        if (sum_var[c] > 0 && std::fabs(sum_err[c]) / std::sqrt(sum_var[c]) >= z_crit) {
            UNSCOPED_INFO(fmt::format("channel {} summed over pixels: error {} with sd {}", c,
                                      sum_err[c], std::sqrt(sum_var[c])));
            ++failures;
        }
    }
    if (tested_out) *tested_out = tested;
    return failures;
}

const char* kFurnaceCamera = R"(
Film "rgb" "integer xresolution" [ 24 ] "integer yresolution" [ 24 ]
LookAt 0 0 -5  0 0 0  0 1 0
Camera "perspective" "float fov" [ 30 ]
Integrator "path" "integer maxdepth" [ 5 ]
WorldBegin
)";

// Does pixel (x, y) see only the unit sphere at the origin (or only the background)?
// Classified by sub-pixel rays through the very camera code the kernel uses.
int pixel_coverage(const SceneInfo& info, int x, int y) {
    int hits = 0, n = 8;
    for (int j = 0; j <= n; ++j) {
        for (int i = 0; i <= n; ++i) {
            Ray r = camera_ray(&info, make_float2(x + (float)i / n, y + (float)j / n));
            // |o + t d|^2 = 1 has a real root iff the distance of the line to 0 is < 1.
            float3 oc = r.o;
            float b = dot(oc, r.d), c = dot(oc, oc) - 1.0f;
            hits += b * b - c > 0.0f;
        }
    }
    return hits == 0 ? 0 : (hits == (n + 1) * (n + 1) ? 2 : 1); // 0 miss, 1 partial, 2 full
}

SceneInfo furnace_info() {
    SceneDesc d =
        load_scene_from_string(std::string(kFurnaceCamera) + "Shape \"sphere\"\n", "cam", ".");
    SceneInfo info{};
    setup_camera(d.camera, d.width, d.height, info);
    return info;
}

// The mean over pixel (x, y)'s footprint on the plane y = 0 of radiance(px, pz), by a 32 x 32
// midpoint rule through the kernel's own camera code; NaN when a ray of the pixel sees the sky.
template <class Radiance>
double plane_footprint_mean(const SceneInfo& info, int x, int y, Radiance radiance) {
    const int n = 32;
    double sum = 0;
    for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
            Ray r = camera_ray(&info, make_float2(x + (i + 0.5f) / n, y + (j + 0.5f) / n));
            if (r.d.y >= 0) return std::nan(""); // sees the sky: not tested
            double t = -r.o.y / r.d.y;
            sum += radiance(r.o.x + t * r.d.x, r.o.z + t * r.d.z);
        }
    }
    return sum / (n * n);
}

} // namespace

TEST_CASE("white furnace: an albedo-1 diffuse sphere under a uniform infinite light vanishes",
          "[render][furnace]") {
    std::string scene = std::string(kFurnaceCamera) + R"(
LightSource "infinite" "rgb L" [ 0.8 0.8 0.8 ]
Material "diffuse" "rgb reflectance" [ 1 1 1 ]
Shape "sphere" "float radius" [ 1 ]
)";
    RenderedImage img = test::render_text(scene, 64, 1);
    REQUIRE(img.nonfinite_samples == 0);
    int failures = z_test_pixels(
        img, [](int, int, int) { return 0.8; }, 0.01);
    CHECK(failures == 0);
    // And the image mean, whose standard error is far smaller than any pixel's.
    double sum = 0, var = 0;
    for (size_t i = 0; i < img.mean.size(); ++i)
        sum += img.mean[i], var += img.variance[i];
    double n = (double)img.mean.size();
    CHECK(std::fabs(sum / n - 0.8) < 4 * std::sqrt(var) / n + 1e-6);
}

TEST_CASE("furnace: an albedo-0.5 sphere under a uniform infinite light reflects half of it",
          "[render][furnace]") {
    std::string scene = std::string(kFurnaceCamera) + R"(
LightSource "infinite" "rgb L" [ 1 2 3 ]
Material "diffuse" "rgb reflectance" [ 0.5 0.25 0.75 ]
Shape "sphere" "float radius" [ 1 ]
)";
    RenderedImage img = test::render_text(scene, 64, 2);
    SceneInfo info = furnace_info();
    const double L[3] = {1, 2, 3}, rho[3] = {0.5, 0.25, 0.75};
    int tested = 0;
    int failures = z_test_pixels(
        img,
        [&](int x, int y, int c) {
            int cov = pixel_coverage(info, x, y);
            return cov == 2 ? rho[c] * L[c] : cov == 0 ? L[c] : std::nan("");
        },
        0.01, &tested);
    CHECK(tested > 100);
    CHECK(failures == 0);
}

TEST_CASE("furnace: a diffuse sphere inside an emitting spherical enclosure (area light, MIS)",
          "[render][furnace]") {
    // The enclosure's normals point inwards (ReverseOrientation), it emits L = 1 towards the
    // centre and reflects nothing; the inner sphere sees L everywhere, so it shows rho * L.
    std::string scene = std::string(kFurnaceCamera) + R"(
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [ 1 1 1 ]
  Material "diffuse" "rgb reflectance" [ 0 0 0 ]
  ReverseOrientation
  Shape "sphere" "float radius" [ 20 ]
AttributeEnd
Material "diffuse" "rgb reflectance" [ 0.6 0.6 0.6 ]
Shape "sphere" "float radius" [ 1 ]
)";
    RenderedImage img = test::render_text(scene, 256, 3);
    REQUIRE(img.nonfinite_samples == 0);
    SceneInfo info = furnace_info();
    int tested = 0;
    int failures = z_test_pixels(
        img,
        [&](int x, int y, int) {
            int cov = pixel_coverage(info, x, y);
            return cov == 2 ? 0.6 : cov == 0 ? 1.0 : std::nan("");
        },
        0.01, &tested);
    CHECK(tested > 100);
    CHECK(failures == 0);
}

TEST_CASE("Russian roulette: a reflecting, emitting enclosure at maxdepth 30, with and without",
          "[render][furnace][rr]") {
    // Inside a closed sphere that emits L_e = 1 and reflects a = 0.5 diffusely, the radiance after
    // at most N scattering events is sum_{k=0}^{N} a^k = 2 - a^N everywhere: a deep path whose
    // throughput halves at every bounce, which is where roulette pays. Both renders must match
    // the closed form; roulette must cast far fewer rays for it.
    std::string scene = std::string(kFurnaceCamera) + R"(
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [ 1 1 1 ]
  Material "diffuse" "rgb reflectance" [ 0.5 0.5 0.5 ]
  ReverseOrientation
  Shape "sphere" "float radius" [ 20 ]
AttributeEnd
)";
    SceneOverrides ov;
    ov.max_depth = 30;
    const double expected = 2.0 - std::pow(0.5, 30);
    RenderedImage with = test::render_text(scene, 64, 4, ov, true);
    RenderedImage without = test::render_text(scene, 64, 4, ov, false);
    // The image mean, not each pixel: with roulette a pixel's 64 samples are a skewed sum (a
    // few long paths), whose estimated variance is too small exactly when the long paths are
    // missing, so per-pixel z-tests would reject a correct renderer. The image mean of 36 864
    // independent samples is close to normal. Without roulette every sample is 2 - a^N up to float
    // rounding (about 1e-5 over 31 terms), which the tolerance allows.
    for (const RenderedImage* img : {&with, &without}) {
        INFO((img == &with ? "with roulette" : "without roulette"));
        REQUIRE(img->nonfinite_samples == 0);
        // Red only: the scene is grey, so the three channels are one variable, not three.
        double sum = 0, var = 0;
        for (size_t i = 0; i < img->mean.size(); i += 3)
            sum += img->mean[i], var += img->variance[i];
        const double n = (double)img->mean.size() / 3, err = sum / n - expected;
        const double sd = std::sqrt(var) / n;
        INFO("image mean " << sum / n << ", expected " << expected << ", sd " << sd);
        CHECK(std::fabs(err) < 3.3 * sd + 2e-5 * expected); // 3.3 sd: alpha 0.001
    }
    const double rays_with = (double)with.rays / with.paths;
    const double rays_without = (double)without.rays / without.paths;
    INFO("rays per path: " << rays_with << " with roulette, " << rays_without << " without");
    CHECK(rays_without > 55); // 31 closest-hit rays and 30 shadow rays per path
    CHECK(rays_with < 0.25 * rays_without);
}

TEST_CASE("Russian roulette does not end paths inside glass for its radiance scaling",
          "[render][furnace][rr]") {
    // A smooth glass sphere in a black enclosure that emits L_e = 1: every path leaves the glass
    // and sees 1 (a sphere's internal reflections stay below the critical angle, and chosen with
    // their Fresnel probability they weigh 1), so every sample is 1 and the image has no variance.
    // Inside the glass the throughput is 1 / eta^2 = 0.44 (bsdf_dielectric.h's radiance scaling),
    // so roulette on the bare throughput would end 56 % of the internally reflected paths and
    // weight the rest 2.25: variance at the sphere's rim. With the eta scale (pbrt-v4's
    // etaScale, bsdf_eta_scale) roulette sees 1 and lets every path go on.
    std::string scene = std::string(kFurnaceCamera) + R"(
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [ 1 1 1 ]
  Material "diffuse" "rgb reflectance" [ 0 0 0 ]
  ReverseOrientation
  Shape "sphere" "float radius" [ 20 ]
AttributeEnd
Material "dielectric" "float eta" [ 1.5 ]
Shape "sphere" "float radius" [ 1 ]
)";
    SceneOverrides ov;
    ov.max_depth = 30;
    RenderedImage img = test::render_text(scene, 64, 5, ov, true);
    REQUIRE(img.nonfinite_samples == 0);
    double worst_err = 0, worst_var = 0;
    for (size_t i = 0; i < img.mean.size(); i += 3) {
        worst_err = std::max(worst_err, std::fabs(img.mean[i] - 1.0));
        worst_var = std::max(worst_var, (double)img.variance[i]);
    }
    INFO("largest |mean - 1| " << worst_err << ", largest variance of a pixel's mean "
                               << worst_var);
    CHECK(worst_err < 1e-4);
    CHECK(worst_var < 1e-8);
}

TEST_CASE("a diffuse plane under a point light matches the closed form", "[render][analytic]") {
    // Plane y = 0 with albedo rho, point light of intensity I at height h: the radiance leaving
    // p towards the camera is L(p) = rho / pi * I * cos(theta) / d^2 = rho I h / (pi d^3).
    const double rho = 0.7, I = 5, h = 1.5;
    std::string scene = fmt::format(R"(
Film "rgb" "integer xresolution" [ 20 ] "integer yresolution" [ 16 ]
LookAt 0.3 3 -0.2  0 0 0  0 0 1
Camera "perspective" "float fov" [ 50 ]
Integrator "path" "integer maxdepth" [ 1 ]
WorldBegin
LightSource "point" "rgb I" [ {0} {0} {0} ] "point3 from" [ 0 {1} 0 ]
Material "diffuse" "rgb reflectance" [ {2} {2} {2} ]
Shape "trianglemesh" "point3 P" [ -50 0 -50  50 0 -50  50 0 50  -50 0 50 ]
      "integer indices" [ 0 1 2  0 2 3 ]
)",
                                    I, h, rho);
    SceneDesc desc = load_scene_from_string(scene, "plane", ".");
    RenderedImage img = test::render_desc(desc, 256, 4);
    SceneInfo info{};
    setup_camera(desc.camera, desc.width, desc.height, info);
    // The expected pixel value averages L over the pixel's footprint: a 32 x 32 midpoint rule
    // through the kernel's own camera code.
    auto expected = [&](int x, int y, int) {
        return plane_footprint_mean(info, x, y, [&](double px, double pz) {
            double d2 = px * px + h * h + pz * pz;
            return rho * I * h / (M_PI * d2 * std::sqrt(d2));
        });
    };
    int tested = 0;
    int failures = z_test_pixels(img, expected, 0.01, &tested);
    CHECK(tested == img.width * img.height);
    CHECK(failures == 0);
}

TEST_CASE("a diffuse plane under a spot light matches pbrt-v4's smoothstep falloff",
          "[render][analytic][spot]") {
    // The spot at height h points straight down; at a plane point at angle theta from the axis
    // (cos theta = h / d) the radiance is rho / pi * I * smoothstep(cos theta, cos 30, cos 20)
    // * cos(theta) / d^2 = rho I h s / (pi d^3).
    const double rho = 0.6, I = 4, h = 1.2;
    std::string scene = fmt::format(R"(
Film "rgb" "integer xresolution" [ 24 ] "integer yresolution" [ 24 ]
LookAt 0.2 3 -0.1  0 0 0  0 0 1
Camera "perspective" "float fov" [ 60 ]
Integrator "path" "integer maxdepth" [ 1 ]
WorldBegin
LightSource "spot" "rgb I" [ {0} {0} {0} ] "point3 from" [ 0 {1} 0 ] "point3 to" [ 0 0 0 ]
    "float coneangle" 30 "float conedelta" 10
Material "diffuse" "rgb reflectance" [ {2} {2} {2} ]
Shape "trianglemesh" "point3 P" [ -50 0 -50  50 0 -50  50 0 50  -50 0 50 ]
      "integer indices" [ 0 1 2  0 2 3 ]
)",
                                    I, h, rho);
    SceneDesc desc = load_scene_from_string(scene, "spot", ".");
    RenderedImage img = test::render_desc(desc, 128, 5);
    REQUIRE(img.nonfinite_samples == 0);
    SceneInfo info{};
    setup_camera(desc.camera, desc.width, desc.height, info);
    const double cos_outer = std::cos(30 * M_PI / 180), cos_inner = std::cos(20 * M_PI / 180);
    auto smooth = [&](double c) {
        double t = std::clamp((c - cos_outer) / (cos_inner - cos_outer), 0.0, 1.0);
        return t * t * (3 - 2 * t);
    };
    int lit = 0;
    auto expected = [&](int x, int y, int) {
        double mean = plane_footprint_mean(info, x, y, [&](double px, double pz) {
            double d2 = px * px + h * h + pz * pz, d = std::sqrt(d2);
            return rho * I * h * smooth(h / d) / (M_PI * d2 * d);
        });
        if (mean > 0) ++lit;
        return mean;
    };
    int tested = 0;
    int failures = z_test_pixels(img, expected, 0.01, &tested);
    CHECK(tested == img.width * img.height);
    CHECK(lit > 50);                         // the cone is in view...
    CHECK(lit < 3 * img.width * img.height); // ...and so is the dark outside (3 channels)
    CHECK(failures == 0);
}

namespace {

// Writes a constant w x h EXR environment map of value v.
std::string constant_map(const TempDir& dir, const std::string& name, int w, int h, float v) {
    Image map;
    map.width = w, map.height = h;
    map.layers.push_back(ImageLayer{"", std::vector<float>(size_t(3) * w * h, v)});
    write_exr(dir.str(name), map);
    return dir.str(name);
}

} // namespace

TEST_CASE("furnace under constant environment maps (equal-area EXR, lat-long EXR)",
          "[render][furnace][envmap]") {
    TempDir dir;
    constant_map(dir, "square.exr", 16, 16, 0.8f);
    constant_map(dir, "latlong.exr", 32, 16, 0.8f);
    for (const char* file : {"square.exr", "latlong.exr"}) {
        INFO(file);
        // An albedo-1 sphere under L = 0.8 everywhere vanishes: every pixel is 0.8.
        std::string scene = std::string(kFurnaceCamera) +
                            fmt::format("AttributeBegin\nRotate 40 1 0.5 0\n"
                                        "LightSource \"infinite\" \"string filename\" \"{}\"\n"
                                        "AttributeEnd\n"
                                        "Material \"diffuse\" \"rgb reflectance\" [ 1 1 1 ]\n"
                                        "Shape \"sphere\" \"float radius\" [ 1 ]\n",
                                        dir.str(file));
        RenderedImage img = test::render_text(scene, 64, 6);
        REQUIRE(img.nonfinite_samples == 0);
        CHECK(z_test_pixels(
                  img, [](int, int, int) { return 0.8; }, 0.01) == 0);
    }
}

TEST_CASE("a diffuse sphere under a lat-long sky (upper hemisphere lit) matches the closed form",
          "[render][analytic][envmap]") {
    // A 16 x 8 lat-long map whose rows 0-3 (theta < pi / 2) hold L and rows 4-7 zero; Rotate -90
    // about x puts the map's +z at world +y. A convex sphere of albedo rho sees no other surface,
    // so at normal n it shows rho L (1 + n_y) / 2 (irradiance of a uniform hemisphere on a tilted
    // plane), and the background shows L above the horizon, 0 below. This exercises the map's
    // importance sampling and the MIS of escaped rays against it.
    TempDir dir;
    const float L = 1.5f;
    const double rho = 0.7;
    Image map;
    map.width = 16, map.height = 8;
    map.layers.push_back(ImageLayer{"", std::vector<float>(16 * 8 * 3, 0.0f)});
    for (size_t i = 0; i < 16 * 4 * 3; ++i)
        map.layers[0].rgb[i] = L;
    write_exr(dir.str("sky.exr"), map);
    std::string scene = std::string(kFurnaceCamera) +
                        fmt::format("AttributeBegin\nRotate -90 1 0 0\n"
                                    "LightSource \"infinite\" \"string filename\" \"{}\"\n"
                                    "AttributeEnd\n"
                                    "Material \"diffuse\" \"rgb reflectance\" [ {} {} {} ]\n"
                                    "Shape \"sphere\" \"float radius\" [ 1 ]\n",
                                    dir.str("sky.exr"), rho, rho, rho);
    SceneDesc desc = load_scene_from_string(scene, "sky", ".");
    RenderedImage img = test::render_desc(desc, 256, 7);
    REQUIRE(img.nonfinite_samples == 0);
    SceneInfo info = furnace_info();
    // The pixel average by a 16 x 16 midpoint rule through the kernel's camera; pixels whose
    // footprint mixes sphere and background, or sky and ground, are not tested (the integrand
    // jumps there).
    auto expected = [&](int x, int y, int) {
        const int n = 16;
        double sum = 0;
        int hits = 0, sky = 0;
        for (int j = 0; j < n; ++j) {
            for (int i = 0; i < n; ++i) {
                Ray r = camera_ray(&info, make_float2(x + (i + 0.5f) / n, y + (j + 0.5f) / n));
                double b = dot(r.o, r.d), c = dot(r.o, r.o) - 1.0;
                double disc = b * b - c;
                if (disc > 0) {
                    double t = -b - std::sqrt(disc);
                    double ny = r.o.y + t * r.d.y; // the unit sphere's normal is the point
                    sum += rho * L * (1 + ny) / 2;
                    ++hits;
                } else {
                    sky += r.d.y > 0;
                }
            }
        }
        int all = n * n;
        if (hits == all) return sum / all;
        if (hits == 0 && (sky == 0 || sky == all)) return sky ? double(L) : 0.0;
        return std::nan("");
    };
    int tested = 0;
    int failures = z_test_pixels(img, expected, 0.01, &tested);
    CHECK(tested > 300);
    CHECK(failures == 0);
}
