#pragma once
// Wall seconds per component of a step, so a run summary can show where the cost goes. A clock
// read costs ~20 ns; components are timed per step or per right-hand side, never per particle.
#include <chrono>

namespace lpm {

struct ComponentSeconds {
  double images = 0.0;     // wall mirrors and free-surface ghosts (build and field extension)
  double neighbors = 0.0;  // neighbour search and list filtering
  double operators = 0.0;  // WLS operator fits
  double update = 0.0;     // sweeps, flux updates or the right-hand side's loop
};

// Adds the wall time of its scope to `into`.
class ScopedSeconds {
 public:
  explicit ScopedSeconds(double& into) : into_(into), start_(std::chrono::steady_clock::now()) {}
  ~ScopedSeconds() { into_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  ScopedSeconds(const ScopedSeconds&) = delete;
  ScopedSeconds& operator=(const ScopedSeconds&) = delete;

 private:
  double& into_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace lpm
