// sphere_chi2.h: chi-square goodness of fit of a direction sampler against its claimed density,
// in the style of pbrt's and Mitsuba's BSDF tests.
//
// The sphere is cut into theta_res x phi_res cells of equal angular size (theta from +z, so the
// horizon z = 0 is a cell edge when theta_res is even and a density that jumps there is integrated
// exactly). The density is integrated over each cell with composite Simpson's rule in (theta, phi)
// (d omega = sin theta d theta d phi), refined per cell until it converges, so expected count =
// N * integral. Samples that produce no
// direction fall into one more cell, whose expectation is N * (1 - integral over the sphere): a
// sampler that loses or invents probability mass fails the test too.
#pragma once

#include "kernels/shared/core/compat.h"
#include "tests/support/stats.h"

#include <functional>
#include <vector>

namespace mltedit::stats {

struct SphereGrid {
    int theta_res = 40;
    int phi_res = 80;
    int cells() const { return theta_res * phi_res; }
    int cell(float3 w) const; // index of the cell containing the unit direction w
};

using DirectionSampler = std::function<bool(float3* w)>; // false: no direction this time
using DirectionPdf = std::function<double(float3 w)>;    // solid-angle density

// Integral of pdf over every cell: composite Simpson starting at `steps` (even) intervals per
// cell and axis, doubled per cell until its error is negligible against the Poisson noise of n
// samples.
std::vector<double> integrate_sphere_cells(const SphereGrid& grid, const DirectionPdf& pdf, long n,
                                           int steps = 4);

struct SphereChi2 {
    Chi2Result chi2;
    double success_fraction = 0.0; // samples that produced a direction
    double pdf_integral = 0.0;     // quadrature of pdf over the sphere
};

// Calls sample n times, bins the directions and tests them against pdf.
SphereChi2 sphere_chi2_test(const SphereGrid& grid, const DirectionSampler& sample,
                            const DirectionPdf& pdf, long n, int steps = 4);

} // namespace mltedit::stats
