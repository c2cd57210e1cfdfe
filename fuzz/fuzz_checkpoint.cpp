// libFuzzer target: the checkpoint reader (io/output/Checkpoint.hpp) on arbitrary bytes.
//   fuzz_checkpoint:       the input as a whole file, as `lpm run --restart` reads one: header,
//                          size and CRC-32 checked before HDF5 sees a byte. Must end in a
//                          checkpoint or std::runtime_error; anything else is a bug (CTest).
//   fuzz_checkpoint_hdf5:  the input sealed with a valid header (seal_checkpoint), so HDF5 parses
//                          it: a probe of HDF5 itself, which a damaged file cannot reach through
//                          the checksum (scripts/fuzz.sh --hdf5; its findings are in
//                          docs/reliability.md, not a test: HDF5 1.10.8 crashes and hangs on such
//                          files and is not ours to fix).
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
#ifdef LPM_FUZZ_SEALED
  const std::vector<char> sealed = lpm::seal_checkpoint(raw.size() > 512 ? raw.subspan(512) : raw);
  parse<1>(sealed);
  parse<2>(sealed);
  parse<3>(sealed);
#else
  parse<1>(raw);
  parse<2>(raw);
  parse<3>(raw);
#endif
  return 0;
}
