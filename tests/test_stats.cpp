// test_stats.cpp: the distribution functions of tests/support/stats.h against closed forms and
// published table values, and Pearson's statistic against its own null distribution.
#include "tests/support/stats.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

using namespace mltedit::stats;

namespace {

// Q(k, y) for integer k: e^-y sum_{i < k} y^i / i!  (the Poisson CDF), exact in closed form.
double gamma_q_integer(int k, double y) {
    long double term = 1.0L, sum = 0.0L;
    for (int i = 0; i < k; ++i) {
        sum += term;
        term *= y / (i + 1);
    }
    return static_cast<double>(sum * std::exp(-static_cast<long double>(y)));
}

constexpr double kPi = 3.14159265358979323846;

} // namespace

TEST_CASE("incomplete gamma matches closed forms on both sides of the series/fraction switch") {
    for (double x : {1e-3, 0.1, 0.9, 1.0, 1.1, 2.5, 7.0, 30.0}) {
        CHECK(gamma_p(1.0, x) == Approx(-std::expm1(-x)).epsilon(1e-13));
        CHECK(gamma_q(1.0, x) == Approx(std::exp(-x)).epsilon(1e-13));
        CHECK(gamma_q(0.5, x) == Approx(std::erfc(std::sqrt(x))).epsilon(1e-12));
        CHECK(gamma_p(3.5, x) + gamma_q(3.5, x) == Approx(1.0).epsilon(1e-14));
    }
    CHECK(gamma_p(2.0, 0.0) == 0.0);
    CHECK(gamma_q(2.0, 0.0) == 1.0);
}

TEST_CASE("chi-square survival function") {
    SECTION("even degrees of freedom: the Poisson closed form") {
        for (int dof : {2, 4, 10, 50, 200}) {
            for (double ratio : {0.3, 0.8, 1.0, 1.2, 2.0}) {
                double x = ratio * dof;
                INFO("dof " << dof << " x " << x);
                CHECK(chi2_survival(x, dof) ==
                      Approx(gamma_q_integer(dof / 2, x / 2)).epsilon(1e-11));
            }
        }
    }
    SECTION("one degree of freedom: P(|Z| >= sqrt(x))") {
        for (double x : {0.01, 0.5, 3.841458820694124, 10.0})
            CHECK(chi2_survival(x, 1) == Approx(std::erfc(std::sqrt(0.5 * x))).epsilon(1e-12));
    }
    SECTION("table values (upper critical points)") {
        CHECK(chi2_survival(3.841458820694124, 1) == Approx(0.05).epsilon(1e-12));
        CHECK(chi2_survival(18.307038053275146, 10) == Approx(0.05).epsilon(1e-9));
        CHECK(chi2_survival(135.8067, 100) == Approx(0.01).epsilon(1e-4));
    }
    CHECK(chi2_survival(0.0, 5) == 1.0);
    CHECK(chi2_survival(INFINITY, 5) == 0.0);
}

TEST_CASE("normal CDF and quantile") {
    CHECK(normal_cdf(0.0) == 0.5);
    CHECK(normal_cdf(1.959963984540054) == Approx(0.975).epsilon(1e-14));
    CHECK(normal_cdf(-3.0) == Approx(1.3498980316300946e-3).epsilon(1e-12));
    CHECK(normal_quantile(0.975) == Approx(1.959963984540054).epsilon(1e-13));
    CHECK(normal_quantile(0.99) == Approx(2.3263478740408408).epsilon(1e-13));
    CHECK(normal_quantile(0.999) == Approx(3.090232306167813).epsilon(1e-12));
    CHECK(normal_quantile(1e-10) == Approx(-6.361340902404056).epsilon(1e-12));
    CHECK(normal_quantile(0.5) == Approx(0.0).margin(1e-15));
    for (double p : {1e-300, 1e-12, 1e-3, 0.025, 0.3, 0.7, 0.9, 0.999999}) {
        INFO("p " << p);
        CHECK(normal_cdf(normal_quantile(p)) == Approx(p).epsilon(1e-12));
    }
    for (double p : {1e-12, 0.025, 0.3})
        CHECK(normal_quantile(p) == Approx(-normal_quantile(1.0 - p)).epsilon(1e-4));
    CHECK_THROWS(normal_quantile(0.0));
    CHECK_THROWS(normal_quantile(1.0));
}

