#pragma once
// A problem kind: what `fluid.initial.kind` names in a problem file. Each kind is one file in this
// folder that reads its own keys (with their doc strings), gives the initial state at a point and,
// if it has one, its exact solution; Registry.cpp lists it once. Nothing outside this folder
// knows a kind by name.
//
// A kind derives from KindBase<Self> and writes, as templates over the dimension D:
//   template <int D> InitialState<D> state_at(const Vec<D>& x) const;                           required
//   template <int D> std::optional<ReferenceSolution<D>> exact_at(const ReferenceInput<D>&) const;  optional
//   template <int D> void finish_at(Particles<D>&, std::size_t first, const std::string&) const;   optional
// and may override the plain virtual functions below (lattice_split, radial_center).
#include <array>
#include <cmath>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include "eos/Eos.hpp"
#include "geometry/Box.hpp"
#include "geometry/ShapeSpec.hpp"
#include "geometry/Vec.hpp"
#include "particles/Particles.hpp"
#include "reference/Solution.hpp"
#include "scene/Lattice.hpp"

namespace lpm {

// What a kind's keys are read against.
struct KindInput {
  int dimension = 1;
  int geometry_alpha = 0;  // 0 planar; 1, 2: radial (x = r, dimension 1)
  Eos eos;                 // the fluid's
  const ShapeSpec* geometry = nullptr;  // the fluid's (read before its initial state; valid during read only)
  bool free_surface = false;            // boundary.free_surface
  double vacuum_pressure = 0.0;         // boundary.vacuum_pressure
};

// What a kind's exact solution sees of the problem.
template <int D>
struct ReferenceInput {
  double t = 0.0;
  Eos eos;                    // the fluid's
  Box<D> box;                 // the domain, periodic sides marked
  ShapeSpec geometry;         // the fluid's
  int geometry_alpha = 0;
  bool free_surface = false;  // some side of the box is a free surface
  double vacuum_pressure = 0.0;
  bool exact_requested = false;  // reference.kind = "exact" (else "auto")
};

// Two lattices for one fluid: the kind's initial state has a discontinuity across which equal
// particle masses need different spacings (scene/Setup.cpp builds them).
struct LatticeSplit {
  double density_ratio = 1.0;        // left over right: the right lattice's spacing is h ratio^(1/D)
  std::array<double, 3> normal{};     // unit normal of the discontinuity plane normal . x = position
  double position = 0.0;
  double period = 0.0;  // > 0: the profile repeats along the normal with this period
  int axis = 0;         // the normal's axis when it is one (normal[axis] == 1)
  // Whether x lies on the right side of the (nearest) discontinuity plane.
  template <int D>
  bool right_side(const Vec<D>& x) const {
    double d = -position;
    for (int k = 0; k < D; ++k) d += normal[k] * x[k];
    if (period > 0) d -= period * std::floor(d / period + 0.5);
    return d >= 0.0;
  }
};

class ProblemKind {
 public:
  virtual ~ProblemKind() = default;
  virtual InitialState<1> state(const Vec<1>& x) const = 0;
  virtual InitialState<2> state(const Vec<2>& x) const = 0;
  virtual InitialState<3> state(const Vec<3>& x) const = 0;
  // The exact solution at input.t, or nullopt where the kind has none for this problem.
  virtual std::optional<ReferenceSolution<1>> exact(const ReferenceInput<1>& input) const = 0;
  virtual std::optional<ReferenceSolution<2>> exact(const ReferenceInput<2>& input) const = 0;
  virtual std::optional<ReferenceSolution<3>> exact(const ReferenceInput<3>& input) const = 0;
  // After the fluid's particles [first, size) are filled from state(): a change that needs them
  // all (Sedov deposits its energy over their volumes). `where` names the kind's section for
  // errors ("file: fluid.0.initial").
  virtual void finish(Particles<1>& p, std::size_t first, const std::string& where) const = 0;
  virtual void finish(Particles<2>& p, std::size_t first, const std::string& where) const = 0;
  virtual void finish(Particles<3>& p, std::size_t first, const std::string& where) const = 0;
  virtual std::optional<LatticeSplit> lattice_split() const { return std::nullopt; }
  // The point the initial state is radially symmetric about, for the radial grid reference of
  // 2D/3D problems; nullopt when it is not symmetric.
  virtual std::optional<std::array<double, 3>> radial_center() const { return std::nullopt; }
};

template <class Self>
class KindBase : public ProblemKind {
 public:
  InitialState<1> state(const Vec<1>& x) const final { return self().template state_at<1>(x); }
  InitialState<2> state(const Vec<2>& x) const final { return self().template state_at<2>(x); }
  InitialState<3> state(const Vec<3>& x) const final { return self().template state_at<3>(x); }
  std::optional<ReferenceSolution<1>> exact(const ReferenceInput<1>& in) const final { return exact_of<1>(in); }
  std::optional<ReferenceSolution<2>> exact(const ReferenceInput<2>& in) const final { return exact_of<2>(in); }
  std::optional<ReferenceSolution<3>> exact(const ReferenceInput<3>& in) const final { return exact_of<3>(in); }
  void finish(Particles<1>& p, std::size_t first, const std::string& w) const final { finish_of<1>(p, first, w); }
  void finish(Particles<2>& p, std::size_t first, const std::string& w) const final { finish_of<2>(p, first, w); }
  void finish(Particles<3>& p, std::size_t first, const std::string& w) const final { finish_of<3>(p, first, w); }

 private:
  const Self& self() const { return static_cast<const Self&>(*this); }
  template <int D>
  std::optional<ReferenceSolution<D>> exact_of(const ReferenceInput<D>& in) const {
    if constexpr (requires(const Self& s) { s.template exact_at<D>(in); })
      return self().template exact_at<D>(in);
    else
      return std::nullopt;
  }
  template <int D>
  void finish_of(Particles<D>& p, std::size_t first, const std::string& where) const {
    if constexpr (requires(const Self& s) { s.template finish_at<D>(p, first, where); })
      self().template finish_at<D>(p, first, where);
  }
};

}  // namespace lpm
