#include "tests/support/block_test.h"

#include "tests/support/stats.h"

#include <fmt/format.h>

#include <cmath>

namespace mltedit::test {
namespace {

// The blocks of a width x height image: bx x by blocks of block x block pixels (smaller at the
// right and bottom edges), with the number of pixels in each.
struct BlockGrid {
    int bx, by, block;
    std::vector<int> count;
    BlockGrid(int width, int height, int block_size)
        : bx((width + block_size - 1) / block_size), by((height + block_size - 1) / block_size),
          block(block_size), count((size_t)bx * by, 0) {
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x)
                ++count[block_of(x, y)];
    }
    size_t block_of(int x, int y) const { return (size_t)(y / block) * bx + x / block; }
};

// One block-channel: t = (mean_k X_k - ref) / sqrt(s^2 / K + var_ref), t(K - 1) distributed
// (conservatively: the reference's variance only makes the tail lighter).
struct Cell {
    std::vector<double> per_batch;
    double ref = 0, ref_var = 0;
    bool visited_by_all = true;
};

void evaluate(std::vector<Cell>& cells, const std::vector<std::string>& names, size_t K,
              double alpha, BlockTestResult& out) {
    int tested = 0;
    for (const Cell& c : cells)
        tested += c.visited_by_all;
    out.tested = tested;
    if (tested == 0 || K < 2) return;
    double q =
        stats::student_t_quantile(1.0 - stats::sidak_alpha(alpha, tested) / 2.0, (double)K - 1);
    for (size_t i = 0; i < cells.size(); ++i) {
        const Cell& c = cells[i];
        if (!c.visited_by_all) continue;
        double m = 0;
        for (double v : c.per_batch)
            m += v;
        m /= (double)K;
        double ss = 0;
        for (double v : c.per_batch)
            ss += (v - m) * (v - m);
        double var = ss / ((double)K * (K - 1)) + c.ref_var;
        double t = var > 0 ? (m - c.ref) / std::sqrt(var) : (m == c.ref ? 0 : INFINITY);
        out.worst_t = std::fmax(out.worst_t, std::fabs(t));
        if (std::fabs(t) > q) {
            if (out.failures == 0)
                out.first_failure = fmt::format("{}: estimate {} vs reference {} (t = {:.2f}, "
                                                "critical {:.2f})",
                                                names[i], m, c.ref, t, q);
            ++out.failures;
        }
    }
}

} // namespace

BlockTestResult block_t_test(const std::vector<std::vector<float>>& batches,
                             const std::vector<float>& ref_mean, const std::vector<float>& ref_var,
                             int width, int height, int block, double alpha) {
    const size_t K = batches.size();
    const BlockGrid g(width, height, block);
    const int bx = g.bx, by = g.by;
    std::vector<Cell> cells((size_t)bx * by * 3);
    std::vector<std::string> names(cells.size());
    for (Cell& c : cells)
        c.per_batch.assign(K, 0.0);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            size_t b = g.block_of(x, y);
            double n = g.count[b];
            for (int ch = 0; ch < 3; ++ch) {
                size_t i = ((size_t)y * width + x) * 3 + ch;
                Cell& c = cells[b * 3 + ch];
                c.ref += ref_mean[i] / n;
                c.ref_var += ref_var[i] / (n * n);
                for (size_t k = 0; k < K; ++k)
                    c.per_batch[k] += batches[k][i] / n;
            }
        }
    }
    for (size_t b = 0; b < (size_t)bx * by; ++b) {
        for (int ch = 0; ch < 3; ++ch) {
            Cell& c = cells[b * 3 + ch];
            for (double v : c.per_batch)
                c.visited_by_all = c.visited_by_all && v != 0.0;
            names[b * 3 + ch] = fmt::format("block ({}, {}) channel {}", b % bx, b / bx, ch);
        }
    }
    BlockTestResult out;
    evaluate(cells, names, K, alpha, out);
    return out;
}

BlockTestResult block_z_test(const std::vector<float>& estimate, const std::vector<float>& est_var,
                             const std::vector<float>& ref_mean, const std::vector<float>& ref_var,
                             int width, int height, int block, double alpha) {
    const BlockGrid g(width, height, block);
    std::vector<double> diff(g.count.size() * 3, 0.0), var(diff.size(), 0.0);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            size_t b = g.block_of(x, y);
            double n = g.count[b];
            for (int ch = 0; ch < 3; ++ch) {
                size_t i = ((size_t)y * width + x) * 3 + ch;
                diff[b * 3 + ch] += (estimate[i] - ref_mean[i]) / n;
                var[b * 3 + ch] += (est_var[i] + ref_var[i]) / (n * n);
            }
        }
    }
    BlockTestResult out;
    out.tested = (int)diff.size();
    double z = stats::normal_quantile(1.0 - stats::sidak_alpha(alpha, out.tested) / 2.0);
    for (size_t i = 0; i < diff.size(); ++i) {
        double t = var[i] > 0 ? diff[i] / std::sqrt(var[i]) : (diff[i] == 0 ? 0 : INFINITY);
        out.worst_t = std::fmax(out.worst_t, std::fabs(t));
        if (std::fabs(t) > z) {
            if (out.failures == 0)
                out.first_failure =
                    fmt::format("block {} channel {}: error {} (z = {:.2f}, critical "
                                "{:.2f})",
                                i / 3, i % 3, diff[i], t, z);
            ++out.failures;
        }
    }
    return out;
}

BlockTestResult image_mean_t_test(const std::vector<std::vector<float>>& batches,
                                  const std::vector<float>& ref_mean,
                                  const std::vector<float>& ref_var, double alpha) {
    const size_t K = batches.size(), n = ref_mean.size() / 3;
    std::vector<Cell> cells(3);
    std::vector<std::string> names{"image mean R", "image mean G", "image mean B"};
    for (Cell& c : cells)
        c.per_batch.assign(K, 0.0);
    for (size_t i = 0; i < n; ++i) {
        for (int ch = 0; ch < 3; ++ch) {
            Cell& c = cells[ch];
            c.ref += ref_mean[i * 3 + ch] / n;
            c.ref_var += ref_var[i * 3 + ch] / ((double)n * n);
            for (size_t k = 0; k < K; ++k)
                c.per_batch[k] += batches[k][i * 3 + ch] / n;
        }
    }
    BlockTestResult out;
    evaluate(cells, names, K, alpha, out);
    return out;
}

} // namespace mltedit::test
