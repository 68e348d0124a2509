// The NL-means covariance filter (kernels/nlmeans.cl via host/rerender/nlmeans.h): the kernel
// matches the host reference on random images of awkward sizes, keeps constants constant and PSD
// matrices PSD, and its weights come from the guide alone (ALGORITHM.md §5, "NL-means").
#include "host/rerender/nlmeans.h"
#include "tests/support/render_harness.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

using namespace mltedit;

namespace {

struct Guide {
    std::vector<float> u, v;
};

// A smooth image plus Gaussian noise of a known per-pixel, per-channel variance (some pixels
// noise-free), so that the weights span (0, 1] rather than being all 0 or all 1.
Guide noisy_guide(int w, int h, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> g;
    std::uniform_real_distribution<double> var(0.0005, 0.01), u01(0, 1);
    Guide gd;
    gd.u.resize(3 * (size_t)w * h);
    gd.v.resize(gd.u.size());
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) {
                size_t i = 3 * ((size_t)y * w + x) + c;
                double v = u01(rng) < 0.05 ? 0.0 : var(rng);
                double base = 0.5 + 0.3 * std::sin(x / 5.0 + c) * std::cos(y / 7.0);
                gd.u[i] = (float)(base + std::sqrt(v) * g(rng));
                gd.v[i] = (float)v;
            }
    return gd;
}

std::vector<float> random_entries(size_t n, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> g;
    std::vector<float> e(n);
    for (float& x : e)
        x = (float)g(rng);
    return e;
}

// Random symmetric PSD 3x3 matrices, 6 entries per pixel (Σ11 Σ12 Σ13 Σ22 Σ23 Σ33): A Aᵀ with A of
// rank 1 to 3 and scales over 4 decades, so many are singular.
std::vector<float> random_psd(size_t pixels, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> g;
    std::uniform_real_distribution<double> u(-2, 2);
    std::vector<float> e(6 * pixels);
    for (size_t p = 0; p < pixels; ++p) {
        int rank = 1 + (int)(p % 3);
        double a[3][3] = {}, s[3][3] = {};
        double scale = std::pow(10.0, u(rng));
        for (int i = 0; i < 3; ++i)
            for (int k = 0; k < rank; ++k)
                a[i][k] = scale * g(rng);
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                for (int k = 0; k < rank; ++k)
                    s[i][j] += a[i][k] * a[j][k];
        const double packed[6] = {s[0][0], s[0][1], s[0][2], s[1][1], s[1][2], s[2][2]};
        for (int k = 0; k < 6; ++k)
            e[6 * p + k] = (float)packed[k];
    }
    return e;
}

std::vector<float> filter(const Guide& g, const std::vector<float>& e, int n, int w, int h,
                          const NlmOptions& o = {}) {
    return nlmeans_filter(test::test_device(), test::test_program(), g.u, g.v, e, n, w, h, o);
}

} // namespace

TEST_CASE("the NL-means kernel matches the host reference", "[nlmeans]") {
    // Tolerance: |kernel − reference| <= 1e-5 max|in| + 1e-5 |reference|. The kernel works in
    // float, the reference in double. d² sums at most 3 (2P+1)² terms, each bounded below by
    // −1/k² and each with a relative rounding error ~1e-7, so a weight w = exp(−d²) carries a
    // relative error of about 1e-6 where it is not negligible; the weighted mean of the entries
    // then errs by ~1e-6 of the largest |entry| in the window (entries of both signs can cancel),
    // plus float rounding of the result itself. Both bounds leave a wide margin (on PoCL the
    // worst error is ~1% of the tolerance).
    struct Case {
        int w, h, n;
        NlmOptions o;
    };
    const std::vector<Case> cases = {{1, 1, 6, {}},
                                     {1, 17, 6, {}},
                                     {17, 1, 3, {}},
                                     {13, 7, 6, {}},
                                     {64, 1, 1, {}},
                                     {65, 3, 8, {}},
                                     {31, 29, 6, {}},
                                     {100, 70, 6, {}},
                                     {20, 20, 6, {0, 0, 0.45f}},
                                     {23, 11, 3, {5, 2, 1.0f}},
                                     {9, 40, 6, {2, 0, 0.2f}},
                                     {19, 12, 6, {2, MLT_NLM_MAX_PATCH_RADIUS, 0.45f}}};
    uint64_t seed = 1;
    for (const Case& c : cases) {
        INFO(c.w << "x" << c.h << ", " << c.n << " entries, window radius " << c.o.window_radius
                 << ", patch radius " << c.o.patch_radius << ", k " << c.o.k);
        Guide g = noisy_guide(c.w, c.h, seed++);
        std::vector<float> e = random_entries((size_t)c.w * c.h * c.n, seed++);
        std::vector<float> got = filter(g, e, c.n, c.w, c.h, c.o);
        std::vector<float> ref = nlmeans_filter_reference(g.u, g.v, e, c.n, c.w, c.h, c.o);
        REQUIRE(got.size() == ref.size());
        float max_in = 0;
        for (float x : e)
            max_in = std::fmax(max_in, std::fabs(x));
        double worst = 0;
        for (size_t i = 0; i < got.size(); ++i) {
            double tol = 1e-5 * max_in + 1e-5 * std::fabs(ref[i]);
            worst = std::fmax(worst, std::fabs(got[i] - ref[i]) / tol);
        }
        INFO("worst error / tolerance " << worst);
        CHECK(worst <= 1.0);
    }
}

