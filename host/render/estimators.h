// estimators.h: every variance and moment formula of the re-renderer (ALGORITHM.md §4-§5), each
// with its derivation in estimators.cpp. Images are rgb per pixel (host/util/image.h), per channel.
//
//   batch means      mean_k X_k and Var of that mean from K independent batches    (§5)
//   per sample       Cov of two means from n independent samples (PT, RJN16)       (§5)
//                    the paper's per-sample formula for chain batches              (§5)
//   bootstrap        relative variance of b_k = |R| mean(I)                        (§3, §6)
//   step 2           the batch images of reuse and re-render from the pair films   (§4)
//                    Var<D>, Var<F>, Cov(<D>, <F>): batch, per sample, RJN16       (§5)
//   Σ                3x3 of [CV, reuse, re-render], 2x2 of [reuse, re-render]      (§5)
//   blend variance   wᵀΣ_c w per channel of the blended image                      (§5)
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace mltedit {

struct MltResult;

// A symmetric Σ is stored per pixel as its upper triangle, row by row (host/rerender/blend.h).
constexpr int kSigmaEntries3 = 6; // floats per pixel of a 3x3 Σ
constexpr int kSigmaEntries2 = 3; // floats per pixel of a 2x2 Σ

// ------------------------------------------------------------------- means and their variances

// mean_k X_k and the variance of that mean, Σ_k (X_k - X̄)² / (K (K - 1)), per pixel and channel.
void batch_mean_and_variance(const std::vector<std::vector<float>>& batches,
                             std::vector<float>& mean, std::vector<float>& variance);

// Cov(x̄, ȳ) of the means of n independent samples from their co-moment
// C_xy = Σ (x_i - x̄)(y_i - ȳ): C_xy / (n (n - 1)); 0 for n < 2. With x = y, C_xx is Welford's M2.
double mean_covariance(double comoment, double n);

// The paper's per-sample variance of mean_k X_k (`--variance per-sample`): the n = sum w splats
// of a pixel are treated as independent samples, so Var(X_k) = c_k^2 sum w x^2 - X_k^2 / n, and
// the mean of K batches has Var = sum_k Var(X_k) / K^2. It ignores the correlation of a chain's
// successive states (ALGORITHM.md §5). `scale` divides x per pixel (the step-2 importance; empty =
// 1). Film A only; rgb per pixel.
std::vector<float> per_sample_variance(const MltResult& r, const std::vector<float>& scale = {});

// Var(I) / (N mean(I)²) from N bootstrap values' Σ I and Σ I²: the relative variance of the
// normalisation b = |R| mean(I); 0 when mean(I) = 0.
double bootstrap_relative_variance(double sum, double sum2, double n);

// Var(H_M + <D>) = V_H + V_D (H_M and <D> are independent); var_h empty: H_M taken as exact.
std::vector<float> variance_of_sum(const std::vector<float>& var_h,
                                   const std::vector<float>& var_d);

// ------------------------------------------------------------------------------------- step 2

// The step-2 batch images (ALGORITHM.md §4), rgb per pixel: film A = C^f / Q0 and film B =
// C^h / Q0 of batch k divided by the pixel factor s of Q = Q0 s give
//   f_k = (b2 / N2) Σ C^f / Q            (re-render, F^ren = mean_k f_k)
//   d_k = (b2 / N2) Σ (C^f - C^h) / Q    (reuse, F^reu = H_M + mean_k d_k).
struct Step2Batches {
    std::vector<std::vector<float>> d, f;
};
Step2Batches step2_batches(const MltResult& r, const std::vector<float>& importance);

// Variances and covariance of the step-2 means, per pixel and channel (rgb, 3 floats per pixel):
// V_D2 = Var<D>_N2, V_F = Var<F>_N2 and Cov(<D>_N2, <F>_N2), D = F - H the step-2 difference.
// Produced by each estimator below (`--variance batch` or `--variance per-sample`, RJN16).
struct Step2Moments {
    std::vector<float> var_d, var_f, cov_df;
};

// Batch means (the default): from K >= 2 independent batch images X_k of D and F (rgb per pixel),
// Cov(X, Y) = Σ_k (X_k − X̄)(Y_k − Ȳ) / (K(K−1)) per pixel and channel (ALGORITHM.md §5).
Step2Moments step2_moments_batch(const std::vector<std::vector<float>>& d_batches,
                                 const std::vector<std::vector<float>>& f_batches);

// Per-pixel sums over the n samples that make a pixel's means (rgb per pixel, count per pixel):
// raw, Σd, Σf, Σd², Σf², Σdf; or centred, as RJN16's kernel accumulates them (Welford):
// Σ(d − d̄)², Σ(f − f̄)², Σ(d − d̄)(f − f̄) in sum_dd, sum_ff, sum_df with sum_d and sum_f empty.
// Centred samples sum to 0, so one formula serves both.
struct PerSampleSums {
    std::vector<double> count;                                // n per pixel
    std::vector<double> sum_d, sum_f, sum_dd, sum_ff, sum_df; // Σd, Σf, Σd², Σf², Σdf, rgb
};

// Per sample: Cov(mean x, mean y) = (Σxy − Σx Σy / n) / (n (n − 1)), the sample covariance over
// n. It treats the samples as independent (valid for RJN16's independent samples; it ignores the
// correlation of Markov chain samples). Pixels with n < 2 get 0.
Step2Moments step2_moments_per_sample(const PerSampleSums& sums);

// The paper's per-sample formula (as per_sample_variance) for the step-2 pair chain, whose
// moments hold both films: x = f = A / s and y = h = B / s per batch, d = f - h.
Step2Moments step2_moments_chain_per_sample(const MltResult& r,
                                            const std::vector<float>& importance);

// ------------------------------------------------------------------ Σ and the blend's variance

// Σ of [CV, reuse, re-render] per pixel (6 floats, the order of host/rerender/blend.h),
// ALGORITHM.md §5:
//   Σ11 = V_H + V_D1,  Σ22 = V_H + V_D2,  Σ33 = V_F,  Σ12 = V_H,  Σ13 = 0,  Σ23 = Cov(D2, F),
// each summed over the channels. var_h: Var<H>_M rgb (empty: H_M without variance, taken as 0);
// var_d1: Var<D>_N1 rgb. Throws std::invalid_argument on mismatched sizes.
std::vector<float> assemble_sigma(const std::vector<float>& var_h, const std::vector<float>& var_d1,
                                  const Step2Moments& step2);

// Σ of [reuse, re-render] per pixel (3 floats): Σ11 = V_H + V_D, Σ12 = Cov(D, F), Σ22 = V_F.
std::vector<float> assemble_sigma_2(const std::vector<float>& var_h, const Step2Moments& step2);

// wᵀΣw of an n x n Σ (n = 2 or 3): the variance of the blend Σ_a w_a X_a for fixed weights w.
// Estimates with w_a = 0 are skipped (their entries may be NaN).
double quadratic_form(const std::array<double, 3>& w, const double sigma[3][3], int n);

// Per channel c, the variance of the blend Σ_a w_a X_{a,c}: wᵀΣ_c w with the per-channel,
// unfiltered entries of Σ above. weights: 3 (blend_variance) or 2 (blend_variance_2) per pixel.
std::vector<float> blend_variance(const std::vector<float>& weights,
                                  const std::vector<float>& var_h, const std::vector<float>& var_d1,
                                  const Step2Moments& step2);
std::vector<float> blend_variance_2(const std::vector<float>& weights,
                                    const std::vector<float>& var_h, const Step2Moments& step2);

} // namespace mltedit
