#pragma once
// The conservative form of the LP scheme in 2D and 3D: fluxes between pairs of neighbouring
// particles, for flows with shocks (the multi-D counterpart of scheme/Conservative1D.hpp).
//
// Why: the particle form does not conserve mass, momentum and energy across a shock (see
// Conservative1D.hpp), and in 2D it collapses on Sod and Noh: particles of one row overtake
// behind the shock. Here every particle is a Lagrangian cell of fixed mass m and volume m V,
// and each pair (i, j) of neighbours exchanges volume, momentum and energy through an
// effective face whose area vector is antisymmetric, A_ij = -A_ji, so the exchanges cancel in
// the sums.
//
// Faces from the WLS gradient (as in Hopkins' meshless finite mass method, MNRAS 450, 2015):
// the first-order central WLS fit of particle i over its neighbours with weights w_ij gives
//   grad f_i = E_i^-1 sum_j w_ij d_ij (f_j - f_i),   E_i = sum_j w_ij d_ij d_ij^T,  d_ij = x_j - x_i,
// and the face between i and j is
//   A_ij = w_ij (Vol_i E_i^-1 + Vol_j E_j^-1) d_ij,   Vol = m V,
// which is 1 (a unit face) between neighbours of a uniform 1D lattice when only nearest
// neighbours count, and sums to zero over the neighbours of a particle of any uniform lattice.
// w_ij = Wendland C2 of |d_ij| / R_ij with R_ij = support (h_i + h_j) / 2, h = (m V)^(1/D): it
// vanishes smoothly at R_ij, so faces do not jump when particles move in and out of range.
//
// Along n = A_ij / |A_ij| each face solves the Lagrangian Riemann problem of Conservative1D.hpp
// between the two particles' states (normal velocity u . n); with the star state (u*, P*):
//   d(m V)_i/dt = sum_j |A_ij| u*_ij,   m du_i/dt = -sum_j A_ij P*_ij,   m dE_i/dt = -sum_j |A_ij| P*_ij u*_ij.
// Particles move with their velocity corrected by their faces: the face-weighted mean of
//   u_i + (u*_ij - u_i . n_ij) n_ij,
// which is the 1D form's rule (the mean of the two face velocities) on a 1D lattice and u_i in a
// uniform flow. Moving with u_i alone let particles overtake their neighbours in Sedov's blast
// and raised Noh's error (docs/design.md, "Particle motion").
//
// Boundaries. Walls: the fluid is mirrored across them (boundary/Images.hpp); mirrors take part
// in the fits and get faces with the particles near the wall, with the mirrored state (normal
// velocity negated), but are not state: the wall's reaction is what their faces exchange.
// Elsewhere the faces of a particle need not close: their sum leaves the open face
// B_i = -sum_j A_ij, the fluid's boundary at free surfaces and outflow sides, and elsewhere the
// fits' zeroth-order error: where mirrors do not continue the arrangement (a lattice that does not
// fit the box), inside an irregular arrangement (zero on a lattice) and where the volumes vary.
// Near free surfaces (the surface particles of boundary/FreeSurface.hpp and those up to two pairs
// away: B reaches that far, a face uses both particles' fits) and within two radii of an outflow
// side, the open face moves with the particle, d(m V)_i/dt += B_i . u_i, so that a uniform
// translation changes no volume (without it particles behind a receding surface were crushed),
// and carries the vacuum pressure (free surface) or the particle's own (outflow). Elsewhere B_i
// stays open, which is what keeps the form conservative: closing it everywhere moved Sod's P*,
// and closing it near walls with the particle's own state made Sod 2D unstable (docs/design.md,
// "Open faces").
//
// Second order: the face states are reconstructed from particle i towards the midpoint of the
// pair, with slopes limited along the pair in the characteristic variables of i (w0 = P + K V,
// w+- = P +- Z u.n, as Conservative1D.hpp): the two estimates of the jump across the pair are
// the one from the WLS gradient, 2 grad f_i . d_ij - (f_j - f_i) (the backward difference on a
// 1D lattice), and f_j - f_i itself. With nearest neighbours only, on a uniform 1D lattice,
// these are the slopes of Conservative1D's MUSCL scheme (which steps by Hancock instead).
// Time: SSP-RK2 (Heun) with the faces rebuilt at the stage's positions, so the geometry is
// second order in time too; or, with PairStep::Hancock, one stage at a half-step predictor (see
// pairwise_flux_step). First order: face states are the particle states, forward Euler.
//
// Known weakness: A_ij shrinks with |d_ij|, and with m V advanced by the fluxes (not measured
// from positions) nothing resists two particles that drift together: in long shear flows and
// behind strong shocks pairs clump until one is crushed. The Yee vortex and Sedov fail this way
// (kernel volumes, below, let Sedov run); the failures and the remedies tried without success:
// docs/design.md, "Known weakness: pairs that drift together".
//
// Shear dissipation (PairwiseOptions::shear_dissipation = alpha): the Riemann problem along n
// exchanges no tangential momentum, so a grid-scale shear, the tangential velocity alternating
// from one column of particles to the next, costs nothing, and behind Sod's contact the faces
// amplified it from round-off (docs/design.md, "Shear dissipation"). With alpha > 0 each face
// also carries the tangential force alpha Z |A| [u_t] / 2 (Z the mean impedance rho c, [u_t]
// the tangential jump between the two sides' velocities reconstructed to the midpoint with their
// unlimited WLS gradients, so O(h^2) in smooth shear) and its work at the mean tangential
// velocity, so energy stays conserved (the force damps the reconstructed jump; that the pair's
// kinetic energy falls is not guaranteed where it and the particles' own jump differ in sign).
// Off by default: it raises Sod 2D's L1 rho orders but trades density for velocity on the Gresho
// vortex (same section).
//
// Kernel volumes (PairwiseOptions::kernel_volumes): V_i = c_i / (m_i omega_i), omega_i the
// Wendland sum over the pairs (radius R_ij) and i itself at the positions, c_i = m V omega at
// the first step (the initial state is kept exactly; this needs the particle order to stay
// fixed during a run, as it does). Pairs driven together raise their density and pressure, so
// the volume cannot collapse; mass, momentum and energy stay conserved, the total volume does
// not. Sedov then runs and converges. Blast shells still bring pairs to close range, where a
// time step from the pair's distance collapses: with kernel volumes a close pair is not
// singular, so its time step uses the pair's mean spacing. (Runs, and the per-step ratio of
// kernel sums that was tried instead: docs/design.md, "Kernel volumes".)
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "boundary/Images.hpp"
#include "eos/Eos.hpp"
#include "geometry/Box.hpp"
#include "geometry/KeyDoc.hpp"
#include "geometry/NoInitVector.hpp"
#include "neighbors/NeighborList.hpp"
#include "neighbors/NeighborSearch.hpp"
#include "particles/Particles.hpp"
#include "scheme/Conservative1D.hpp"
#include "scheme/Upwind.hpp"