TEST_CASE("a NaN in the guide only isolates the pixels whose patches see it", "[nlmeans]") {
    const int w = 12, h = 9;
    Guide g = noisy_guide(w, h, 99);
    g.u[3 * (4 * w + 5) + 1] = std::numeric_limits<float>::quiet_NaN();
    std::vector<float> e = random_entries((size_t)w * h * 6, 100);
    std::vector<float> got = filter(g, e, 6, w, h);
    std::vector<float> ref = nlmeans_filter_reference(g.u, g.v, e, 6, w, h);
    for (size_t i = 0; i < got.size(); ++i) {
        REQUIRE(std::isfinite(got[i]));
        CHECK(got[i] == Approx(ref[i]).margin(1e-4));
    }
    // The NaN pixel itself keeps its own entries (w(p,p) = 1, every other d² is NaN).
    for (int k = 0; k < 6; ++k)
        CHECK(got[6 * (4 * w + 5) + k] == e[6 * (4 * w + 5) + k]);
}

TEST_CASE("constant entries stay constant", "[nlmeans]") {
    const int w = 37, h = 19;
    Guide g = noisy_guide(w, h, 7);
    const float values[6] = {1.5f, -0.25f, 0.0f, 3.0f, 1e-3f, 42.0f};
    std::vector<float> e(6 * (size_t)w * h);
    for (size_t i = 0; i < e.size(); ++i)
        e[i] = values[i % 6];
    std::vector<float> got = filter(g, e, 6, w, h);
    for (size_t i = 0; i < got.size(); ++i)
        REQUIRE(got[i] == Approx(values[i % 6]).epsilon(2e-6).margin(1e-9));
}

TEST_CASE("filtered PSD matrices stay PSD", "[nlmeans]") {
    const int w = 33, h = 21;
    Guide g = noisy_guide(w, h, 8);
    std::vector<float> e = random_psd((size_t)w * h, 9);
    std::vector<float> got = filter(g, e, 6, w, h);
    for (int p = 0; p < w * h; ++p) {
        double s11 = got[6 * p], s12 = got[6 * p + 1], s13 = got[6 * p + 2];
        double s22 = got[6 * p + 3], s23 = got[6 * p + 4], s33 = got[6 * p + 5];
        // Leading minors, each against a relative tolerance of float rounding of its terms.
        double m2 = s11 * s22 - s12 * s12;
        double m3 = s11 * (s22 * s33 - s23 * s23) - s12 * (s12 * s33 - s23 * s13) +
                    s13 * (s12 * s23 - s22 * s13);
        INFO("pixel " << p << ": minors " << s11 << " " << m2 << " " << m3);
        CHECK(s11 >= 0.0);
        CHECK(m2 >= -1e-5 * s11 * s22);
        CHECK(m3 >= -1e-5 * s11 * s22 * s33);
    }
}

