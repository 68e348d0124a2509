#include "host/render/sampling_control.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace mltedit {

namespace {
// A paced launch aims at this many seconds: short enough for a snapshot or the deadline to come
// on time, long enough that the launch overhead (about a millisecond on PoCL) stays small.
constexpr double kLaunchSeconds = 0.2;
constexpr double kSnapshotWaitPerCost = 4.0;
} // namespace

SamplingControl::SamplingControl(double budget_seconds, double snapshot_seconds,
                                 double first_snapshot_seconds)
    : snapshot_seconds_(snapshot_seconds) {
    const Clock::time_point now = Clock::now();
    if (budget_seconds > 0)
        deadline_ = now + std::chrono::duration_cast<Clock::duration>(
                              std::chrono::duration<double>(budget_seconds));
    next_interval_ = first_snapshot_seconds > 0 ? std::min(first_snapshot_seconds, snapshot_seconds)
                                                : snapshot_seconds;
    next_snapshot_ = now + std::chrono::duration_cast<Clock::duration>(
                               std::chrono::duration<double>(next_interval_));
}

double SamplingControl::seconds_left() const {
    if (!deadline_) return HUGE_VAL;
    return std::chrono::duration<double>(*deadline_ - Clock::now()).count();
}

bool SamplingControl::cancelled() {
    if (!cancelled_ && cancel_) cancelled_ = cancel_();
    return cancelled_;
}

bool SamplingControl::snapshot_due() {
    if (!progressive()) return false;
    const Clock::time_point now = Clock::now();
    if (now < next_snapshot_) return false;
    ++snapshots_;
    next_interval_ = std::min(snapshot_seconds_, next_interval_ * 2);
    snapshot_started_ = now;
    next_snapshot_ = now + std::chrono::duration_cast<Clock::duration>(
                               std::chrono::duration<double>(next_interval_));
    return true;
}

void SamplingControl::snapshot_written() {
    const Clock::time_point now = Clock::now();
    // Snapshots take at most a fifth of the time: the next one waits at least four times as
    // long as this one took (a rerender's blend costs 0.3-0.8 s at 256x256 on 2 cores).
    const double cost = std::chrono::duration<double>(now - snapshot_started_).count();
    const double wait = std::max(next_interval_, kSnapshotWaitPerCost * cost);
    next_snapshot_ = now + std::chrono::duration_cast<Clock::duration>(
                               std::chrono::duration<double>(wait));
}

double SamplingControl::seconds_to_snapshot() const {
    if (!progressive()) return HUGE_VAL;
    return std::max(0.0, std::chrono::duration<double>(next_snapshot_ - Clock::now()).count());
}

LaunchPacer::LaunchPacer(SamplingControl* control, uint64_t default_units,
                         bool split_changes_bits)
    : control_(control && control->paced() ? control : nullptr),
      default_units_(std::max<uint64_t>(1, default_units)),
      fixed_launches_(split_changes_bits && !(control && control->timed())) {}

uint64_t LaunchPacer::next(uint64_t units_left) {
    if (units_left == 0) return 0;
    if (!control_) return std::min(default_units_, units_left);
    if (control_->cancelled()) throw SamplingCancelled();
    if (fixed_launches_) return std::min(default_units_, units_left);
    // The first launch is one unit, even past the deadline: it measures the rate, and a stage
    // needs one launch to have an estimate at all.
    if (seconds_per_unit_ <= 0) return 1;
    const double left = control_->seconds_left();
    // Stop when even one unit would end further past the deadline than it stops before it.
    if (left < 0.5 * seconds_per_unit_) {
        stopped_early_ = true;
        return 0;
    }
    double target = std::min({kLaunchSeconds, left, control_->seconds_to_snapshot()});
    uint64_t units = (uint64_t)std::max(1.0, std::floor(target / seconds_per_unit_));
    // Past the deadline by at most half a unit: round the last launch to the nearest unit.
    if (control_->timed() && left < kLaunchSeconds)
        units = (uint64_t)std::max(1.0, std::round(left / seconds_per_unit_));
    return std::min({units, units_left, default_units_});
}

void LaunchPacer::launched(uint64_t units, double seconds) {
    if (units == 0) return;
    const double rate = seconds / (double)units;
    // The newest launch counts most: rates change as chains leave their start-up.
    seconds_per_unit_ = seconds_per_unit_ > 0 ? 0.5 * (seconds_per_unit_ + rate) : rate;
}

} // namespace mltedit
