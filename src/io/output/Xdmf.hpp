#pragma once
// The XDMF index of a snapshot series, `DIR/snapshots.xmf`: a temporal collection of uniform
// Polyvertex grids, one per snapshot, whose geometry and attributes point into the HDF5 files
// by name relative to the .xmf file. ParaView opens it as a time series of points (with either
// its XDMF or Xdmf3 reader). The Polyvertex topology carries no connectivity: the points are
// the elements, in order, as in other particle codes' XDMF output.
#include <filesystem>
#include <string>
#include <vector>

#include "io/output/Snapshot.hpp"

namespace lpm {

// The XDMF (version 2, read by XDMF 3 readers too) document describing `records` in order.
std::string xdmf_document(const std::vector<SnapshotRecord>& records);

class XdmfSeries {
 public:
  // Describes snapshots written into `directory`; writes nothing until the first add().
  explicit XdmfSeries(std::filesystem::path directory);
  // Continues a series whose first snapshots are `earlier` (a restart), rewriting the index with
  // them alone (the run it continues may have listed later snapshots, which a restart removes).
  XdmfSeries(std::filesystem::path directory, std::vector<SnapshotRecord> earlier);

  // Appends a snapshot and rewrites snapshots.xmf atomically.
  void add(SnapshotRecord record);

  const std::vector<SnapshotRecord>& records() const { return records_; }
  std::filesystem::path path() const { return directory_ / "snapshots.xmf"; }

 private:
  std::filesystem::path directory_;
  std::vector<SnapshotRecord> records_;
};

}  // namespace lpm
