// estimators.cpp: the formulas of estimators.h, with their derivations (ALGORITHM.md §4-§5).
//
// Every variance here is that of a *mean*, the quantity Σ and the blend need. Two families:
//  - Batch means. The K batches are independent runs of one estimator, so Var(X̄) = Var(X_k) / K,
//    and Σ_k (X_k - X̄)² / (K - 1) estimates Var(X_k) without bias: Var(X̄) ≈ Σ_k (X_k - X̄)² /
//    (K (K - 1)); likewise for a covariance. It sees a chain's correlation, as the batches do.
//  - Per sample. n independent samples x_i have sample covariance C_xy / (n - 1) with the
//    co-moment C_xy = Σ (x_i - x̄)(y_i - ȳ) = Σ x y - Σ x Σ y / n; the mean of n of them divides
//    that by n again. Exact for PT and RJN16's independent samples; for a chain's splats (the
//    paper's formula) it ignores their correlation.
// The floating-point order of every expression is part of the output's bits: keep it.
#include "host/render/estimators.h"

#include "host/util/image.h"
#include "host/render/pssmlt.h"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace mltedit {

void batch_mean_and_variance(const std::vector<std::vector<float>>& batches,
                             std::vector<float>& mean, std::vector<float>& variance) {
    const size_t K = batches.size(), n = K ? batches[0].size() : 0;
    mean.assign(n, 0.0f);
    variance.assign(n, 0.0f);
    for (size_t i = 0; i < n; ++i) {
        double m = 0;
        for (size_t k = 0; k < K; ++k)
            m += batches[k][i];
        m /= (double)K;
        double ss = 0;
        for (size_t k = 0; k < K; ++k)
            ss += (batches[k][i] - m) * (batches[k][i] - m);
        mean[i] = (float)m;
        variance[i] = K > 1 ? (float)(ss / (double)(K * (K - 1))) : 0.0f;
    }
}

double mean_covariance(double comoment, double n) {
    return n >= 2.0 ? comoment / (n * (n - 1.0)) : 0.0;
}

namespace {

// One batch's term of the paper's per-sample formula (ALGORITHM.md §5). A batch image is
// X = c Σ w x over n = Σ w splats x (c = b_k / spp_k): the weighted mean of samples y = n c x.
// Taken as independent, Var(y) = E[y²] - X² = n c² Σ w x² - X², and Var(X) = Var(y) / n =
// c² Σ w x² - X² / n; for a pair of films, Cov(X, Y) = c² Σ w x y - X Y / n. The moments hold
// c² Σ w x y already (MltResult::moments).
double per_sample_term(double c2_sum_xy, double x, double y, double n) {
    return c2_sum_xy - x * y / n;
}

} // namespace

std::vector<float> per_sample_variance(const MltResult& r, const std::vector<float>& scale) {
    if (r.moments.empty())
        throw std::logic_error("per_sample_variance needs MltOptions::per_sample");
    const size_t pixels = (size_t)r.width * r.height, K = r.moments.size();
    std::vector<float> var(pixels * 3, 0.0f);
    for (size_t p = 0; p < pixels; ++p) {
        double s = scale.empty() ? 1.0 : scale[p];
        for (int c = 0; c < 3; ++c) {
            double sum = 0;
            for (size_t k = 0; k < K; ++k) {
                const double* m = &r.moments[k][p * MLT_MOMENTS_PER_PIXEL];
                double n = m[0], x = r.film_a[k][p * 3 + c] / s;
                if (n > 0) sum += std::fmax(0.0, per_sample_term(m[1 + c] / (s * s), x, x, n));
            }
            // The batches are independent: Var(mean_k X_k) = Σ_k Var(X_k) / K².
            var[p * 3 + c] = (float)(sum / ((double)K * K));
        }
    }
    return var;
}

