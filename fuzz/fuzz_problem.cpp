// libFuzzer target: the problem-file reader (TOML parse, every key's type and range checks) and
// the memory estimate that `check` and `run` make before building anything. Any input must end
// in a valid problem or a ConfigError (exit 2 in lpm); anything else (another exception, a crash,
// a sanitizer report, a hang) is a bug. Built by scripts/fuzz.sh.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <exception>
#include <string>

#include "app/Run.hpp"
#include "io/config/ProblemConfig.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const lpm::ProblemSpec spec = lpm::read_problem_text("fuzz.toml", text, {});
    lpm::memory_estimate(spec, 1e12);
  } catch (const lpm::ConfigError&) {
    return 0;  // bad input, reported
  } catch (const std::exception& e) {
    std::fprintf(stderr, "not a ConfigError: %s\n", e.what());
    std::abort();
  }
  return 0;
}
