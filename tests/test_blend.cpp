// The blend of host/rerender/blend.h (ALGORITHM.md §5): BLUE weights on hand-worked and random Σ,
// every fallback path, the consistency test that leaves out a step-2 estimate contradicting CV,
// Σ assembled from batch and per-sample moments, and a Monte Carlo check that the blend of
// unbiased correlated estimates is unbiased with the predicted variance wᵀΣw.
#include "host/rerender/blend.h"
#include "host/render/estimators.h"
#include "tests/support/stats.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

using namespace mltedit;

namespace {

struct Sigma {
    double s[3][3] = {};
};

Sigma make_sigma(std::initializer_list<std::initializer_list<double>> rows) {
    Sigma m;
    int i = 0;
    for (auto& row : rows) {
        int j = 0;
        for (double v : row)
            m.s[i][j++] = v;
        ++i;
    }
    return m;
}

double quad(const Sigma& m, const std::array<double, 3>& w, int n) {
    double v = 0;
    for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b)
            v += w[a] * m.s[a][b] * w[b];
    return v;
}

double weight_sum(const BlendWeights& b) {
    return b.w[0] + b.w[1] + b.w[2];
}

} // namespace

TEST_CASE("uncorrelated equal variances give equal weights", "[blend]") {
    Sigma m = make_sigma({{2, 0, 0}, {0, 2, 0}, {0, 0, 2}});
    BlendWeights b = blue_weights(m.s, 3);
    CHECK(b.path == BlendPath::Blue);
    for (int a = 0; a < 3; ++a)
        CHECK(b.w[a] == Approx(1.0 / 3.0).epsilon(1e-12));
    BlendWeights b2 = blue_weights(m.s, 2);
    CHECK(b2.w[0] == Approx(0.5));
    CHECK(b2.w[1] == Approx(0.5));
    CHECK(b2.w[2] == 0.0);
}

TEST_CASE("BLUE weights of a hand-worked Σ", "[blend]") {
    // Σ = [[2,1,0],[1,2,0],[0,0,1]]. The upper 2x2 block inverts to (1/3)[[2,-1],[-1,2]], so
    // Σ⁻¹e = (1/3, 1/3, 1), eᵀΣ⁻¹e = 5/3 and w = (1/5, 1/5, 3/5), with variance 1/(eᵀΣ⁻¹e) =
    // 3/5. The regulariser 1e-6 tr(Σ) = 5e-6 moves the weights by ~1e-6.
    Sigma m = make_sigma({{2, 1, 0}, {1, 2, 0}, {0, 0, 1}});
    BlendWeights b = blue_weights(m.s, 3);
    CHECK(b.path == BlendPath::Blue);
    CHECK(b.w[0] == Approx(0.2).margin(1e-5));
    CHECK(b.w[1] == Approx(0.2).margin(1e-5));
    CHECK(b.w[2] == Approx(0.6).margin(1e-5));
    CHECK(quad(m, b.w, 3) == Approx(0.6).margin(1e-5));

    // 2x2: w_1 = (Σ22 − Σ12) / (Σ11 + Σ22 − 2Σ12) = (3 − 1) / (1 + 3 − 2) = 1, w_2 = 0.
    Sigma m2 = make_sigma({{1, 1}, {1, 3}});
    BlendWeights b2 = blue_weights(m2.s, 2);
    CHECK(b2.w[0] == Approx(1.0).margin(1e-5));
    CHECK(b2.w[1] == Approx(0.0).margin(1e-5));
}

TEST_CASE("a shared H_M makes Σ12 matter", "[blend]") {
    // V_H = 1 dominates: CV and reuse are strongly correlated, so the BLUE gives re-render more
    // weight than inverse-variance weighting would, and a lower variance than any estimate.
    const double vh = 1.0, vd1 = 0.2, vd2 = 0.3, vf = 1.5, cov = 0.2;
    Sigma m = make_sigma({{vh + vd1, vh, 0}, {vh, vh + vd2, cov}, {0, cov, vf}});
    BlendWeights b = blue_weights(m.s, 3);
    REQUIRE(b.path == BlendPath::Blue);
    CHECK(weight_sum(b) == Approx(1.0).epsilon(1e-12));
    std::array<double, 3> iv{1 / m.s[0][0], 1 / m.s[1][1], 1 / m.s[2][2]};
    double t = iv[0] + iv[1] + iv[2];
    for (double& w : iv)
        w /= t;
    CHECK(b.w[2] > iv[2] + 0.1);
    double v_blue = quad(m, b.w, 3), v_iv = quad(m, iv, 3);
    INFO("BLUE variance " << v_blue << ", inverse-variance " << v_iv);
    CHECK(v_blue < v_iv);
    for (int a = 0; a < 3; ++a)
        CHECK(v_blue <= m.s[a][a]);
}

