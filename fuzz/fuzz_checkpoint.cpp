// libFuzzer target: the checkpoint reader (io/output/Checkpoint.hpp) on arbitrary bytes, in two
// ways: the input as a whole file (header, size and CRC-32 checks first), and the input sealed
// with a valid header (seal_checkpoint), which hands it to HDF5 and our own checks of what HDF5
// reads. Either must end in a checkpoint or std::runtime_error; anything else is a bug.
// Built by scripts/fuzz.sh.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <span>
#include <stdexcept>
#include <vector>

#include "io/output/Checkpoint.hpp"

namespace {

template <int D>
void parse(std::span<const char> bytes) {
  try {
    lpm::parse_checkpoint<D>("fuzz.h5", bytes);
  } catch (const std::runtime_error&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "not a runtime_error: %s\n", e.what());
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const char> raw(reinterpret_cast<const char*>(data), size);
  parse<2>(raw);
  const std::vector<char> sealed = lpm::seal_checkpoint(raw.size() > 512 ? raw.subspan(512) : raw);
  parse<1>(sealed);
  parse<2>(sealed);
  parse<3>(sealed);
  return 0;
}
