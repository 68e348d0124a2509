// stats.cpp: see stats.h for the methods.
#include "tests/support/stats.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace mltedit::stats {
namespace {

constexpr double kEps = 1e-15;   // relative convergence of series and continued fractions
constexpr double kTiny = 1e-300; // keeps Lentz's denominators away from zero
constexpr int kMaxIter = 100000;

// sum_{n >= 0} x^n / ((a + 1) ... (a + n)), times x^a e^-x / Gamma(a + 1): P(a, x).
double gamma_p_series(double a, double x) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < kMaxIter; ++n) {
        term *= x / (a + n);
        sum += term;
        if (std::fabs(term) < std::fabs(sum) * kEps) break;
    }
    return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

// Legendre's continued fraction for Q(a, x) = x^a e^-x / Gamma(a) *
// 1 / (x + 1 - a - 1 (1 - a) / (x + 3 - a - 2 (2 - a) / (x + 5 - a - ...))).
double gamma_q_fraction(double a, double x) {
    double b = x + 1.0 - a;
    double c = 1.0 / kTiny, d = 1.0 / b, h = d;
    for (int n = 1; n < kMaxIter; ++n) {
        double an = -n * (n - a);
        b += 2.0;
        d = an * d + b;
        if (std::fabs(d) < kTiny) d = kTiny;
        c = b + an / c;
        if (std::fabs(c) < kTiny) c = kTiny;
        d = 1.0 / d;
        double delta = d * c;
        h *= delta;
        if (std::fabs(delta - 1.0) < kEps) break;
    }
    return h * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

// Continued fraction of I_x(a, b) (without its prefactor): 1 / (1 + d1 / (1 + d2 / (1 + ...))),
// d_{2m+1} = -(a + m)(a + b + m) x / ((a + 2m)(a + 2m + 1)),
// d_{2m}   = m (b - m) x / ((a + 2m - 1)(a + 2m)).
double beta_fraction(double a, double b, double x) {
    double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0);
    if (std::fabs(d) < kTiny) d = kTiny;
    d = 1.0 / d;
    double h = d;
    for (int m = 1; m < kMaxIter; ++m) {
        double even = m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m));
        d = 1.0 + even * d;
        if (std::fabs(d) < kTiny) d = kTiny;
        c = 1.0 + even / c;
        if (std::fabs(c) < kTiny) c = kTiny;
        d = 1.0 / d;
        h *= d * c;
        double odd = -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0));
        d = 1.0 + odd * d;
        if (std::fabs(d) < kTiny) d = kTiny;
        c = 1.0 + odd / c;
        if (std::fabs(c) < kTiny) c = kTiny;
        d = 1.0 / d;
        double delta = d * c;
        h *= delta;
        if (std::fabs(delta - 1.0) < kEps) break;
    }
    return h;
}

// Bisection for the x in [lo, hi] where the increasing function f crosses target, to the last bit.
template <class F> double bisect(F f, double target, double lo, double hi) {
    for (int i = 0; i < 2000; ++i) {
        double mid = 0.5 * (lo + hi);
        if (mid <= lo || mid >= hi) break;
        (f(mid) < target ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

void require_probability(double p, const char* what) {
    if (!(p > 0.0 && p < 1.0)) throw std::domain_error(std::string(what) + ": p outside (0, 1)");
}

} // namespace

double gamma_p(double a, double x) {
    if (x <= 0.0) return 0.0;
    if (std::isinf(x)) return 1.0;
    return x < a + 1.0 ? gamma_p_series(a, x) : 1.0 - gamma_q_fraction(a, x);
}

double gamma_q(double a, double x) {
    if (x <= 0.0) return 1.0;
    if (std::isinf(x)) return 0.0;
    return x < a + 1.0 ? 1.0 - gamma_p_series(a, x) : gamma_q_fraction(a, x);
}

double chi2_survival(double x, double dof) {
    return gamma_q(0.5 * dof, 0.5 * x);
}

double normal_cdf(double z) {
    return 0.5 * std::erfc(-z / std::sqrt(2.0));
}

double normal_quantile(double p) {
    require_probability(p, "normal_quantile");
    // The lower tail keeps its relative precision in erfc; 1 - p is exact for p >= 0.5.
    if (p > 0.5) return -normal_quantile(1.0 - p);
    return bisect(normal_cdf, p, -40.0, 0.0);
}

double beta_inc(double a, double b, double x) {
    if (x <= 0.0) return 0.0;
    if (x >= 1.0) return 1.0;
    double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) +
                            b * std::log1p(-x));
    // The fraction converges fast for x < (a + 1) / (a + b + 2); use I_x(a,b) = 1 - I_1-x(b,a).
    if (x < (a + 1.0) / (a + b + 2.0)) return front * beta_fraction(a, b, x) / a;
    return 1.0 - front * beta_fraction(b, a, 1.0 - x) / b;
}

// P(T > |t|) = I_{dof / (dof + t^2)}(dof / 2, 1 / 2) / 2.
static double student_t_tail(double t, double dof) {
    return 0.5 * beta_inc(0.5 * dof, 0.5, dof / (dof + t * t));
}

double student_t_cdf(double t, double dof) {
    double tail = student_t_tail(t, dof);
    return t > 0.0 ? 1.0 - tail : tail;
}

double student_t_quantile(double p, double dof) {
    require_probability(p, "student_t_quantile");
    if (p == 0.5) return 0.0;
    // Search t >= 0 whose upper tail is q; working with the tail itself keeps p's precision.
    double q = p < 0.5 ? p : 1.0 - p;
    double hi = 1.0;
    while (student_t_tail(hi, dof) > q && hi < 1e300)
        hi *= 2.0;
    auto neg_tail = [dof](double t) { return -student_t_tail(t, dof); }; // increasing in t
    double t = bisect(neg_tail, -q, 0.0, hi);
    return p < 0.5 ? -t : t;
}

double sidak_alpha(double alpha, int tests) {
    if (tests < 1) throw std::domain_error("sidak_alpha: tests < 1");
    return -std::expm1(std::log1p(-alpha) / tests);
}

Chi2Result chi2_test(const std::vector<double>& observed, const std::vector<double>& expected,
                     double min_expected) {
    if (observed.size() != expected.size())
        throw std::invalid_argument("chi2_test: observed and expected differ in size");
    std::vector<std::pair<double, double>> cells; // (expected, observed), pooled
    double pool_e = 0.0, pool_o = 0.0;
    for (size_t i = 0; i < observed.size(); ++i) {
        if (expected[i] < min_expected) {
            pool_e += expected[i];
            pool_o += observed[i];
        } else {
            cells.push_back({expected[i], observed[i]});
        }
    }
    if (pool_e > 0.0 || pool_o > 0.0) {
        if (pool_e >= min_expected || cells.empty()) {
            cells.push_back({pool_e, pool_o});
        } else {
            auto smallest = std::min_element(cells.begin(), cells.end());
            smallest->first += pool_e;
            smallest->second += pool_o;
        }
    }
    Chi2Result r;
    r.dof = static_cast<int>(cells.size()) - 1;
    for (const auto& [e, o] : cells) {
        if (e > 0.0) {
            r.statistic += (o - e) * (o - e) / e;
        } else if (o > 0.0) {
            r.statistic = std::numeric_limits<double>::infinity(); // counts where none can be
        }
    }
    r.p_value = r.dof < 1 ? 1.0 : chi2_survival(r.statistic, r.dof);
    return r;
}

} // namespace mltedit::stats