TEST_CASE("the weights depend on the guide only", "[nlmeans]") {
    const int w = 29, h = 13;
    Guide g = noisy_guide(w, h, 10);
    std::vector<float> e = random_entries(6 * (size_t)w * h, 11);
    std::vector<float> base = filter(g, e, 6, w, h);

    // Scaling the entries by a power of two scales the result exactly.
    std::vector<float> scaled = e;
    for (float& x : scaled)
        x *= 8.0f;
    std::vector<float> got = filter(g, scaled, 6, w, h);
    for (size_t i = 0; i < got.size(); ++i)
        REQUIRE(got[i] == 8.0f * base[i]);

    // Each entry filtered on its own gets the same weights as all six together.
    for (int k = 0; k < 6; ++k) {
        std::vector<float> one((size_t)w * h);
        for (size_t p = 0; p < one.size(); ++p)
            one[p] = e[6 * p + k];
        std::vector<float> r = filter(g, one, 1, w, h);
        for (size_t p = 0; p < one.size(); ++p)
            REQUIRE(r[p] == Approx(base[6 * p + k]).epsilon(1e-6).margin(1e-6));
    }

    // A noise-free guide with distinct pixels gives w(p,q) = 0 for q != p: the identity.
    Guide sharp = noisy_guide(w, h, 12);
    std::fill(sharp.v.begin(), sharp.v.end(), 0.0f);
    std::vector<float> id = filter(sharp, e, 6, w, h);
    for (size_t i = 0; i < id.size(); ++i)
        REQUIRE(id[i] == e[i]);

    // A constant guide with variance gives d² < 0, w = 1: the mean over the clipped window.
    Guide flat{std::vector<float>(3 * (size_t)w * h, 0.5f),
               std::vector<float>(3 * (size_t)w * h, 0.1f)};
    std::vector<float> box = filter(flat, e, 6, w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int k = 0; k < 6; ++k) {
                double sum = 0;
                int count = 0;
                for (int qy = std::max(y - 3, 0); qy <= std::min(y + 3, h - 1); ++qy)
                    for (int qx = std::max(x - 3, 0); qx <= std::min(x + 3, w - 1); ++qx, ++count)
                        sum += e[6 * ((size_t)qy * w + qx) + k];
                REQUIRE(box[6 * ((size_t)y * w + x) + k] == Approx(sum / count).margin(1e-5));
            }
}

TEST_CASE("an outlier lends its neighbours a bounded share and keeps its own entries",
          "[nlmeans]") {
    // A constant guide with variance: every weight is 1, so each pixel's result is the mean of
    // its 7x7 window of what the neighbours lend (nlmeans.h, kNlmOutlierRatio) and its own.
    const int w = 21, h = 17;
    Guide flat{std::vector<float>(3 * (size_t)w * h, 0.5f),
               std::vector<float>(3 * (size_t)w * h, 0.1f)};
    std::vector<float> e((size_t)w * h, 1.0f);
    const int ox = 10, oy = 8, mx = 4, my = 4; // an outlier, and a pixel at 10x (not one)
    e[(size_t)oy * w + ox] = 1e6f;
    e[(size_t)my * w + mx] = 10.0f;
    std::vector<float> lent = nlm_lent_entries(e, 1, w, h);
    CHECK(lent[(size_t)oy * w + ox] == kNlmOutlierRatio); // 16 x its neighbourhood's median 1
    CHECK(lent[(size_t)my * w + mx] == 10.0f);            // below the ratio: lent in full
    std::vector<float> got = filter(flat, e, 1, w, h);
    auto window_mean = [&](int x, int y) {
        double sum = 0;
        int count = 0;
        for (int qy = std::max(y - 3, 0); qy <= std::min(y + 3, h - 1); ++qy)
            for (int qx = std::max(x - 3, 0); qx <= std::min(x + 3, w - 1); ++qx, ++count) {
                const size_t q = (size_t)qy * w + qx;
                sum += (qx == x && qy == y) ? e[q] : lent[q];
            }
        return sum / count;
    };
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            REQUIRE(got[(size_t)y * w + x] == Approx(window_mean(x, y)).epsilon(1e-5));
    // The neighbour beside the outlier: (48 + 16) / 49, not (48 + 10^6) / 49.
    CHECK(got[(size_t)oy * w + ox + 1] == Approx(64.0 / 49.0).epsilon(1e-5));
    // The outlier itself keeps its variance for the blend to see.
    CHECK(got[(size_t)oy * w + ox] > 1e6f / 49.0f);
    // An infinite entry is lent as it is, not as 0 x inf = NaN.
    std::vector<float> with_inf = e;
    with_inf[(size_t)oy * w + ox] = std::numeric_limits<float>::infinity();
    CHECK(std::isinf(nlm_lent_entries(with_inf, 1, w, h)[(size_t)oy * w + ox]));
}

TEST_CASE("nlmeans rejects sizes it cannot filter", "[nlmeans]") {
    Guide g = noisy_guide(4, 4, 1);
    std::vector<float> e(16 * 9);
    CHECK_THROWS_AS(filter(g, e, 9, 4, 4), std::invalid_argument);
    CHECK_THROWS_AS(filter(g, std::vector<float>(10), 6, 4, 4), std::invalid_argument);
    CHECK_THROWS_AS(nlmeans_filter_reference(g.u, g.v, e, 6, 4, 4), std::invalid_argument);
    CHECK_THROWS_AS(filter(g, std::vector<float>(16), 1, 4, 4, {-1, 1, 0.45f}),
                    std::invalid_argument);
    // The kernel's column sums hold at most MLT_NLM_MAX_PATCH_RADIUS on each side of a run.
    CHECK_THROWS_AS(
        filter(g, std::vector<float>(16), 1, 4, 4, {1, MLT_NLM_MAX_PATCH_RADIUS + 1, 0.45f}),
        std::invalid_argument);
}