TEST_CASE("degenerate Σ fall back as specified", "[blend]") {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    SECTION("zero: the first estimate alone") {
        Sigma m;
        BlendWeights b = blue_weights(m.s, 3);
        CHECK(b.path == BlendPath::FirstOnly);
        CHECK(b.w == std::array<double, 3>{1, 0, 0});
        CHECK(blue_weights(m.s, 2).path == BlendPath::FirstOnly);
    }
    SECTION("singular PSD: the regularised BLUE, all weight on a zero-variance estimate") {
        Sigma m = make_sigma({{0, 0, 0}, {0, 1, 0.5}, {0, 0.5, 1}});
        BlendWeights b = blue_weights(m.s, 3);
        CHECK(b.path == BlendPath::Blue);
        CHECK(b.w[0] == Approx(1.0).margin(1e-5));
        // Two perfectly correlated, equal estimates: Σ' = Σ + λI splits evenly.
        Sigma c = make_sigma({{1, 1}, {1, 1}});
        BlendWeights bc = blue_weights(c.s, 2);
        CHECK(bc.path == BlendPath::Blue);
        CHECK(bc.w[0] == Approx(0.5).epsilon(1e-9));
    }
    SECTION("indefinite: inverse-variance weights") {
        Sigma m = make_sigma({{1, 2, 0}, {2, 1, 0}, {0, 0, 4}}); // eigenvalues -1, 3, 4
        BlendWeights b = blue_weights(m.s, 3);
        CHECK(b.path == BlendPath::InverseVariance);
        CHECK(b.w[0] == Approx(4.0 / 9.0));
        CHECK(b.w[1] == Approx(4.0 / 9.0));
        CHECK(b.w[2] == Approx(1.0 / 9.0));
        // A negative variance is unusable: weight 0.
        Sigma neg = make_sigma({{-1, 0, 0}, {0, 1, 0}, {0, 0, 1}});
        BlendWeights bn = blue_weights(neg.s, 3);
        CHECK(bn.path == BlendPath::InverseVariance);
        CHECK(bn.w == std::array<double, 3>{0, 0.5, 0.5});
    }
    SECTION("non-finite: inverse-variance over the usable estimates") {
        Sigma m = make_sigma({{1, nan, 0}, {nan, 2, 0}, {0, 0, 4}});
        BlendWeights b = blue_weights(m.s, 3);
        CHECK(b.path == BlendPath::InverseVariance);
        CHECK(b.w[0] == Approx(4.0 / 7.0));
        CHECK(b.w[1] == Approx(2.0 / 7.0));
        CHECK(b.w[2] == Approx(1.0 / 7.0));
        Sigma d = make_sigma({{1, 0, 0}, {0, nan, 0}, {0, 0, inf}});
        CHECK(blue_weights(d.s, 3).w == std::array<double, 3>{1, 0, 0});
        // Zero variances, with a NaN elsewhere, share the weight equally.
        Sigma z = make_sigma({{0, 0, nan}, {0, 1, 0}, {nan, 0, 0}});
        BlendWeights bz = blue_weights(z.s, 3);
        CHECK(bz.path == BlendPath::InverseVariance);
        CHECK(bz.w == std::array<double, 3>{0.5, 0, 0.5});
        // Nothing usable at all: the first estimate.
        Sigma all = make_sigma({{nan, 0, 0}, {0, nan, 0}, {0, 0, -1}});
        BlendWeights ba = blue_weights(all.s, 3);
        CHECK(ba.path == BlendPath::FirstOnly);
        CHECK(ba.w == std::array<double, 3>{1, 0, 0});
    }
}