TEST_CASE("Student-t CDF and quantile") {
    SECTION("one and two degrees of freedom have closed forms") {
        for (double p : {1e-6, 0.01, 0.2, 0.5, 0.8, 0.975, 0.999}) {
            INFO("p " << p);
            CHECK(student_t_quantile(p, 1) ==
                  Approx(std::tan(kPi * (p - 0.5))).epsilon(1e-10).margin(1e-14));
            CHECK(student_t_quantile(p, 2) ==
                  Approx((2 * p - 1) / std::sqrt(2 * p * (1 - p))).epsilon(1e-10).margin(1e-14));
        }
        for (double t : {-30.0, -2.0, -0.1, 0.0, 0.7, 4.0}) {
            CHECK(student_t_cdf(t, 1) == Approx(0.5 + std::atan(t) / kPi).epsilon(1e-12));
            CHECK(student_t_cdf(t, 2) ==
                  Approx(0.5 + t / (2 * std::sqrt(2 + t * t))).epsilon(1e-12));
            double s = std::sqrt(3.0);
            CHECK(
                student_t_cdf(t, 3) ==
                Approx(0.5 + (t / (s * (1 + t * t / 3)) + std::atan(t / s)) / kPi).epsilon(1e-12));
        }
    }
    SECTION("table values") {
        CHECK(student_t_quantile(0.975, 7) == Approx(2.364624).margin(1e-6));
        CHECK(student_t_quantile(0.975, 31) == Approx(2.039513).margin(1e-6));
        CHECK(student_t_quantile(0.995, 10) == Approx(3.169273).margin(1e-6));
        CHECK(student_t_quantile(0.025, 7) == Approx(-2.364624).margin(1e-6));
    }
    SECTION("many degrees of freedom approach the normal") {
        CHECK(student_t_quantile(0.975, 1e8) == Approx(normal_quantile(0.975)).epsilon(1e-7));
    }
    SECTION("the quantile inverts the CDF") {
        for (double dof : {1.5, 5.0, 31.0})
            for (double p : {1e-8, 0.05, 0.6, 0.99})
                CHECK(student_t_cdf(student_t_quantile(p, dof), dof) == Approx(p).epsilon(1e-10));
    }
}

TEST_CASE("Sidak correction") {
    CHECK(sidak_alpha(0.01, 1) == Approx(0.01).epsilon(1e-14));
    for (int m : {2, 37, 1000}) {
        double a = sidak_alpha(0.01, m);
        CHECK(std::pow(1.0 - a, m) == Approx(0.99).epsilon(1e-12));
        CHECK(a >= 0.01 / m); // never stricter than Bonferroni
        CHECK(a < 0.01);
    }
    CHECK_THROWS(sidak_alpha(0.01, 0));
}

TEST_CASE("Pearson chi-square statistic, pooling and null distribution") {
    SECTION("a worked example") {
        Chi2Result r = chi2_test({10, 20, 30}, {20, 20, 20});
        CHECK(r.statistic == Approx(10.0));
        CHECK(r.dof == 2);
        CHECK(r.p_value == Approx(std::exp(-5.0)).epsilon(1e-12));
    }
    SECTION("cells expecting fewer than 5 are pooled, a small pool joins the smallest cell") {
        Chi2Result r = chi2_test({0, 3, 2, 95, 100}, {1, 2, 1, 100, 110});
        // Pool (4 expected, 5 observed) joins (100, 95): cells (104, 100) and (110, 100).
        CHECK(r.dof == 1);
        CHECK(r.statistic == Approx(16.0 / 104.0 + 100.0 / 110.0));
        Chi2Result big = chi2_test({3, 4, 100}, {3, 3, 100});
        CHECK(big.dof == 1); // pool of 6 expected is a cell of its own
        CHECK(big.statistic == Approx(1.0 / 6.0));
    }
    SECTION("counts where nothing is expected reject") {
        Chi2Result r = chi2_test({5, 95, 100}, {0, 100, 100}, 0.0);
        CHECK(r.p_value == 0.0);
    }
    SECTION("under the null hypothesis p-values are uniform") {
        // 2000 multinomial experiments of 500 draws in 8 unequal cells.
        std::mt19937 rng(12345);
        const std::vector<double> prob = {0.05, 0.1, 0.1, 0.15, 0.2, 0.1, 0.2, 0.1};
        std::discrete_distribution<int> cell(prob.begin(), prob.end());
        const int experiments = 2000, draws = 500;
        int below_005 = 0, below_05 = 0;
        for (int e = 0; e < experiments; ++e) {
            std::vector<double> obs(prob.size(), 0.0), expv(prob.size());
            for (int i = 0; i < draws; ++i)
                ++obs[cell(rng)];
            for (size_t c = 0; c < prob.size(); ++c)
                expv[c] = prob[c] * draws;
            double p = chi2_test(obs, expv).p_value;
            below_005 += p < 0.05;
            below_05 += p < 0.5;
        }
        // Binomial counts; 4.5 sigma bands keep the false-alarm rate of this test below 1e-5.
        auto band = [&](double q) { return 4.5 * std::sqrt(experiments * q * (1 - q)); };
        CHECK(std::fabs(below_005 - 0.05 * experiments) < band(0.05));
        CHECK(std::fabs(below_05 - 0.5 * experiments) < band(0.5));
    }
}