double bootstrap_relative_variance(double sum, double sum2, double n) {
    // Var(mean I) / mean(I)² with Var(mean I) = (E[I²] - mean²) / N: b's relative variance.
    double mean = sum / n;
    return mean > 0 ? (sum2 / n - mean * mean) / (n * mean * mean) : 0;
}

std::vector<float> variance_of_sum(const std::vector<float>& var_h,
                                   const std::vector<float>& var_d) {
    return var_h.empty() ? var_d : add(var_h, var_d);
}

Step2Batches step2_batches(const MltResult& r, const std::vector<float>& importance) {
    // Splatting C / Q0 and dividing pixel j by s_j when resolving is splatting C / Q: the chain's
    // density follows Q = Q0 s, and s is constant over a pixel (ALGORITHM.md §4).
    const size_t K = r.film_a.size(), pixels = (size_t)r.width * r.height;
    Step2Batches b;
    b.f.assign(K, std::vector<float>(pixels * 3));
    b.d.assign(K, std::vector<float>(pixels * 3));
    for (size_t k = 0; k < K; ++k)
        for (size_t p = 0; p < pixels; ++p)
            for (int c = 0; c < 3; ++c) {
                size_t i = p * 3 + c;
                b.f[k][i] = r.film_a[k][i] / importance[p];
                b.d[k][i] = (r.film_a[k][i] - r.film_b[k][i]) / importance[p];
            }
    return b;
}

Step2Moments step2_moments_batch(const std::vector<std::vector<float>>& d_batches,
                                 const std::vector<std::vector<float>>& f_batches) {
    const size_t K = d_batches.size();
    if (K < 2 || f_batches.size() != K)
        throw std::invalid_argument(
            fmt::format("blend: batch variances need K >= 2 batches of D and F, got {} and {}", K,
                        f_batches.size()));
    const size_t n = d_batches[0].size();
    for (size_t k = 0; k < K; ++k)
        if (d_batches[k].size() != n || f_batches[k].size() != n)
            throw std::invalid_argument(fmt::format("blend: batch {} has a different size", k));
    Step2Moments m;
    m.var_d.resize(n);
    m.var_f.resize(n);
    m.cov_df.resize(n);
    const double norm = 1.0 / ((double)K * (double)(K - 1));
    for (size_t i = 0; i < n; ++i) {
        double md = 0, mf = 0;
        for (size_t k = 0; k < K; ++k) {
            md += d_batches[k][i];
            mf += f_batches[k][i];
        }
        md /= (double)K;
        mf /= (double)K;
        double sdd = 0, sff = 0, sdf = 0;
        for (size_t k = 0; k < K; ++k) {
            double dd = d_batches[k][i] - md, df = f_batches[k][i] - mf;
            sdd += dd * dd;
            sff += df * df;
            sdf += dd * df;
        }
        m.var_d[i] = (float)(sdd * norm);
        m.var_f[i] = (float)(sff * norm);
        m.cov_df[i] = (float)(sdf * norm);
    }
    return m;
}

Step2Moments step2_moments_per_sample(const PerSampleSums& s) {
    const size_t pixels = s.count.size();
    const bool centred = s.sum_d.empty() && s.sum_f.empty();
    for (const std::vector<double>* v : {&s.sum_d, &s.sum_f, &s.sum_dd, &s.sum_ff, &s.sum_df})
        if (v->size() != 3 * pixels && !(centred && v->empty()))
            throw std::invalid_argument(fmt::format(
                "blend: per-sample sums of {} floats for {} pixels (rgb)", v->size(), pixels));
    Step2Moments m;
    m.var_d.resize(3 * pixels);
    m.var_f.resize(3 * pixels);
    m.cov_df.resize(3 * pixels);
    for (size_t i = 0; i < 3 * pixels; ++i) {
        const double n = s.count[i / 3];
        if (!(n >= 2.0)) {
            m.var_d[i] = m.var_f[i] = m.cov_df[i] = 0.0f;
            continue;
        }
        const double sd = centred ? 0.0 : s.sum_d[i], sf = centred ? 0.0 : s.sum_f[i];
        m.var_d[i] = (float)mean_covariance(s.sum_dd[i] - sd * sd / n, n);
        m.var_f[i] = (float)mean_covariance(s.sum_ff[i] - sf * sf / n, n);
        m.cov_df[i] = (float)mean_covariance(s.sum_df[i] - sd * sf / n, n);
    }
    return m;
}

