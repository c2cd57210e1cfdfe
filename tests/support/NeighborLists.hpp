#pragma once
// Comparing neighbour lists in tests.
#include <algorithm>
#include <sstream>
#include <string>

#include "neighbors/NeighborList.hpp"

namespace lpm::test {

// Empty when identical, else where the first difference is.
inline std::string first_difference(const NeighborList& got, const NeighborList& want) {
  if (got.size() != want.size()) return "sizes " + std::to_string(got.size()) + " vs " + std::to_string(want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    const auto g = got.of(i);
    const auto w = want.of(i);
    if (!std::equal(g.begin(), g.end(), w.begin(), w.end())) {
      std::ostringstream s;
      s << "query " << i << ": got";
      for (auto j : g) s << ' ' << j;
      s << "; want";
      for (auto j : w) s << ' ' << j;
      return s.str();
    }
  }
  return {};
}

}  // namespace lpm::test