TEST_CASE("weights of random PSD Σ sum to 1 and never raise the variance", "[blend]") {
    std::mt19937_64 rng(12345);
    std::normal_distribution<double> g;
    std::uniform_real_distribution<double> u(-6, 3);
    int blue = 0;
    for (int t = 0; t < 2000; ++t) {
        const int n = 2 + t % 2, rank = 1 + t % 3;
        Sigma m; // Σ = A Aᵀ, A n x rank with rows of very different scales
        double a[3][3];
        for (int i = 0; i < n; ++i) {
            double scale = std::pow(10.0, u(rng));
            for (int k = 0; k < rank; ++k)
                a[i][k] = scale * g(rng);
        }
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j)
                for (int k = 0; k < rank; ++k)
                    m.s[i][j] += a[i][k] * a[j][k];
        BlendWeights b = blue_weights(m.s, n);
        blue += b.path == BlendPath::Blue;
        INFO("trial " << t);
        CHECK(weight_sum(b) == Approx(1.0).margin(1e-9));
        // wᵀΣw <= wᵀΣ'w <= min_a Σ'_aa = min_a Σ_aa + λ.
        double trace = 0, lo = INFINITY;
        for (int i = 0; i < n; ++i) {
            trace += m.s[i][i];
            lo = std::fmin(lo, m.s[i][i]);
        }
        CHECK(quad(m, b.w, n) <= (lo + 1e-6 * trace) * (1 + 1e-9));
    }
    CHECK(blue == 2000);
}

TEST_CASE("Σ from batch moments and from per-sample sums", "[blend]") {
    // One pixel, K = 4. Channel 0: D = (1, 2, 3, 4), F = (2, 4, 6, 9); channel 1: constant;
    // channel 2: twice channel 0. Channel 0: deviations of D (−1.5, −0.5, 0.5, 1.5), Σ = 5; of
    // F (−3.25, −1.25, 0.75, 3.75), Σ² = 26.75; cross products 11.5. Divided by K(K−1) = 12 and
    // summed with weights 1, 0, 4: V_D2 = 25/12, V_F = 133.75/12, Cov = 57.5/12.
    std::vector<std::vector<float>> d = {{1, 7, 2}, {2, 7, 4}, {3, 7, 6}, {4, 7, 8}};
    std::vector<std::vector<float>> f = {{2, 1, 4}, {4, 1, 8}, {6, 1, 12}, {9, 1, 18}};
    Step2Moments m = step2_moments_batch(d, f);
    CHECK(m.var_d[0] == Approx(5.0 / 12));
    CHECK(m.var_d[1] == 0.0f);
    CHECK(m.var_f[2] == Approx(4 * 26.75 / 12));
    CHECK(m.cov_df[0] == Approx(11.5 / 12));

    std::vector<float> var_h = {0.1f, 0.2f, 0.3f}, var_d1 = {1, 1, 1};
    std::vector<float> s = assemble_sigma(var_h, var_d1, m);
    REQUIRE(s.size() == 6);
    CHECK(s[0] == Approx(3.6));                      // Σ11 = V_H + V_D1
    CHECK(s[1] == Approx(0.6));                      // Σ12 = V_H
    CHECK(s[2] == 0.0f);                             // Σ13
    CHECK(s[3] == Approx(0.6 + 25.0 / 12));          // Σ22 = V_H + V_D2
    CHECK(s[4] == Approx(57.5 / 12));                // Σ23 = Cov(D2, F)
    CHECK(s[5] == Approx(133.75 / 12));              // Σ33 = V_F
    std::vector<float> s2 = assemble_sigma_2({}, m); // no V_H layer: taken as 0
    CHECK(s2[0] == Approx(25.0 / 12));
    CHECK(s2[1] == Approx(57.5 / 12));
    CHECK(s2[2] == Approx(133.75 / 12));

    // The per-sample formula over the same 4 values as samples gives the same numbers.
    PerSampleSums ps;
    ps.count = {4};
    for (auto* v : {&ps.sum_d, &ps.sum_f, &ps.sum_dd, &ps.sum_ff, &ps.sum_df})
        v->assign(3, 0.0);
    for (int k = 0; k < 4; ++k)
        for (int c = 0; c < 3; ++c) {
            ps.sum_d[c] += d[k][c];
            ps.sum_f[c] += f[k][c];
            ps.sum_dd[c] += d[k][c] * d[k][c];
            ps.sum_ff[c] += f[k][c] * f[k][c];
            ps.sum_df[c] += d[k][c] * f[k][c];
        }
    Step2Moments p = step2_moments_per_sample(ps);
    for (int c = 0; c < 3; ++c) {
        CHECK(p.var_d[c] == Approx(m.var_d[c]).margin(1e-6));
        CHECK(p.var_f[c] == Approx(m.var_f[c]).margin(1e-6));
        CHECK(p.cov_df[c] == Approx(m.cov_df[c]).margin(1e-6));
    }
    ps.count = {1};
    CHECK(step2_moments_per_sample(ps).var_f[0] == 0.0f);
    CHECK_THROWS_AS(step2_moments_batch({d[0]}, {f[0]}), std::invalid_argument);
    CHECK_THROWS_AS(assemble_sigma(var_h, {1, 1}, m), std::invalid_argument);
}

