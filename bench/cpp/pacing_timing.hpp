#pragma once
// The baseline of realtime lateness (bench_loop): a loop that paces exactly as ControlLoop's
// realtime pacing does (sleep_until the deadline less spin_us, spin to it, record how late it
// started in the same LatenessHistogram, deadline += period) and does nothing else. The lateness
// rapidadapt-run shows beyond this loop's is the tick's; what they share is the machine's.
#include <cstdint>

namespace rapidadapt {

struct IdlePacingLateness {
  double p50_us = 0.0, p99_us = 0.0, max_us = 0.0;  // as rapidadapt-run --json reports lateness_us
  std::int64_t ticks = 0;
  bool realtime = false;  // SCHED_FIFO was applied (priority > 0 and permitted)
  bool locked = false;    // mlockall succeeded (priority > 0 only)
};

// Runs rate_hz * seconds empty ticks on a thread of its own. priority 0: the normal scheduler;
// 1..99: that thread SCHED_FIFO at `priority` and the process's memory locked (MCL_CURRENT, undone
// afterwards), as rapidadapt-run --priority does; where not permitted it runs at normal priority
// and says so in the result. Throws std::invalid_argument for rate_hz outside [1, 1000], seconds
// outside (0, 3600], spin_us outside [0, 1e6] or priority outside [0, 99].
IdlePacingLateness time_idle_pacing(double rate_hz, double seconds, double spin_us, int priority);

}  // namespace rapidadapt
