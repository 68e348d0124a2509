// sphere_chi2.cpp: see sphere_chi2.h.
#include "tests/support/sphere_chi2.h"

#include <algorithm>
#include <cmath>

namespace mltedit::stats {
namespace {

constexpr double kPi = 3.14159265358979323846;

float3 direction(double theta, double phi) {
    double s = std::sin(theta);
    return make_float3(static_cast<float>(s * std::cos(phi)), static_cast<float>(s * std::sin(phi)),
                       static_cast<float>(std::cos(theta)));
}

double simpson_weight(int i, int steps) {
    return (i == 0 || i == steps) ? 1.0 : (i % 2 ? 4.0 : 2.0);
}

constexpr int kMaxSteps = 128;

} // namespace

int SphereGrid::cell(float3 w) const {
    // Float trigonometry (binning is a large part of a test's time): rounding moves only samples
    // within ~1e-7 rad of a cell edge, far below what 10^6 samples can resolve.
    const float pi = 3.14159265358979f;
    float theta = std::acos(std::clamp(w.z, -1.0f, 1.0f));
    float phi = std::atan2(w.y, w.x);
    if (phi < 0.0f) phi += 2.0f * pi;
    int t = std::min(static_cast<int>(theta * (theta_res / pi)), theta_res - 1);
    int p = std::min(static_cast<int>(phi * (phi_res / (2.0f * pi))), phi_res - 1);
    return t * phi_res + p;
}

// Composite Simpson over one cell with `steps` intervals per axis.
static double simpson_cell(const DirectionPdf& pdf, double t0, double t1, double p0, double p1,
                           int steps) {
    // Nodes on the theta edges are pulled inside by a hair, so that a density that jumps at a
    // cell edge (the horizon, a cone's rim) is sampled on the cell's own side of it even after
    // the direction is rounded to float.
    const double inset = 1e-5 * (t1 - t0);
    double sum = 0.0;
    for (int i = 0; i <= steps; ++i) {
        double theta = std::clamp(t0 + (t1 - t0) * i / steps, t0 + inset, t1 - inset);
        double wi = simpson_weight(i, steps) * std::sin(theta);
        for (int j = 0; j <= steps; ++j) {
            double phi = p0 + (p1 - p0) * j / steps;
            sum += wi * simpson_weight(j, steps) * pdf(direction(theta, phi));
        }
    }
    return sum * ((t1 - t0) / steps) * ((p1 - p0) / steps) / 9.0;
}

std::vector<double> integrate_sphere_cells(const SphereGrid& grid, const DirectionPdf& pdf, long n,
                                           int steps) {
    const double dt = kPi / grid.theta_res, dp = 2.0 * kPi / grid.phi_res;
    std::vector<double> out(grid.cells());
    for (int t = 0; t < grid.theta_res; ++t) {
        for (int p = 0; p < grid.phi_res; ++p) {
            const double t0 = t * dt, t1 = t0 + dt, p0 = p * dp, p1 = p0 + dp;
            // Refine until doubling the resolution changes the integral by less than 2% of the
            // cell's Poisson noise sqrt(I / n) (in probability): an error that size adds about
            // 4e-4 to its chi-square term. Sharp lobes (low roughness, grazing) get the nodes
            // they need; the change is a conservative bound on the finer result's error.
            int k = steps;
            double coarse = simpson_cell(pdf, t0, t1, p0, p1, k);
            double fine = simpson_cell(pdf, t0, t1, p0, p1, 2 * k);
            auto tolerance = [n](double i) { return 0.02 * std::sqrt(std::max(i, 1.0 / n) / n); };
            while (std::fabs(fine - coarse) > tolerance(fine) && k < kMaxSteps) {
                k *= 2;
                coarse = fine;
                fine = simpson_cell(pdf, t0, t1, p0, p1, 2 * k);
            }
            out[t * grid.phi_res + p] = fine;
        }
    }
    return out;
}

SphereChi2 sphere_chi2_test(const SphereGrid& grid, const DirectionSampler& sample,
                            const DirectionPdf& pdf, long n, int steps) {
    std::vector<double> observed(grid.cells() + 1, 0.0);
    long successes = 0;
    for (long i = 0; i < n; ++i) {
        float3 w;
        if (sample(&w)) {
            ++observed[grid.cell(w)];
            ++successes;
        }
    }
    observed.back() = static_cast<double>(n - successes);

    std::vector<double> expected = integrate_sphere_cells(grid, pdf, n, steps);
    SphereChi2 r;
    for (double e : expected)
        r.pdf_integral += e;
    for (double& e : expected)
        e *= static_cast<double>(n);
    expected.push_back(std::max(0.0, 1.0 - r.pdf_integral) * static_cast<double>(n));
    r.chi2 = chi2_test(observed, expected);
    r.success_fraction = static_cast<double>(successes) / static_cast<double>(n);
    return r;
}

} // namespace mltedit::stats
