// envmap.cpp (host): the environment map buffer (host/upload/envmap_distribution.h).
#include "host/upload/envmap_distribution.h"

#include "kernels/shared/light/envmap_sampling.h"
#include "kernels/shared/core/vecmath.h"

#include <cmath>

namespace mltedit {

namespace {

// The sampling weight of pixel (x, y): its luminance, times sin(theta) for lat-long maps, where
// a pixel's solid angle is proportional to it.
std::vector<double> pixel_weights(const EnvironmentMap& map) {
    const int w = map.width, h = map.height;
    std::vector<double> f(size_t(w) * h);
    for (int y = 0; y < h; ++y) {
        double row_scale =
            map.mapping == EnvironmentMap::LatLong ? std::sin(M_PI * (y + 0.5) / h) : 1.0;
        for (int x = 0; x < w; ++x) {
            const float* c = &map.rgb[(size_t(y) * w + x) * 3];
            f[size_t(y) * w + x] = luminance(make_float3(c[0], c[1], c[2])) * row_scale;
        }
    }
    return f;
}

// CDF of n weights into out[0 .. n]; uniform when they sum to zero (never sampled then).
void append_cdf(const double* f, int n, std::vector<float>& out) {
    double total = 0;
    for (int i = 0; i < n; ++i)
        total += f[i];
    out.push_back(0.0f);
    double acc = 0;
    for (int i = 0; i < n; ++i) {
        acc += f[i];
        double c = total > 0 ? acc / total : double(i + 1) / n;
        out.push_back(i + 1 == n ? 1.0f : float(c));
    }
}

} // namespace

std::vector<float> build_envmap_buffer(const EnvironmentMap& map, const Transform& light_to_world) {
    const int w = map.width, h = map.height;
    std::vector<float> buf(MLT_ENVMAP_HEADER, 0.0f);
    // World to light is the transpose of the rotation.
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            buf[r * 3 + c] = light_to_world.m[c][r];
    buf[9] = float(w);
    buf[10] = float(h);
    buf[11] = float(map.mapping == EnvironmentMap::EqualArea ? MLT_ENVMAP_EQUAL_AREA
                                                             : MLT_ENVMAP_LATLONG);
    buf.insert(buf.end(), map.rgb.begin(), map.rgb.end());

    std::vector<double> f = pixel_weights(map);
    std::vector<double> rows(h, 0.0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            rows[y] += f[size_t(y) * w + x];
    append_cdf(rows.data(), h, buf);
    for (int y = 0; y < h; ++y)
        append_cdf(&f[size_t(y) * w], w, buf);
    return buf;
}

double envmap_mean_luminance(const EnvironmentMap& map) {
    // Equal-area pixels all subtend 4 pi / (w h); lat-long ones 2 pi^2 sin(theta) / (w h).
    std::vector<double> f = pixel_weights(map);
    double sum = 0;
    for (double v : f)
        sum += v;
    double per_pixel = map.mapping == EnvironmentMap::EqualArea ? 4 * M_PI : 2 * M_PI * M_PI;
    return sum * per_pixel / (double(map.width) * map.height) / (4 * M_PI);
}

} // namespace mltedit
