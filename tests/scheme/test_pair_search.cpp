// The flux form's reused candidate lists (PairSearch in scheme/PairwiseFlux.hpp): along a run of
// moving particles whose spacings change, with wall mirrors and periodic sides, the lists filtered
// from the kept ones are the lists of a new search at every step, index for index, and they are
// searched again when particles have moved too far or one lies beyond a wall.
#include <catch2/catch.hpp>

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

}  // namespace

TEMPLATE_TEST_CASE_SIG("reused pair lists are the lists of a new search at every step", "[pairwise]", ((int D), D), 2,
                       3) {
  std::mt19937_64 rng(11);
  const double h0 = D == 2 ? 1.0 / 24 : 1.0 / 10, support = 2.6;
  Particles<D> p = jittered<D>(h0, rng);
  Box<D> box;
  BoundaryKinds<D> boundary;
  for (int k = 0; k < D; ++k) {
    box.lo[k] = 0.0;
    box.hi[k] = 1.0;
    box.periodic[k] = k == 1;  // axis 1 periodic, the others walls
    boundary[k] = {box.periodic[k] ? BoundaryKind::Periodic : BoundaryKind::Wall,
                   box.periodic[k] ? BoundaryKind::Periodic : BoundaryKind::Wall};
  }
  // A swirl plus a compression towards the centre and a random part, so that spacings shrink and
  // grow and pairs come into and out of range; steps of about 0.03 h0 at the fastest particle.
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<Vec<D>> drift(p.size());
  for (auto& v : drift)
    for (int k = 0; k < D; ++k) v[k] = 0.3 * noise(rng);
  PairSearch<D> fresh, reused;
  reused.skin = 0.3;
  BoundaryImages<D> mirrors;
  std::vector<Vec<D>> sources;
  std::vector<double> h(p.size());
  NeighborList want, got;
  for (int step = 0; step < 60; ++step) {
    double h_max = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      h[i] = std::pow(p.m[i] * p.V[i], 1.0 / D);
      h_max = std::max(h_max, h[i]);
    }
    const double radius = std::min(support * h_max, box.largest_search_radius());
    pairwise_images<D>(p, box, boundary, radius, mirrors);
    source_positions<D>(p.x, mirrors, sources);
    pairwise_candidates<D>(sources, p.size(), mirrors, h, support, radius, box, boundary, fresh, want);
    pairwise_candidates<D>(sources, p.size(), mirrors, h, support, radius, box, boundary, reused, got);
    INFO("D = " << D << ", step " << step << ", " << mirrors.size() << " mirrors");
    REQUIRE(first_difference(got, want) == "");
    // Move: every particle by its drift and a swirl about the centre, volumes by a smooth factor.
    const double dt = 0.03 * h0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      Vec<D> v = drift[i];
      v[0] += -(p.x[i][D - 1] - 0.5);
      v[D - 1] += p.x[i][0] - 0.5;
      p.x[i] += dt * v;
      for (int k = 0; k < D; ++k)
        if (!box.periodic[k]) p.x[i][k] = std::clamp(p.x[i][k], 1e-3 * h0, 1.0 - 1e-3 * h0);
      p.x[i] = box.wrap(p.x[i]);
      p.V[i] *= 1.0 + 0.02 * std::sin(7.0 * p.x[i][0] + step);
    }
  }
  // Both paths were taken: lists kept over several steps and searched again when moved too far.
  CHECK(reused.reuses >= 20);
  CHECK(reused.searches >= 3);
  CHECK(fresh.searches == 60);
  // A particle beyond a wall: its row may miss mirrors (|x_i - R x_s| < |x_i - x_s| there), so the
  // lists are searched again.
  const std::int64_t searches = reused.searches;
  p.x[0][0] = -0.1 * h0;
  pairwise_images<D>(p, box, boundary, support * h0, mirrors);
  source_positions<D>(p.x, mirrors, sources);
  pairwise_candidates<D>(sources, p.size(), mirrors, h, support, support * h0, box, boundary, reused, got);
  pairwise_candidates<D>(sources, p.size(), mirrors, h, support, support * h0, box, boundary, fresh, want);
  CHECK(reused.searches == searches + 1);
  CHECK(first_difference(got, want) == "");
}

TEMPLATE_TEST_CASE_SIG("pair lists: only relative motion uses up the skin, and a skin that cannot pay is not used",
                       "[pairwise]", ((int D), D), 2, 3) {
  std::mt19937_64 rng(5);
  const double h0 = D == 2 ? 1.0 / 24 : 1.0 / 10, support = 2.6;
  Particles<D> p = jittered<D>(h0, rng);
  Box<D> box;
  BoundaryKinds<D> boundary;
  for (int k = 0; k < D; ++k) {
    box.lo[k] = 0.0;
    box.hi[k] = 1.0;
    box.periodic[k] = true;
    boundary[k] = {BoundaryKind::Periodic, BoundaryKind::Periodic};
  }
  BoundaryImages<D> mirrors;
  std::vector<Vec<D>> sources;
  std::vector<double> h(p.size());
  NeighborList want, got;
  auto step_lists = [&](PairSearch<D>& fresh, PairSearch<D>& reused) {
    double h_max = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      h[i] = std::pow(p.m[i] * p.V[i], 1.0 / D);
      h_max = std::max(h_max, h[i]);
    }
    const double radius = std::min(support * h_max, box.largest_search_radius());
    source_positions<D>(p.x, mirrors, sources);
    pairwise_candidates<D>(sources, p.size(), mirrors, h, support, radius, box, boundary, fresh, want);
    pairwise_candidates<D>(sources, p.size(), mirrors, h, support, radius, box, boundary, reused, got);
    REQUIRE(first_difference(got, want) == "");
  };
  SECTION("a block moving as one, 0.7 h0 per step (the absolute bound would search every step)") {
    PairSearch<D> fresh, reused;
    reused.skin = 0.2;
    std::uniform_real_distribution<double> wobble(-1.0, 1.0);
    Vec<D> v = Vec<D>::Zero();
    v[0] = 0.7 * h0;
    v[D - 1] = 0.3 * h0;
    for (int step = 0; step < 30; ++step) {
      step_lists(fresh, reused);
      for (std::size_t i = 0; i < p.size(); ++i) {
        p.x[i] += v;
        p.x[i][0] += 1e-3 * h0 * wobble(rng);  // a little relative motion
        p.x[i] = box.wrap(p.x[i]);
      }
    }
    // The first search has no motion to judge by: 2D takes the skin, 3D searches within the radii
    // alone until two steps tell the motion and its growth.
    CHECK(reused.searches == (D == 2 ? 1 : 3));
    CHECK(reused.reuses == (D == 2 ? 29 : 27));
  }
  SECTION("spacings that grow 30 % per step: no skin, as at skin 0") {
    PairSearch<D> fresh, reused;
    reused.skin = 0.2;
    for (int step = 0; step < 3; ++step) {
      step_lists(fresh, reused);
      for (std::size_t i = 0; i < p.size(); ++i) p.V[i] *= std::pow(1.3, D);
      // Every list is searched anew and, after the first (2D: with the skin), within the radii
      // alone (nothing kept for reuse).
      if (step > 0 || D == 3) CHECK(reused.x_ref.empty());
    }
    CHECK(reused.searches == 3);
    CHECK(reused.reuses == 0);
  }
}
