// sampling_control.h: when a sampling loop stops and when it shows its estimate so far (issue 15):
// a time budget (--time), progressive snapshots (--progressive, `mltedit session`) and
// cancellation (a session's newer edit).
//
// The loops it drives are the path tracer's and RJN16's passes (run_passes) and the chains'
// launches (run_mlt). Each loop asks a LaunchPacer how much work its next launch should do: with
// no budget and no snapshots that is the loop's default, so a run without a control is the same
// run as before, bit for bit. With a control, launches are sized from the loop's measured rate to
// end near the deadline and the next snapshot time, and the loop stops once the time left is less
// than half a launch of the smallest size (so the expected overshoot is about zero).
//
// Bits: the chains' films do not depend on how their mutations are split into launches, so their
// launches are always paced. The path tracer's pass merge does depend on the split, so without a
// deadline it keeps its default passes and snapshots fall between them. Either way --progressive
// with a fixed --spp writes the same final image as a run without it; a --time budget stops at
// a sample count that depends on the machine, and is not reproducible.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>

namespace mltedit {

// Thrown out of a sampling loop whose control was cancelled: what it sampled is discarded.
struct SamplingCancelled : std::runtime_error {
    SamplingCancelled() : std::runtime_error("sampling cancelled") {}
};

class SamplingControl {
  public:
    using Clock = std::chrono::steady_clock;

    // budget_seconds > 0: sampling stops at now + budget_seconds. snapshot_seconds > 0: a
    // snapshot every snapshot_seconds; first_snapshot_seconds > 0 makes the first one come sooner
    // (then the interval doubles up to snapshot_seconds: a session's quick first preview).
    SamplingControl(double budget_seconds, double snapshot_seconds,
                    double first_snapshot_seconds = 0);

    bool timed() const { return deadline_.has_value(); }
    bool progressive() const { return snapshot_seconds_ > 0; }
    // Whether a loop should size its launches from measured rates (timed or progressive).
    bool paced() const { return timed() || progressive() || cancel_; }
    std::optional<Clock::time_point> deadline() const { return deadline_; }
    void set_deadline(Clock::time_point t) { deadline_ = t; }
    // Seconds left to the deadline (infinite when untimed).
    double seconds_left() const;

    // Polled before every launch: true makes the loop throw SamplingCancelled.
    void set_cancel(std::function<bool()> cancel) { cancel_ = std::move(cancel); }
    bool cancelled();

    // True once per snapshot time that has passed; the caller then takes the snapshot and calls
    // snapshot_written, from when the next interval counts: the interval, or four times what the
    // snapshot took if that is longer, so that snapshots cost at most a fifth of the time.
    bool snapshot_due();
    void snapshot_written();
    // Seconds to the next snapshot (infinite when not progressive).
    double seconds_to_snapshot() const;
    int snapshots_taken() const { return snapshots_; }

  private:
    std::optional<Clock::time_point> deadline_;
    double snapshot_seconds_ = 0, next_interval_ = 0;
    Clock::time_point next_snapshot_, snapshot_started_;
    int snapshots_ = 0;
    std::function<bool()> cancel_;
    bool cancelled_ = false;
};

// One loop's launch sizes: units are the loop's own (samples per pixel of a pass, mutations per
// chain of a chain launch). Without a paced control every launch is `default_units`. A loop whose
// bits depend on the split (`split_changes_bits`: the path tracer merges each pass's mean into
// the image) keeps the default launches unless a deadline needs others, so that snapshots alone
// leave its bits as they are.
class LaunchPacer {
  public:
    LaunchPacer(SamplingControl* control, uint64_t default_units, bool split_changes_bits = false);
    // Units for the next launch, at most units_left; 0 means stop (deadline reached or nothing
    // left). Throws SamplingCancelled when the control was cancelled.
    uint64_t next(uint64_t units_left);
    // After a launch of `units` that took `seconds` (kernel and read-back).
    void launched(uint64_t units, double seconds);
    // Whether the deadline ended the loop before its units ran out.
    bool stopped_early() const { return stopped_early_; }

  private:
    SamplingControl* control_;
    uint64_t default_units_;
    bool fixed_launches_;
    double seconds_per_unit_ = 0; // measured; 0 before the first launch
    bool stopped_early_ = false;
};

} // namespace mltedit
