#include "app/Stop.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <csignal>

#include "io/output/AtomicFile.hpp"

namespace lpm {

namespace {

volatile std::sig_atomic_t stop_signal = 0;

extern "C" void on_stop_signal(int sig) {
  if (stop_signal != 0) {
    remove_registered_temporary();
    ::_exit(128 + sig);
  }
  stop_signal = sig;
}

}  // namespace

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: a blocking write returns and the loop sees the request
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

StopConditions::StopConditions(const std::filesystem::path& dir, double wall_seconds)
    : stop_file_(dir / "stop"), wall_seconds_(wall_seconds), start_(std::chrono::steady_clock::now()),
      last_file_check_(start_) {}

std::optional<std::string> StopConditions::reason() {
  if (const int sig = stop_signal; sig != 0) return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal";
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (wall_seconds_ > 0.0 && elapsed >= wall_seconds_) return fmt::format("the wall time of {:g} s", wall_seconds_);
  if (std::chrono::duration<double>(now - last_file_check_).count() >= 0.2) {
    last_file_check_ = now;
    std::error_code ec;
    if (std::filesystem::exists(stop_file_, ec)) return fmt::format("the stop file {}", stop_file_.string());
  }
  return std::nullopt;
}

}  // namespace lpm