TEST_CASE("blend_images: weights, variance, paths and the no-step-2 flag", "[blend]") {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    // Pixel 0: uncorrelated equal Σ; pixel 1: no step-2 samples (re-render is NaN); pixel 2: Σ = 0.
    std::vector<float> cv = {1, 2, 3, 4, 4, 4, 5, 5, 5}, reuse = {2, 3, 4, 0, 0, 0, 6, 6, 6},
                       ren = {3, 4, 5, nan, nan, nan, 7, 7, 7};
    std::vector<float> sigma = {3, 0, 0, 3, 0, 3, 2, 1, 0, nan, nan, nan, 0, 0, 0, 0, 0, 0};
    BlendResult r = blend_images(cv, reuse, ren, sigma, {1, 0, 1});
    REQUIRE(r.estimates == 3);
    CHECK(r.rgb[0] == Approx(2));
    CHECK(r.rgb[2] == Approx(4));
    CHECK(r.variance[0] == Approx(1)); // wᵀΣw = 3 / 3
    CHECK(r.path[0] == (uint8_t)BlendPath::Blue);
    CHECK(r.rgb[3] == 4.0f);
    CHECK(r.weights[3] == 1.0f);
    CHECK(r.weights[5] == 0.0f);
    CHECK(r.variance[1] == 2.0f); // Σ11
    CHECK(r.path[1] == (uint8_t)BlendPath::NoStep2);
    CHECK(r.rgb[6] == 5.0f);
    CHECK(r.path[2] == (uint8_t)BlendPath::FirstOnly);
    CHECK(r.path_counts[(int)BlendPath::Blue] == 1);
    CHECK(r.path_counts[(int)BlendPath::NoStep2] == 1);
    CHECK(r.path_counts[(int)BlendPath::FirstOnly] == 1);

    // RJN16's [reuse, re-render]: Σ = diag(1, 3) gives w = (3/4, 1/4) and variance 3/4.
    BlendResult r2 = blend_images_2({0, 0, 0}, {4, 8, 4}, {1, 0, 3});
    REQUIRE(r2.estimates == 2);
    CHECK(r2.weights[0] == Approx(0.75).margin(1e-6));
    CHECK(r2.rgb[1] == Approx(2).margin(1e-5));
    CHECK(r2.variance[0] == Approx(0.75).margin(1e-6));
    CHECK_THROWS_AS(blend_images(cv, reuse, ren, {1, 2, 3}), std::invalid_argument);
}

TEST_CASE("a step-2 estimate that contradicts CV beyond 5 sigma is left out", "[blend]") {
    // Σ = diag(1, 1, 1) per pixel (channel sums), so Var(X_a - X_cv) = 2 and the bound on the
    // channels' summed squared difference is 25 * 2 = 50.
    const std::vector<float> sigma = {1, 0, 0, 1, 0, 1, 1, 0, 0, 1, 0, 1, 1, 0, 0, 1, 0, 1};
    // Pixel 0: re-render 4 off in every channel (48 < 50): kept, BLUE thirds. Pixel 1: re-render
    // 5 off (75 > 50): left out, CV and reuse halves. Pixel 2: both step-2 estimates 5 off: CV.
    const std::vector<float> cv = {1, 1, 1, 1, 1, 1, 1, 1, 1};
    const std::vector<float> reuse = {1, 1, 1, 2, 2, 2, 6, 6, 6};
    const std::vector<float> ren = {5, 5, 5, 6, 6, 6, 6, 6, 6};
    BlendResult r = blend_images(cv, reuse, ren, sigma, {});
    CHECK(r.path[0] == (uint8_t)BlendPath::Blue);
    CHECK(r.weights[2] == Approx(1.0 / 3.0).margin(1e-6));
    CHECK(r.path[1] == (uint8_t)BlendPath::Inconsistent);
    CHECK(r.weights[3] == Approx(0.5).margin(1e-6));
    CHECK(r.weights[4] == Approx(0.5).margin(1e-6));
    CHECK(r.weights[5] == 0.0f);
    CHECK(r.rgb[3] == Approx(1.5).margin(1e-5));
    CHECK(r.variance[1] == Approx(0.5).margin(1e-6)); // wᵀΣw of the two kept
    CHECK(r.path[2] == (uint8_t)BlendPath::Inconsistent);
    CHECK(r.weights[6] == 1.0f);
    CHECK(r.rgb[6] == 1.0f);
    CHECK(r.path_counts[(int)BlendPath::Inconsistent] == 2);
    // RJN16's 2x2 blend is the paper's, without the test.
    BlendResult r2 = blend_images_2({0, 0, 0}, {10, 10, 10}, {1, 0, 1});
    CHECK(r2.weights[0] == Approx(0.5).margin(1e-6));
}

