#include "pacing_timing.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>

#ifdef __linux__
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#endif

#include "rapidadapt/loop/lateness.hpp"

namespace rapidadapt {

IdlePacingLateness time_idle_pacing(double rate_hz, double seconds, double spin_us, int priority) {
  if (!(rate_hz >= 1.0 && rate_hz <= 1000.0)) throw std::invalid_argument("rate_hz must be in [1, 1000]");
  if (!(seconds > 0.0 && seconds <= 3600.0)) throw std::invalid_argument("seconds must be in (0, 3600]");
  if (!(spin_us >= 0.0 && spin_us <= 1e6)) throw std::invalid_argument("spin_us must be in [0, 1e6]");
  if (priority < 0 || priority > 99) throw std::invalid_argument("priority must be in [0, 99] (0: normal scheduler)");
  IdlePacingLateness result;
  auto body = [&] {
#ifdef __linux__
    if (priority > 0) {
      result.locked = ::mlockall(MCL_CURRENT) == 0;
      sched_param param{};
      param.sched_priority = priority;
      result.realtime = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &param) == 0;
    }
    ::prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);  // as ControlLoop::run
#endif
    using clock = std::chrono::steady_clock;
    const auto period = std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
    const auto spin = std::chrono::duration_cast<clock::duration>(std::chrono::duration<double, std::micro>(spin_us));
    const auto ticks = static_cast<std::int64_t>(std::llround(rate_hz * seconds));
    LatenessHistogram lateness;
    auto deadline = clock::now() + period;
    for (std::int64_t k = 0; k < ticks; ++k) {  // ControlLoop::pace_tick without the tick
      std::this_thread::sleep_until(deadline - spin);
      while (clock::now() < deadline) {
      }
      lateness.add(std::chrono::duration<double, std::micro>(clock::now() - deadline).count());
      deadline += period;
    }
#ifdef __linux__
    if (result.locked) ::munlockall();
#endif
    result.ticks = lateness.count();
    result.p50_us = lateness.quantile(0.5);
    result.p99_us = lateness.quantile(0.99);
    result.max_us = lateness.max();
  };
  std::thread worker(body);
  worker.join();
  return result;
}

}  // namespace rapidadapt