Step2Moments step2_moments_chain_per_sample(const MltResult& r,
                                            const std::vector<float>& importance) {
    // With f = A / s, h = B / s, d = f - h per batch, the moments give c² Σ w f², c² Σ w h² and
    // c² Σ w f h (divided by s²), so c² Σ w d² = c² Σ w (f² - 2 f h + h²) and c² Σ w d f =
    // c² Σ w (f² - f h); each batch's terms as per_sample_variance's, averaged over K batches.
    const size_t pixels = (size_t)r.width * r.height, K = r.moments.size();
    Step2Moments m;
    m.var_d.assign(pixels * 3, 0.0f);
    m.var_f.assign(pixels * 3, 0.0f);
    m.cov_df.assign(pixels * 3, 0.0f);
    for (size_t p = 0; p < pixels; ++p) {
        const double s = importance[p], s2 = s * s;
        for (int c = 0; c < 3; ++c) {
            double vd = 0, vf = 0, cov = 0;
            for (size_t k = 0; k < K; ++k) {
                const double* mo = &r.moments[k][p * MLT_MOMENTS_PER_PIXEL];
                const double n = mo[0];
                if (!(n > 0)) continue;
                double f = r.film_a[k][p * 3 + c] / s, h = r.film_b[k][p * 3 + c] / s, d = f - h;
                double sff = mo[1 + c] / s2, shh = mo[4 + c] / s2, sfh = mo[7 + c] / s2;
                vf += std::fmax(0.0, per_sample_term(sff, f, f, n));
                vd += std::fmax(0.0, per_sample_term(sff - 2 * sfh + shh, d, d, n));
                cov += per_sample_term(sff - sfh, d, f, n);
            }
            const double kk = (double)K * K;
            m.var_d[p * 3 + c] = (float)(vd / kk);
            m.var_f[p * 3 + c] = (float)(vf / kk);
            m.cov_df[p * 3 + c] = (float)(cov / kk);
        }
    }
    return m;
}

namespace {

void check_rgb(const std::vector<float>& v, size_t pixels, const char* what) {
    if (v.size() != 3 * pixels)
        throw std::invalid_argument(
            fmt::format("blend: {} has {} floats, expected {} (rgb)", what, v.size(), 3 * pixels));
}

size_t check_step2(const Step2Moments& m, const std::vector<float>& var_h) {
    const size_t pixels = m.var_d.size() / 3;
    check_rgb(m.var_d, pixels, "V_D2");
    check_rgb(m.var_f, pixels, "V_F");
    check_rgb(m.cov_df, pixels, "Cov(D2, F)");
    if (!var_h.empty()) check_rgb(var_h, pixels, "V_H");
    return pixels;
}

// Σ_c v[3i + c], or 0 for an empty image: Σ sums its entries over the channels, so that weights
// shared by the channels minimise the expected squared RGB error (ALGORITHM.md §5).
double channel_sum(const std::vector<float>& v, size_t i) {
    return v.empty() ? 0.0 : (double)v[3 * i] + v[3 * i + 1] + v[3 * i + 2];
}

} // namespace

