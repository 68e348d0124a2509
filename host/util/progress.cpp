#include "host/util/progress.h"

#include <fmt/format.h>

#include <cstdio>
#include <unistd.h>

namespace mltedit {

Progress::Progress(std::string label, bool quiet)
    : label_(std::move(label)), enabled_(!quiet && ::isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()) {}

double Progress::elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::update(double fraction, const std::string& detail) {
    if (!enabled_) return;
    double t = elapsed();
    std::string eta = fraction > 0 ? fmt::format(", {:.0f} s left", t / fraction - t) : "";
    fmt::print(stderr, "\r\033[K{}: {:5.1f}% {} ({:.1f} s{})", label_, 100 * fraction, detail, t,
               eta);
    std::fflush(stderr);
    drawn_ = true;
}

void Progress::done() {
    if (enabled_ && drawn_) fmt::print(stderr, "\n");
    drawn_ = false;
}

} // namespace mltedit
