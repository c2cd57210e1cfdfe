// The flux form's reused candidate lists (PairSearch in scheme/PairwiseFlux.hpp): along a run of
// moving particles whose spacings change, with wall mirrors and periodic sides, the lists filtered
// from the kept ones are the lists of a new search at every step, index for index, and they are
// searched again when particles have moved too far or one lies beyond a wall.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "boundary/Images.hpp"
#include "scheme/PairwiseFlux.hpp"
#include "../support/NeighborLists.hpp"

using namespace lpm;
using lpm::test::first_difference;

namespace {

// Jittered lattice particles in the unit box with spacing h0.
template <int D>
Particles<D> jittered(double h0, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  Particles<D> p;
  const int per_axis = static_cast<int>(std::round(1.0 / h0));
  int total = 1;
  for (int k = 0; k < D; ++k) total *= per_axis;
  for (int c = 0; c < total; ++c) {
    Vec<D> x;
    int rest = c;
    for (int k = 0; k < D; ++k) {
      x[k] = ((rest % per_axis) + 0.5 + jitter(rng)) * h0;
      rest /= per_axis;
    }
    p.push_back(x, Vec<D>::Zero(), 1.0, 1.0, std::pow(h0, D), c, 0);
  }
  return p;
}

// Both searches of a test on the same sources, in the unit box (axes with periodic[k] periodic,
// walls on the others): `reused` with a skin, `fresh` searching every step.
template <int D>
struct TwoSearches {
  Box<D> box;
  BoundaryKinds<D> boundary;
  double support = 2.6;
  PairSearch<D> fresh, reused;
  BoundaryImages<D> mirrors;
  std::vector<Vec<D>> sources;
  std::vector<double> h;
  NeighborList want, got;

  TwoSearches(std::array<bool, D> periodic, double skin) {
    for (int k = 0; k < D; ++k) {
      box.lo[k] = 0.0;
      box.hi[k] = 1.0;
      box.periodic[k] = periodic[k];
      const BoundaryKind kind = periodic[k] ? BoundaryKind::Periodic : BoundaryKind::Wall;
      boundary[k] = {kind, kind};
    }
    reused.skin = skin;
  }

  // Both lists at p (spacings (m V)^(1/D); radius support * the largest, capped by the box, unless
  // given), the reused one required equal to the new search's.
  void step(const Particles<D>& p, double radius = 0.0) {
    h.resize(p.size());
    double h_max = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      h[i] = std::pow(p.m[i] * p.V[i], 1.0 / D);
      h_max = std::max(h_max, h[i]);
    }
    if (!(radius > 0.0)) radius = std::min(support * h_max, box.largest_search_radius());
    pairwise_images<D>(p, box, boundary, radius, mirrors);
    source_positions<D>(p.x, mirrors, sources);
    pairwise_candidates<D>(sources, p.size(), mirrors, h, support, radius, box, boundary, fresh, want);
    pairwise_candidates<D>(sources, p.size(), mirrors, h, support, radius, box, boundary, reused, got);
    INFO("D = " << D << ", " << mirrors.size() << " mirrors");
    REQUIRE(first_difference(got, want) == "");
  }
};

}  // namespace

TEMPLATE_TEST_CASE_SIG("reused pair lists are the lists of a new search at every step", "[pairwise]", ((int D), D), 2,
                       3) {
  std::mt19937_64 rng(11);
  const double h0 = D == 2 ? 1.0 / 24 : 1.0 / 10;
  Particles<D> p = jittered<D>(h0, rng);
  std::array<bool, D> periodic{};
  periodic[1] = true;  // axis 1 periodic, the others walls
  TwoSearches<D> s(periodic, 0.3);
  // A swirl plus a compression towards the centre and a random part, so that spacings shrink and
  // grow and pairs come into and out of range; steps of about 0.03 h0 at the fastest particle.
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<Vec<D>> drift(p.size());
  for (auto& v : drift)
    for (int k = 0; k < D; ++k) v[k] = 0.3 * noise(rng);
  for (int step = 0; step < 60; ++step) {
    INFO("step " << step);
    s.step(p);
    // Move: every particle by its drift and a swirl about the centre, volumes by a smooth factor.
    const double dt = 0.03 * h0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      Vec<D> v = drift[i];
      v[0] += -(p.x[i][D - 1] - 0.5);
      v[D - 1] += p.x[i][0] - 0.5;
      p.x[i] += dt * v;
      for (int k = 0; k < D; ++k)
        if (!s.box.periodic[k]) p.x[i][k] = std::clamp(p.x[i][k], 1e-3 * h0, 1.0 - 1e-3 * h0);
      p.x[i] = s.box.wrap(p.x[i]);
      p.V[i] *= 1.0 + 0.02 * std::sin(7.0 * p.x[i][0] + step);
    }
  }
  // Both paths were taken: lists kept over several steps and searched again when moved too far.
  CHECK(s.reused.reuses >= 20);
  CHECK(s.reused.searches >= 3);
  CHECK(s.fresh.searches == 60);
  // A particle beyond a wall: its row may miss mirrors (|x_i - R x_s| < |x_i - x_s| there), so the
  // lists are searched again.
  const std::int64_t searches = s.reused.searches;
  p.x[0][0] = -0.1 * h0;
  s.step(p, s.support * h0);
  CHECK(s.reused.searches == searches + 1);
}

TEMPLATE_TEST_CASE_SIG("pair lists: only relative motion uses up the skin, and a skin that cannot pay is not used",
                       "[pairwise]", ((int D), D), 2, 3) {
  std::mt19937_64 rng(5);
  const double h0 = D == 2 ? 1.0 / 24 : 1.0 / 10;
  Particles<D> p = jittered<D>(h0, rng);
  std::array<bool, D> periodic;
  periodic.fill(true);
  SECTION("a block moving as one, 0.7 h0 per step (the absolute bound would search every step)") {
    TwoSearches<D> s(periodic, 0.2);
    std::uniform_real_distribution<double> wobble(-1.0, 1.0);
    Vec<D> v = Vec<D>::Zero();
    v[0] = 0.7 * h0;
    v[D - 1] = 0.3 * h0;
    for (int step = 0; step < 30; ++step) {
      s.step(p);
      for (std::size_t i = 0; i < p.size(); ++i) {
        p.x[i] += v;
        p.x[i][0] += 1e-3 * h0 * wobble(rng);  // a little relative motion
        p.x[i] = s.box.wrap(p.x[i]);
      }
    }
    // The first search has no motion to judge by: 2D takes the skin, 3D searches within the radii
    // alone until two steps tell the motion and its growth.
    CHECK(s.reused.searches == (D == 2 ? 1 : 3));
    CHECK(s.reused.reuses == (D == 2 ? 29 : 27));
  }
  SECTION("spacings that grow 30 % per step: no skin, as at skin 0") {
    TwoSearches<D> s(periodic, 0.2);
    for (int step = 0; step < 3; ++step) {
      s.step(p);
      for (std::size_t i = 0; i < p.size(); ++i) p.V[i] *= std::pow(1.3, D);
      // Every list is searched anew and, after the first (2D: with the skin), within the radii
      // alone (nothing kept for reuse).
      if (step > 0 || D == 3) CHECK(s.reused.x_ref.empty());
    }
    CHECK(s.reused.searches == 3);
    CHECK(s.reused.reuses == 0);
  }
}
