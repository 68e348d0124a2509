// blend.cpp: the BLUE weights of the estimates and the blended image (ALGORITHM.md §5).
//
// The weights. For unbiased estimates X_a of the same pixel and weights with Σ_a w_a = 1, the
// blend wᵀX is unbiased with variance wᵀΣw. Minimising wᵀΣw subject to eᵀw = 1 (Lagrange:
// Σw = μe) gives w = Σ⁻¹e / (eᵀΣ⁻¹e), with variance 1 / (eᵀΣ⁻¹e), never more than any single
// Σ_aa (take w = the a-th unit vector). Σ is estimated, so it is regularised to Σ' = Σ + λI,
// λ = 1e-6 tr(Σ), and factored Σ' = LLᵀ; Σ⁻¹e is then two triangular solves. If the factorisation
// fails (Σ' not positive definite) or Σ holds a non-finite value, the pixel falls back to
// inverse-variance weights w_a ∝ 1/Σ_aa, the BLUE of uncorrelated estimates. Of the three
// estimates of ours, one that contradicts CV beyond its stated error is left out first
// (consistent_blue).
#include "host/rerender/blend.h"

#include "host/render/estimators.h"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace mltedit {

const char* blend_path_name(BlendPath path) {
    switch (path) {
    case BlendPath::Blue:
        return "blue";
    case BlendPath::InverseVariance:
        return "inverse-variance";
    case BlendPath::FirstOnly:
        return "first-only";
    case BlendPath::NoStep2:
        return "no-step2";
    case BlendPath::Inconsistent:
        return "inconsistent";
    }
    return "?";
}

namespace {

// Σ'⁻¹e by Cholesky of the n x n matrix a (overwritten by L); false if a pivot is not > 0.
bool cholesky_solve_ones(double a[3][3], int n, double x[3]) {
    for (int j = 0; j < n; ++j) {
        double d = a[j][j];
        for (int k = 0; k < j; ++k)
            d -= a[j][k] * a[j][k];
        if (!(d > 0.0) || !std::isfinite(d)) return false;
        a[j][j] = std::sqrt(d);
        for (int i = j + 1; i < n; ++i) {
            double s = a[i][j];
            for (int k = 0; k < j; ++k)
                s -= a[i][k] * a[j][k];
            a[i][j] = s / a[j][j];
        }
    }
    double y[3];
    for (int i = 0; i < n; ++i) { // L y = e
        double s = 1.0;
        for (int k = 0; k < i; ++k)
            s -= a[i][k] * y[k];
        y[i] = s / a[i][i];
    }
    for (int i = n - 1; i >= 0; --i) { // Lᵀ x = y
        double s = y[i];
        for (int k = i + 1; k < n; ++k)
            s -= a[k][i] * x[k];
        x[i] = s / a[i][i];
    }
    return true;
}

BlendWeights first_only(BlendPath path) {
    BlendWeights b;
    b.w[0] = 1.0;
    b.path = path;
    return b;
}

// w_a ∝ 1/Σ_aa over the estimates with a finite Σ_aa >= 0; those with Σ_aa = 0, if any, share.
BlendWeights inverse_variance(const double sigma[3][3], int n) {
    BlendWeights b;
    b.path = BlendPath::InverseVariance;
    int zeros = 0;
    for (int a = 0; a < n; ++a)
        zeros += sigma[a][a] == 0.0;
    double total = 0;
    for (int a = 0; a < n; ++a) {
        double v = sigma[a][a];
        if (zeros > 0)
            b.w[a] = v == 0.0 ? 1.0 : 0.0;
        else
            b.w[a] = (std::isfinite(v) && v > 0.0) ? 1.0 / v : 0.0;
        total += b.w[a];
    }
    if (!(total > 0.0) || !std::isfinite(total)) return first_only(BlendPath::FirstOnly);
    for (int a = 0; a < n; ++a)
        b.w[a] /= total;
    return b;
}

void check_rgb(const std::vector<float>& v, size_t pixels, const char* what) {
    if (v.size() != 3 * pixels)
        throw std::invalid_argument(
            fmt::format("blend: {} has {} floats, expected {} (rgb)", what, v.size(), 3 * pixels));
}

// The full symmetric matrix of the packed upper triangle at `p` (n = 2 or 3).
void unpack_sigma(const float* p, int n, double s[3][3]) {
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            s[i][j] = 0.0;
    int e = 0;
    for (int i = 0; i < n; ++i)
        for (int j = i; j < n; ++j)
            s[i][j] = s[j][i] = p[e++];
}

// The step-2 estimates (reuse, re-render) that disagree with CV by more than kConsistencyZ
// standard deviations of their difference, Var(X_a - X_cv) = Σ_aa + Σ_00 - 2 Σ_0a (all channels
// together), are left out and the BLUE weights of the rest used. Why: the chains' variances are
// estimated from K = 8 batch means, which cannot see an error that every batch shares. On
// veach-mis a small, very bright light's edge pixels read about a third of their value in the
// step-2 re-render in seed after seed (its pool's ESS was 21 a batch), with a batch variance so
// small that the blend gave it a quarter of the weight (a tail that every batch missed, or a
// bias of the chain at that edge: not settled): one or two pixels then held 90 - 99 % of
// the image's squared error (RMSE 0.11 - 0.97 over six seeds). CV, H_M plus step 1's D, carries
// H_M's per-sample variance, the one that does see its samples. With z = 5 a pixel whose
// variances are right is left out about once in 10^6 (Gaussian tails), so the blend's bias is
// nil where the estimates agree; z = 4 cost 2 % relMSE on the checker wall (variances filtered
// across texture edges are too small there), z = 6 missed one of six veach-mis seeds.
constexpr double kConsistencyZ = 5.0;

BlendWeights consistent_blue(const std::vector<const std::vector<float>*>& est,
                             const double s[3][3], int n, size_t i) {
    if (n != 3) return blue_weights(s, n); // RJN16's 2x2 blend stays the paper's
    int keep[3] = {0, 0, 0}, m = 1;
    for (int a = 1; a < n; ++a) {
        double d2 = 0;
        for (int c = 0; c < 3; ++c) {
            const double d = (double)(*est[a])[3 * i + c] - (double)(*est[0])[3 * i + c];
            d2 += d * d;
        }
        const double v = s[a][a] + s[0][0] - 2.0 * s[0][a];
        // Only a stated positive variance can be contradicted; Σ = 0 is blue_weights' case.
        if (!(v > 0.0 && d2 > kConsistencyZ * kConsistencyZ * v)) keep[m++] = a;
    }
    if (m == n) return blue_weights(s, n);
    BlendWeights b;
    if (m == 1) {
        b = first_only(BlendPath::Inconsistent);
        return b;
    }
    double sub[3][3] = {};
    for (int x = 0; x < m; ++x)
        for (int y = 0; y < m; ++y)
            sub[x][y] = s[keep[x]][keep[y]];
    const BlendWeights r = blue_weights(sub, m);
    b.path = BlendPath::Inconsistent;
    for (int x = 0; x < m; ++x)
        b.w[keep[x]] = r.w[x];
    return b;
}

BlendResult blend_n(const std::vector<const std::vector<float>*>& est,
                    const std::vector<float>& sigma, const std::vector<uint8_t>& has_step2) {
    const int n = (int)est.size();
    const int entries = n * (n + 1) / 2;
    const size_t pixels = est[0]->size() / 3;
    for (int a = 0; a < n; ++a)
        check_rgb(*est[a], pixels, "an estimate");
    if (sigma.size() != pixels * entries)
        throw std::invalid_argument(
            fmt::format("blend: sigma has {} floats, expected {}", sigma.size(), pixels * entries));
    if (!has_step2.empty() && has_step2.size() != pixels)
        throw std::invalid_argument(
            fmt::format("blend: {} step-2 flags for {} pixels", has_step2.size(), pixels));
    BlendResult r;
    r.estimates = n;
    r.rgb.resize(3 * pixels);
    r.weights.resize(n * pixels);
    r.variance.resize(pixels);
    r.path.resize(pixels);
    for (size_t i = 0; i < pixels; ++i) {
        double s[3][3];
        unpack_sigma(&sigma[i * entries], n, s);
        BlendWeights b = (has_step2.empty() || has_step2[i]) ? consistent_blue(est, s, n, i)
                                                             : first_only(BlendPath::NoStep2);
        const double var = quadratic_form(b.w, s, n);
        for (int c = 0; c < 3; ++c) {
            double v = 0;
            for (int a = 0; a < n; ++a)
                if (b.w[a] != 0.0) v += b.w[a] * (*est[a])[3 * i + c];
            r.rgb[3 * i + c] = (float)v;
        }
        for (int a = 0; a < n; ++a)
            r.weights[n * i + a] = (float)b.w[a];
        r.variance[i] = (float)var;
        r.path[i] = (uint8_t)b.path;
        ++r.path_counts[(int)b.path];
    }
    return r;
}

} // namespace

