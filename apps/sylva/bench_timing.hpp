// Timing helpers shared by the `sylva bench ...` commands: median wall and process-CPU time of a
// callable over N repeats, after one untimed warm-up run (first-touch allocations and OpenCV's lazy
// initialisation stay out of the numbers). CPU time is reported next to wall time because it stays
// meaningful when other jobs share the cores.
#pragma once

#include <time.h>

#include <algorithm>
#include <chrono>
#include <vector>

namespace sylva::cli {

// Median of the values (mean of the middle two for an even count); t must not be empty.
inline double median(std::vector<double> t) {
  std::sort(t.begin(), t.end());
  const std::size_t n = t.size();
  return n % 2 ? t[n / 2] : 0.5 * (t[n / 2 - 1] + t[n / 2]);
}

// CPU time of the whole process (all threads) in milliseconds.
inline double processCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

struct Timing {
  double wallMs;  // median wall time
  double cpuMs;   // median process CPU time (summed over threads)
};

template <class F>
Timing medianTiming(int repeat, F&& f) {
  f();
  std::vector<double> wall, cpu;
  for (int i = 0; i < repeat; ++i) {
    const auto a = std::chrono::steady_clock::now();
    const double c = processCpuMs();
    f();
    cpu.push_back(processCpuMs() - c);
    wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
  }
  return {median(wall), median(cpu)};
}

}  // namespace sylva::cli