std::vector<float> assemble_sigma(const std::vector<float>& var_h, const std::vector<float>& var_d1,
                                  const Step2Moments& step2) {
    const size_t pixels = check_step2(step2, var_h);
    check_rgb(var_d1, pixels, "V_D1");
    std::vector<float> sigma(kSigmaEntries3 * pixels);
    for (size_t i = 0; i < pixels; ++i) {
        const double vh = channel_sum(var_h, i);
        float* s = &sigma[kSigmaEntries3 * i];
        s[0] = (float)(vh + channel_sum(var_d1, i));      // Σ11: CV = H_M + <D>_N1
        s[1] = (float)vh;                                 // Σ12: CV and reuse share H_M
        s[2] = 0.0f;                                      // Σ13: <D>_N1 is independent of step 2
        s[3] = (float)(vh + channel_sum(step2.var_d, i)); // Σ22: reuse = H_M + <D>_N2
        s[4] = (float)channel_sum(step2.cov_df, i);       // Σ23: Cov(<D>_N2, <F>_N2)
        s[5] = (float)channel_sum(step2.var_f, i);        // Σ33: re-render = <F>_N2
    }
    return sigma;
}

std::vector<float> assemble_sigma_2(const std::vector<float>& var_h, const Step2Moments& step2) {
    const size_t pixels = check_step2(step2, var_h);
    std::vector<float> sigma(kSigmaEntries2 * pixels);
    for (size_t i = 0; i < pixels; ++i) {
        float* s = &sigma[kSigmaEntries2 * i];
        s[0] = (float)(channel_sum(var_h, i) + channel_sum(step2.var_d, i));
        s[1] = (float)channel_sum(step2.cov_df, i);
        s[2] = (float)channel_sum(step2.var_f, i);
    }
    return sigma;
}

// Var(Σ_a w_a X_a) = Σ_ab w_a w_b Cov(X_a, X_b) = wᵀΣw for fixed weights w.
double quadratic_form(const std::array<double, 3>& w, const double sigma[3][3], int n) {
    double var = 0;
    for (int a = 0; a < n; ++a)
        for (int c = 0; c < n; ++c)
            if (w[a] != 0.0 && w[c] != 0.0) var += w[a] * sigma[a][c] * w[c];
    return var;
}

// wᵀΣ_c w per channel, with the entries of
// assemble_sigma before the channel sum (Σ13 = 0 drops out), and clamped at 0.
std::vector<float> blend_variance(const std::vector<float>& weights,
                                  const std::vector<float>& var_h, const std::vector<float>& var_d1,
                                  const Step2Moments& m2) {
    const size_t pixels = weights.size() / 3;
    std::vector<float> variance(pixels * 3, 0.0f);
    for (size_t p = 0; p < pixels; ++p) {
        const double w0 = weights[p * 3], w1 = weights[p * 3 + 1], w2 = weights[p * 3 + 2];
        for (int c = 0; c < 3; ++c) {
            const size_t i = p * 3 + c;
            const double vh = var_h.empty() ? 0 : var_h[i];
            double v = w0 * w0 * (vh + var_d1[i]) + w1 * w1 * (vh + m2.var_d[i]) +
                       w2 * w2 * m2.var_f[i] + 2 * w0 * w1 * vh + 2 * w1 * w2 * m2.cov_df[i];
            variance[i] = (float)std::fmax(v, 0.0);
        }
    }
    return variance;
}

std::vector<float> blend_variance_2(const std::vector<float>& weights,
                                    const std::vector<float>& var_h, const Step2Moments& m2) {
    const size_t pixels = weights.size() / 2;
    std::vector<float> variance(pixels * 3, 0.0f);
    for (size_t p = 0; p < pixels; ++p) {
        const double w0 = weights[p * 2], w1 = weights[p * 2 + 1];
        for (int c = 0; c < 3; ++c) {
            const size_t i = p * 3 + c;
            const double vh = var_h.empty() ? 0 : var_h[i];
            double v =
                w0 * w0 * (vh + m2.var_d[i]) + w1 * w1 * m2.var_f[i] + 2 * w0 * w1 * m2.cov_df[i];
            variance[i] = (float)std::fmax(v, 0.0);
        }
    }
    return variance;
}

} // namespace mltedit
