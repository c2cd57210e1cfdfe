#pragma once
// Checkpoints, `DIR/checkpoint.h5`: everything a restart needs to continue a run exactly.
//
// The file is a snapshot (Snapshot.hpp layout) of the whole state at full precision: position,
// velocity, specific_volume, pressure, mass, id, material, and /run with the problem text and the
// resolved keys, plus
//
//   /checkpoint/      attributes time, dt (the last step's size), mass0, energy0,
//                     momentum_scale0 (double), step, rhs_evaluations, rejected_steps,
//                     format_version (int64), integrator, snapshot_fields (string);
//                     datasets momentum0 (3 doubles; with mass0 ... the conservation totals at
//                     t = 0), surface_center (3), ode_state (ARKODE's y, exactly: the form's
//                     variables are not the particles', e.g. total energy), history (what the
//                     stepper or form keeps between steps), snapshot_times (double), snapshot_steps, snapshot_particles (int64):
//                     the snapshot series written before it.
//
// Its first 512 bytes are HDF5's user block (which HDF5 tools skip), holding "LPM-CHECKPOINT 1",
// the file's size and the CRC-32 of everything after the block: a reader checks them before it
// hands a byte to HDF5, so a truncated or damaged file is refused with a message, never parsed.
// Written atomically (Snapshot.hpp, AtomicFile.hpp).
#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "io/output/Snapshot.hpp"
#include "particles/Particles.hpp"

namespace lpm {

// What a restart needs besides the particles and the problem.
struct CheckpointState {
  double time = 0.0;
  double dt = 0.0;  // the last step's size (ARKODE's first step after a restart)
  long step = 0;    // steps taken since t = 0
  std::string integrator;                 // "native" | "arkode"
  std::int64_t rhs_evaluations = 0;       // since t = 0
  std::int64_t rejected_steps = 0;        // since t = 0
  double mass0 = 0.0, energy0 = 0.0, momentum_scale0 = 0.0;  // totals at t = 0
  std::array<double, 3> momentum0{};
  std::array<double, 3> surface_center{};  // the centre of DIR/surface.csv's radii
  std::vector<SnapshotRecord> snapshots;  // the series so far, in order
  std::vector<double> ode_state;  // ARKODE: the integrator's state vector (the form's y), exactly
  std::vector<double> history;    // the stepper's or form's history (NativeStepper, Form::history)
};

template <int D>
struct Checkpoint {
  Particles<D> particles;
  CheckpointState state;
  std::string problem_text;
  std::vector<std::pair<std::string, std::string>> scheme_parameters;  // the resolved keys
};

// Writes `file` atomically. Throws std::runtime_error naming the file on failure (nothing left).
template <int D>
void write_checkpoint(const std::filesystem::path& file, const Particles<D>& particles,
                      const CheckpointState& state, const RunMetadata& metadata);

// Reads a checkpoint from its bytes (`name` only for messages). Throws std::runtime_error naming
// `name` and what is wrong for anything that is not a whole, consistent D-dimensional
// checkpoint: a bad user block, size or checksum, a missing or misshapen dataset, non-finite
// values, ids that repeat, a snapshot series out of order.
template <int D>
Checkpoint<D> parse_checkpoint(const std::string& name, std::span<const char> bytes);

// The checkpoint file of an HDF5 image written with a 512-byte user block: the header (magic,
// size, CRC-32 of the image) followed by the image (for write_checkpoint and the fuzz target).
std::vector<char> seal_checkpoint(std::span<const char> hdf5_image);

// Reads `file` (a regular file no larger than the machine's physical memory) and parses it.
template <int D>
Checkpoint<D> read_checkpoint(const std::filesystem::path& file);

}  // namespace lpm