BlendWeights blue_weights(const double sigma[3][3], int n) {
    if (n != 2 && n != 3) throw std::invalid_argument(fmt::format("blend: {} estimates", n));
    double trace = 0;
    bool finite = true;
    for (int i = 0; i < n; ++i) {
        trace += sigma[i][i];
        for (int j = 0; j < n; ++j)
            finite = finite && std::isfinite(sigma[i][j]);
    }
    if (!finite) return inverse_variance(sigma, n);
    if (trace == 0.0) return first_only(BlendPath::FirstOnly);
    double a[3][3], x[3];
    const double lambda = 1e-6 * trace;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            a[i][j] = sigma[i][j] + (i == j ? lambda : 0.0);
    if (!cholesky_solve_ones(a, n, x)) return inverse_variance(sigma, n);
    double total = 0; // eᵀΣ'⁻¹e, > 0 for a positive definite Σ'
    for (int i = 0; i < n; ++i)
        total += x[i];
    if (!(total > 0.0) || !std::isfinite(total)) return inverse_variance(sigma, n);
    BlendWeights b;
    b.path = BlendPath::Blue;
    for (int i = 0; i < n; ++i)
        b.w[i] = x[i] / total;
    return b;
}

BlendResult blend_images(const std::vector<float>& cv, const std::vector<float>& reuse,
                         const std::vector<float>& rerender, const std::vector<float>& sigma,
                         const std::vector<uint8_t>& has_step2) {
    return blend_n({&cv, &reuse, &rerender}, sigma, has_step2);
}

BlendResult blend_images_2(const std::vector<float>& reuse, const std::vector<float>& rerender,
                           const std::vector<float>& sigma) {
    return blend_n({&reuse, &rerender}, sigma, {});
}

} // namespace mltedit
