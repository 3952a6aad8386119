#pragma once
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
struct ProfTimer {
  const char* what;
  timespec t0;
  std::chrono::steady_clock::time_point w0;
  explicit ProfTimer(const char* w) : what(w) {
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t0);
    w0 = std::chrono::steady_clock::now();
  }
  ~ProfTimer() {
    timespec t1;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t1);
    if (getenv("FAMC_PROF"))
      fprintf(stderr, "[prof] %-40s cpu %.3f wall %.3f\n", what,
              double(t1.tv_sec - t0.tv_sec) + 1e-9 * double(t1.tv_nsec - t0.tv_nsec),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count());
  }
};