TEST_CASE("the blend of unbiased correlated estimates is unbiased with variance wᵀΣw", "[blend]") {
    // Per channel the three estimates are mu + L z, z ~ N(0, I), LLᵀ = C: the shared-H model
    // with V_H = 0.5, V_D1 = 0.3, V_D2 = 0.6, V_F = 0.8, Cov(D2, F) = 0.4 per channel. Σ summed
    // over the 3 channels is 3C. Each pixel is one independent draw.
    const double C[3][3] = {{0.8, 0.5, 0.0}, {0.5, 1.1, 0.4}, {0.0, 0.4, 0.8}};
    double L[3][3] = {};
    for (int j = 0; j < 3; ++j) {
        double d = C[j][j];
        for (int k = 0; k < j; ++k)
            d -= L[j][k] * L[j][k];
        L[j][j] = std::sqrt(d);
        for (int i = j + 1; i < 3; ++i) {
            double s = C[i][j];
            for (int k = 0; k < j; ++k)
                s -= L[i][k] * L[j][k];
            L[i][j] = s / L[j][j];
        }
    }
    const int N = 100000;
    const double mu[3] = {0.3, 0.5, 0.7};
    std::vector<float> est[3], sigma(6 * N);
    for (auto& e : est)
        e.resize(3 * N);
    std::mt19937_64 rng(777);
    std::normal_distribution<double> g;
    for (int i = 0; i < N; ++i) {
        for (int c = 0; c < 3; ++c) {
            double z[3] = {g(rng), g(rng), g(rng)};
            for (int a = 0; a < 3; ++a) {
                double x = mu[c];
                for (int k = 0; k <= a; ++k)
                    x += L[a][k] * z[k];
                est[a][3 * i + c] = (float)x;
            }
        }
        const float packed[6] = {(float)(3 * C[0][0]), (float)(3 * C[0][1]), (float)(3 * C[0][2]),
                                 (float)(3 * C[1][1]), (float)(3 * C[1][2]), (float)(3 * C[2][2])};
        for (int e = 0; e < 6; ++e)
            sigma[6 * i + e] = packed[e];
    }
    BlendResult r = blend_images(est[0], est[1], est[2], sigma);
    REQUIRE(r.path_counts[(int)BlendPath::Blue] == (size_t)N);
    const double predicted = r.variance[0]; // wᵀΣw, summed over channels
    const double per_channel = predicted / 3;
    // 4 z-tests (3 channel means, 1 variance) at family-wise alpha = 1e-3.
    const double z_crit = stats::normal_quantile(1 - stats::sidak_alpha(1e-3, 4) / 2);
    double var_sum = 0;
    for (int c = 0; c < 3; ++c) {
        double m = 0, ss = 0;
        for (int i = 0; i < N; ++i)
            m += r.rgb[3 * i + c];
        m /= N;
        for (int i = 0; i < N; ++i)
            ss += (r.rgb[3 * i + c] - m) * (r.rgb[3 * i + c] - m);
        var_sum += ss / (N - 1);
        double z = (m - mu[c]) / std::sqrt(per_channel / N);
        INFO("channel " << c << ": mean " << m << ", z " << z);
        CHECK(std::fabs(z) < z_crit);
    }
    // A Gaussian sample variance has variance 2σ⁴/(N − 1); three independent channels.
    double z = (var_sum - predicted) / std::sqrt(3 * 2 * per_channel * per_channel / (N - 1));
    INFO("variance " << var_sum << " predicted " << predicted << ", z " << z);
    CHECK(std::fabs(z) < z_crit);
    // And the blend beats the best single estimate (Σ11 = Σ33 = 2.4).
    CHECK(predicted < 3 * 0.8);
}