namespace lpm {

// How long a pair's CFL bound takes its length (time.pair_cfl).
enum class PairCfl {
  Distance,  // |d_ij| (with kernel volumes max(|d_ij|, (h_i + h_j) / 2))
  Spacing,   // max(|d_ij|, (h_i + h_j) / 2), and no pair closes by more than cfl |d_ij| in a step
};

// How the native step advances the flux form in time (time.pair_step).
enum class PairStep {
  SspRk2,   // Heun: two stages, faces rebuilt at the second stage's positions
  Hancock,  // one stage: the rates at a half-step predictor (see pairwise_flux_step)
};

// Problem-file names (time.pair_cfl, time.pair_step) and their maps; std::invalid_argument for
// an unknown name.
const std::vector<std::string>& pair_cfl_names();  // "distance", "spacing"
PairCfl pair_cfl_from_name(std::string_view name);
const char* pair_cfl_name(PairCfl);
const std::vector<std::string>& pair_step_names();  // "ssp_rk2", "hancock"
PairStep pair_step_from_name(std::string_view name);
const char* pair_step_name(PairStep);
inline constexpr KeyDoc kPairCflKey{
    "pair_cfl",
    "Conservative form, 2D/3D: the length of each neighbour pair's CFL bound: distance |d_ij|, or spacing "
    "max(|d_ij|, (h_i + h_j) / 2) with no pair closing by more than cfl |d_ij| in a step (fewer steps where "
    "lattices of different spacings meet; errors change, docs/performance.md). Ignored elsewhere."};
inline constexpr KeyDoc kPairStepKey{
    "pair_step",
    "Conservative form, 2D/3D, native stepper: the time scheme of the pairwise fluxes: ssp_rk2 (two stages, "
    "faces rebuilt at the second), or hancock (one stage at a limited half-step predictor: fewer face "
    "evaluations, errors change, docs/performance.md). Ignored elsewhere."};

// The support radius R_ij / ((h_i + h_j) / 2) when none is given (scheme.support's default in 2D
// and 3D: time/NativeStepper.hpp, default_native_support).
inline constexpr double kPairwiseDefaultSupport = 2.6;

struct PairwiseOptions {
  ConservativeOrder order = ConservativeOrder::Limited;
  Limiter limiter = Limiter::VanLeer;
  double support = kPairwiseDefaultSupport;  // R_ij in units of the pair's mean spacing
  double vacuum_pressure = 0.0;  // pressure of free-surface faces
  bool kernel_volumes = false;   // V from the kernel sums of the positions instead of the volume fluxes
  double shear_dissipation = 0.0;  // alpha of the tangential face force (see above); 0: none
  double neighbor_skin = 0.0;      // f of the reused candidate lists (PairSearch); 0: searched every step
  bool surface_closure = false;    // close the faces of the particles inside a free surface (see the .cpp)
  PairCfl cfl_length = PairCfl::Distance;  // the pairs' CFL length (pairwise_stable_dt)
  PairStep step = PairStep::SspRk2;        // the native step's time scheme (pairwise_flux_step)
};

// The keys of shear_dissipation, neighbor_skin and surface_closure (scheme.*).
inline constexpr KeyDoc kShearDissipationKey{
    "shear_dissipation",
    "Conservative form, 2D/3D: alpha of the tangential face force alpha Z |A| [u_t] / 2 that damps "
    "grid-scale shear (0: none)."};
inline constexpr KeyDoc kNeighborSkinKey{
    "neighbor_skin",
    "Conservative form, 2D/3D: the candidate lists are searched within (1 + skin) times each particle's radius "
    "and reused, filtered exactly, until a particle may have moved into reach (the same candidates as a search "
    "every step). The skin is used only where the last step's motion says the lists would be reused (once in "
    "2D, twice in 3D); 0: search every step."};
inline constexpr KeyDoc kSurfaceClosureKey{
    "surface_closure",
    "Conservative form, 2D/3D: correct the faces of the particles one and two pairs inside a free surface so "
    "that they close, moving their open faces to the surface particles (antisymmetric: conservation kept). "
    "Ignored by the particle form and in 1D, so that a file that sets it can switch forms by --set."};

// The face between particles lo < hi (hi may be a mirror) at a stage, kept for both sides.
template <int D>
struct PairFace {
  Vec<D> A;       // area vector from lo to hi; zero: no face (zero weight or area)
  FaceFlux flux;  // velocities along A
};
// Its tangential force with shear dissipation.
template <int D>
struct PairShear {
  Vec<D> force;  // on lo (on hi: its negative)
  double work;   // force . (tangential velocity of the face): its work on lo
};

template <int D>
struct PairwiseScratch {
  using Matrix = Eigen::Matrix<double, D, D>;
  NeighborList pairs;        // neighbours within R_ij at the step's start (symmetric, rows by index)
  RowBuildScratch rows;      // fill_rows' buffers for `pairs`
  // Per position in `pairs`: its face in `faces`, numbered in the rows of the lower particle;
  // -1 for a pair that only the higher particle lists (then computed from that side).
  std::vector<Index> face_of;
  std::size_t face_count = 0;
  // At the stage; written in full (every stored face's A, and the flux of each with area) before read.
  NoInitVector<PairFace<D>> faces;
  NoInitVector<double> weights;  // w_ij at the stage, per position in `pairs`
  std::vector<PairShear<D>> shears;  // with shear dissipation only: of `faces`
  std::vector<double> h;     // local spacing at the step's start
  std::vector<Matrix> E_inv; // E_i^-1 at the stage's positions
  std::vector<Vec<D>> grad_V, grad_P;
  std::vector<double> K, Z, impedance;  // bulk modulus K, sqrt(K) and rho c at the stage
  std::vector<Matrix> grad_u;  // row k: grad of u_k
  std::vector<double> rate_vol, rate_E;
  std::vector<Vec<D>> rate_mom;
  // Empty, or per particle: nonzero where the faces are reconstructed at first order whatever the
  // order asked (the positivity fallback of forms/pairwise/PairwiseForm.hpp).
  std::vector<std::uint8_t> first_order;
  // Particle velocity with its faces' normal velocities (see above): at the stage, at the step's start.
  std::vector<Vec<D>> motion, w0;
  std::vector<Vec<D>> mirror_x;  // mirror positions at the stage
  std::vector<std::uint8_t> near_surface;  // 0: no; 1: a surface particle; 2, 3: one or two pairs away
  // The surface closure's band (near_surface 2, 3), each particle's slot in it (-1: none), the
  // band's open faces, the solution g and the diagonal of its system.
  std::vector<Index> band, band_slot;
  std::vector<Vec<D>> band_open, band_g;
  std::vector<double> band_diagonal, band_weight;
  std::vector<Index> band_row, band_col;  // the band's pairs within the closure: rows of (slot, weight)
  std::vector<Vec<D>> x0, u0, u1;  // positions and velocities at the step's start, velocities at the stage's
  std::vector<double> V0, P0, V1, P1;
  std::vector<double> omega;         // kernel sums at the stage's new positions
  std::vector<double> kernel_scale;  // m V omega of each particle at the first step
  std::vector<std::int64_t> kernel_ids;  // the particles' ids then
  std::vector<Vec<D>> x_new, mirror_new;  // positions the stage moves to, with the mirrors
  std::vector<Vec<D>> u_half;             // PairStep::Hancock: the predicted velocities at the half step
  std::vector<double> V_half, P_half;     // and volumes and pressures
};

// The pieces of a step, shared by pairwise_flux_step (with NativeStepper) and the form behind the
// rates interface (forms/pairwise/PairwiseForm.hpp), so that both compute the same bits.
//
// The images of the form at p's positions: the wall mirrors within `depth` of the walls and the
// free-surface particles (images.surface), no ghosts or outflow images (the open faces close
// outflow and free sides): outflow sides are built as periodic ones, free sides as surface
// particles only. `depth` is the candidates' search radius.
template <int D>
void pairwise_images(const Particles<D>& p, const Box<D>& box, const BoundaryKinds<D>& boundary, double depth,
                     BoundaryImages<D>& images);

// The candidate search of a run (pairwise_candidates), kept from step to step.
//
// With skin f > 0 the particles' lists are reused (Verlet lists): searched among the particles
// within rho_i = (1 + f) r_i (r_i the radius below, rho capped at the box's largest search
// radius), at positions x_ref, and filtered at each step by the same tests as the search, so
// the candidates are the same bits as a new search. They are searched again when a pair may
// have come within reach that was not listed: when r_i + b_i > rho_i for some i, b_i a bound on
// i's displacement since x_ref relative to every other particle's (margin 1e-9), when the
// particle count changes, or when a particle lies beyond a wall. A search uses the skin only
// where the last steps' relative motion says the lists would be reused (once in 2D, twice in
// 3D); otherwise it searches within r_i alone, as with f = 0. With no motion measured yet, 2D
// takes the skin at its first search and 3D goes without it for its first two (skin_pays).
// Mirrors are not kept: a mirror of s near i is listed when s is (across a wall
// |x_i - R x_s| >= |x_i - x_s|, per axis), so each step's mirrors are found through the lists.
template <int D>
struct PairSearch {
  double skin = 0.0;  // f; 0: a new search every step
  NeighborSearch<D> search;
  std::vector<double> radii;  // each source's radius at the step
  NeighborList reach;         // particle pairs within max(rho_i, rho_j) at x_ref (rows by index)
  std::vector<Vec<D>> x_ref;
  std::vector<double> rho;
  std::vector<Vec<D>> x_last;  // the particles' positions and radii at the last call
  std::vector<double> r_last;
  double q_last = -1.0;  // the relative motion of the last step that measured it (step_motion), -1: none
  std::vector<Vec<D>> moved;   // relative_motion's scratch: displacements and their bounds
  std::vector<double> bound;
  std::vector<Vec<D>> wrapped;                 // sources wrapped into the box, as the tree holds them
  std::vector<Index> mirrors_first, mirrors_of;  // the mirrors of each particle, ascending
  RowBuildScratch rows;
  std::int64_t searches = 0, reuses = 0;  // steps that searched, steps that reused the lists
};

// The candidate pairs of a step: `sources` are the n particles followed by the positions of
// `mirrors`, each searched within its own radius r = min(radius, support h) (h of the particle or
// of the mirror's source), so the lists hold the pairs within support * max(h_i, h_j) (rows
// sorted, as NeighborSearch::find_pairs gives them). `boundary` tells the walls (see PairSearch).
template <int D>
void pairwise_candidates(std::span<const Vec<D>> sources, std::size_t n, const BoundaryImages<D>& mirrors,
                         std::span<const double> h, double support, double radius, const Box<D>& box,
                         const BoundaryKinds<D>& boundary, PairSearch<D>& search, NeighborList& candidates);

// The pairs of a step from its start state p (mirrors at mirrors.x, h_i = (m V)^(1/D) at p): into
// s the spacings h, s.mirror_x = mirrors.x, the candidates within R_ij (s.pairs), the faces'
// numbering and the near-surface marks. Every stage of the step is evaluated on these pairs.
template <int D>
void pairwise_begin_step(const Particles<D>& p, const Box<D>& box, const BoundaryImages<D>& mirrors, double support,
                         const NeighborList& candidates, std::span<const double> h, PairwiseScratch<D>& s);

// The rates at the state p (positions, u, V, P; mirrors at s.mirror_x, their states reflected from
// their sources') on the pairs of the last pairwise_begin_step, with face states at order q:
// s.rate_vol = d(m V)/dt, s.rate_mom = m du/dt, s.rate_E = m dE/dt (E = e + |u|^2 / 2) and
// s.motion, each particle's face-corrected velocity (dx/dt). A function of p and s.mirror_x alone.
template <int D>
void pairwise_rates(const Particles<D>& p, const std::vector<Eos>& materials, const Box<D>& box,
                    const BoundaryKinds<D>& boundary, const BoundaryImages<D>& mirrors, const PairwiseOptions& options,
                    ConservativeOrder q, PairwiseScratch<D>& s);

// Kernel sums omega_i = sum_j W(|d_ij| / R_ij) / R_ij^D over s.pairs and i itself, with the
// spacings s.h, at the positions x (particles) and mirror_x (mirrors); V omega is what the kernel
// volumes keep constant (V_i = kernel_scale_i / (m_i omega_i)).
template <int D>
void pairwise_kernel_sums(const Box<D>& box, double support, const BoundaryImages<D>& mirrors,
                          const PairwiseScratch<D>& s, const std::vector<Vec<D>>& x,
                          const std::vector<Vec<D>>& mirror_x, std::vector<double>& omega);

// The step bound of the form: cfl * min over the candidate pairs of L_ij / (max(c_i, c_j) +
// closing speed), L_ij as `length` says (PairCfl). `sources` as for pairwise_candidates at p's
// positions (mirrors' velocities reflected from their sources').
template <int D>
double pairwise_stable_dt(const Particles<D>& p, const std::vector<Eos>& materials, const Box<D>& box,
                          const BoundaryImages<D>& mirrors, std::span<const Vec<D>> sources,
                          const NeighborList& candidates, std::span<const double> h, bool kernel_volumes,
                          PairCfl length, double cfl);

// Advances x, V, u, P of all particles by dt. `mirrors` are the wall mirrors of the fluid (no
// ghosts) at the current positions, with the free-surface particles in `surface`; `candidates` are the neighbour lists of the particles
// among particles followed by mirrors, within at least support * max(h) (self excluded; rows sorted
// by index as NeighborSearch::find_pairs gives them, or faces are computed from both sides);
// h_i = (m V)^(1/D) at the current state.
template <int D>
ConservativeCounters pairwise_flux_step(Particles<D>& p, const std::vector<Eos>& materials, const Box<D>& box,
                                        const BoundaryKinds<D>& boundary, const BoundaryImages<D>& mirrors,
                                        const PairwiseOptions& options, const NeighborList& candidates,
                                        std::span<const double> h, double dt, PairwiseScratch<D>& scratch);

}  // namespace lpm
