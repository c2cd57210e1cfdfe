#include "scheme/PairwiseFlux.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <variant>

#include <Eigen/LU>

#include "geometry/Named.hpp"
#include "geometry/Threads.hpp"

namespace lpm {

namespace {
constexpr Named<PairCfl> kPairCfl[] = {{"distance", PairCfl::Distance}, {"spacing", PairCfl::Spacing}};
constexpr Named<PairStep> kPairStep[] = {{"ssp_rk2", PairStep::SspRk2}, {"hancock", PairStep::Hancock}};
}  // namespace

const std::vector<std::string>& pair_cfl_names() {
  static const std::vector<std::string> v = names_of(kPairCfl);
  return v;
}
PairCfl pair_cfl_from_name(std::string_view name) { return value_of(kPairCfl, name, "pair CFL length"); }
const char* pair_cfl_name(PairCfl c) { return name_of(kPairCfl, c); }

const std::vector<std::string>& pair_step_names() {
  static const std::vector<std::string> v = names_of(kPairStep);
  return v;
}
PairStep pair_step_from_name(std::string_view name) { return value_of(kPairStep, name, "pair step"); }
const char* pair_step_name(PairStep s) { return name_of(kPairStep, s); }

namespace {

// Wendland C2 of q = r / R: smooth, zero from q = 1 on.
double wendland(double q) {
  if (q >= 1.0) return 0.0;
  const double a = 1.0 - q;
  return a * a * a * a * (1.0 + 4.0 * q);
}

bool valid(const Eos& eos, const FaceState& s) { return is_valid_state(eos, s.P, s.V) && std::isfinite(s.u); }

// The surface closure's conjugate-gradient iterations: at most this many, until the residual is
// below the tolerance times the band's open faces (2-norm, each component).
constexpr int kClosureIterations = 200;
constexpr double kClosureTolerance = 1e-6;
// The band entries of one partial sum in the closure's conjugate gradients (close_band).
constexpr std::size_t kClosureBlock = 1024;

template <int D>
class Faces {
 public:
  using Matrix = Eigen::Matrix<double, D, D>;

  Faces(const Particles<D>& p, const std::vector<Eos>& materials, const Box<D>& box, const BoundaryKinds<D>& boundary,
        const BoundaryImages<D>& mirrors, const PairwiseOptions& o, PairwiseScratch<D>& s)
      : p_(p), materials_(materials), box_(box), boundary_(boundary), mirrors_(mirrors), o_(o), s_(s) {}

  // Rates of volume, momentum and total energy of every particle at p's current state (mirrors
  // at s.mirror_x).
  void rates(ConservativeOrder q) {
    prepare();
    const std::int64_t n = static_cast<std::int64_t>(p_.size());
#pragma omp parallel for schedule(static) if (n >= kMinParallelParticles)
    for (std::int64_t i = 0; i < n; ++i) fit(static_cast<std::size_t>(i), q != ConservativeOrder::First);
#pragma omp parallel for schedule(static) if (n >= kMinParallelParticles)
    for (std::int64_t i = 0; i < n; ++i) lower_faces(static_cast<std::size_t>(i), q);
    if (o_.surface_closure) close_band(q);
#pragma omp parallel for schedule(static) if (n >= kMinParallelParticles)
    for (std::int64_t i = 0; i < n; ++i) gather(static_cast<std::size_t>(i), q);
  }

  // The state half a step of `half_dt` on from p's (PairStep::Hancock) into s.V_half, u_half,
  // P_half, from the WLS gradients of the fit (which also gives the stage its K, Z and weights):
  //   V_t = V div u,  u_t = -V grad P,  P_t = -V K div u,
  // with each gradient limited as a MUSCL-Hancock predictor's slopes are: g of field f (u_c, P)
  // scaled by phi = minmod(r+, r-, 1), r+- the least-squares ratio of the differences f_j - f_i
  // to g . d_ij over the pairs with g . d_ij > 0 and < 0 (1 + O(h) in smooth flow, 0 upstream
  // of a shock, where the central gradient mixes both sides and the unlimited predictor
  // compressed Noh's cold inflow without heating it: docs/performance.md, "Round 4").
  // Each predicted value is then kept within the range of the particle and its pairs; a
  // predicted state that is not valid is the start state.
  void predict(double half_dt) {
    prepare();
    const std::int64_t n = static_cast<std::int64_t>(p_.size());
    s_.V_half.resize(n);
    s_.u_half.resize(n);
    s_.P_half.resize(n);
#pragma omp parallel for schedule(static) if (n >= kMinParallelParticles)
    for (std::int64_t i = 0; i < n; ++i) predict_one(static_cast<std::size_t>(i), half_dt);
  }

 private:
  void prepare() {
    const std::int64_t n = static_cast<std::int64_t>(p_.size());
    s_.E_inv.resize(n);
    s_.grad_V.resize(n);
    s_.grad_P.resize(n);
    s_.grad_u.resize(n);
    s_.rate_vol.resize(n);
    s_.rate_mom.resize(n);
    s_.rate_E.resize(n);
    s_.motion.resize(n);
    s_.K.resize(n);
    s_.Z.resize(n);
    s_.impedance.resize(o_.shear_dissipation > 0.0 ? n : 0);
    s_.faces.resize(s_.face_count);
    s_.weights.resize(s_.pairs.indices.size());
    s_.shears.resize(o_.shear_dissipation > 0.0 ? s_.face_count : 0);
  }

  void predict_one(std::size_t i, double half_dt) {
    fit(i, true);
    const Site a = site(i);
    double V_lo = a.V, V_hi = a.V, P_lo = a.P, P_hi = a.P;
    Vec<D> u_lo = a.u, u_hi = a.u;
    // Fields 0 .. D-1: u_c; field D: P.
    constexpr int F = D + 1;
    std::array<Vec<D>, F> g;
    for (int c = 0; c < D; ++c) g[c] = s_.grad_u[i].row(c).transpose();
    g[D] = s_.grad_P[i];
    std::array<double, F> num_p{}, den_p{}, num_m{}, den_m{};
    for (Index k = s_.pairs.offsets[i]; k < s_.pairs.offsets[i + 1]; ++k) {
      const Site b = site(static_cast<std::size_t>(s_.pairs.indices[k]));
      V_lo = std::min(V_lo, b.V);
      V_hi = std::max(V_hi, b.V);
      P_lo = std::min(P_lo, b.P);
      P_hi = std::max(P_hi, b.P);
      u_lo = u_lo.cwiseMin(b.u);
      u_hi = u_hi.cwiseMax(b.u);
      const Vec<D> d = box_.displacement(a.x, b.x);
      const double w = s_.weights[k];
      for (int f = 0; f < F; ++f) {
        const double t = g[f].dot(d);
        const double delta = f < D ? b.u[f] - a.u[f] : b.P - a.P;
        if (t > 0.0) {
          num_p[f] += w * delta * t;
          den_p[f] += w * t * t;
        } else if (t < 0.0) {
          num_m[f] += w * delta * t;
          den_m[f] += w * t * t;
        }
      }
    }
    // A field without pairs on one side (a surface particle) keeps its gradient.
    std::array<double, F> phi;
    for (int f = 0; f < F; ++f)
      phi[f] = den_p[f] > 0.0 && den_m[f] > 0.0
                   ? std::clamp(std::min(num_p[f] / den_p[f], num_m[f] / den_m[f]), 0.0, 1.0)
                   : 1.0;
    double div = 0.0;
    for (int c = 0; c < D; ++c) div += phi[c] * s_.grad_u[i](c, c);
    const double V = std::clamp(a.V + half_dt * a.V * div, V_lo, V_hi);
    const Vec<D> u = (a.u - half_dt * a.V * phi[D] * s_.grad_P[i]).cwiseMax(u_lo).cwiseMin(u_hi);
    const double P = std::clamp(a.P - half_dt * a.V * s_.K[i] * div, P_lo, P_hi);
    const bool ok = is_valid_state(*a.eos, P, V) && u.allFinite();
    s_.V_half[i] = ok ? V : a.V;
    s_.u_half[i] = ok ? u : a.u;
    s_.P_half[i] = ok ? P : a.P;
  }

  // A particle or a mirror (index n + k: mirror k, its source's state reflected).
  struct Site {
    Vec<D> x, u;
    double V, P, vol, h;
    const Eos* eos;
  };
  bool is_mirror(std::size_t j) const { return j >= p_.size(); }
  // Negates the components of axes the mirror was reflected across.
  Vec<D> reflect(std::size_t j, const Vec<D>& v) const {
    return is_mirror(j) ? reflected<D>(mirrors_, j - p_.size(), v) : v;
  }
  Matrix reflect_matrix(std::size_t j, Matrix m) const {
    if (!is_mirror(j)) return m;
    const std::uint8_t bits = mirrors_.reflected[j - p_.size()];
    for (int k = 0; k < D; ++k)
      if (bits & (1u << k)) {
        m.row(k) *= -1.0;
        m.col(k) *= -1.0;
      }
    return m;
  }
  std::size_t source(std::size_t j) const { return is_mirror(j) ? mirrors_.source[j - p_.size()] : j; }
  [[gnu::always_inline]] Site site(std::size_t j) const {
    const std::size_t i = source(j);
    return {is_mirror(j) ? s_.mirror_x[j - p_.size()] : p_.x[i], reflect(j, p_.u[i]), p_.V[i], p_.P[i],
            p_.m[i] * p_.V[i], s_.h[i], &materials_[p_.material[i]]};
  }
  double weight(const Site& a, const Site& b, const Vec<D>& d) const {
    return wendland(d.norm() / (0.5 * o_.support * (a.h + b.h)));
  }

  // E_i^-1 and, for second order, the WLS gradients of V, u and P; the particle's K, sqrt(K) and
  // (with shear dissipation) rho c, which its faces use.
  void fit(std::size_t i, bool gradients) {
    const Site a = site(i);
    s_.K[i] = bulk_modulus_K(*a.eos, a.P, a.V);
    s_.Z[i] = std::sqrt(s_.K[i]);
    if (!s_.impedance.empty()) s_.impedance[i] = sound_speed(*a.eos, a.P, a.V) / a.V;
    Matrix E = Matrix::Zero();
    Vec<D> gV = Vec<D>::Zero(), gP = Vec<D>::Zero();
    Matrix gu = Matrix::Zero();
    for (Index k = s_.pairs.offsets[i]; k < s_.pairs.offsets[i + 1]; ++k) {
      const Site b = site(static_cast<std::size_t>(s_.pairs.indices[k]));
      const Vec<D> d = box_.displacement(a.x, b.x);
      const double w = weight(a, b, d);
      s_.weights[k] = w;
      E += w * d * d.transpose();
      gV += w * (b.V - a.V) * d;
      gP += w * (b.P - a.P) * d;
      gu += w * (b.u - a.u) * d.transpose();
    }
    // A fit needs neighbours in D independent directions; without them the particle has no
    // faces of its own (its neighbours' fits still give it faces) and zero slopes.
    const double scale = E.trace() / D;
    Matrix inv = Matrix::Zero();
    if (scale > 0.0 && E.determinant() > 1e-10 * std::pow(scale, D)) inv = E.inverse();
    s_.E_inv[i] = inv;
    if (!gradients) inv.setZero();
    s_.grad_V[i] = inv * gV;
    s_.grad_P[i] = inv * gP;
    s_.grad_u[i] = gu * inv;
  }

  // The slope problem of site j towards its partner at displacement d (normal n towards the
  // partner); `jump` is the partner's state minus j's along n. Slopes are limited along the
  // pair in j's characteristic variables.
  SlopeProblem slope_problem(std::size_t j, const Vec<D>& d, const Vec<D>& n, const FaceState& jump) const {
    const std::size_t i = source(j);
    SlopeProblem sp;
    sp.ahead = {jump.V, jump.u, jump.P};
    const std::array<double, 3> grad{reflect(j, s_.grad_V[i]).dot(d), (reflect_matrix(j, s_.grad_u[i]) * d).dot(n),
                                     reflect(j, s_.grad_P[i]).dot(d)};
    for (int k = 0; k < 3; ++k) sp.behind[k] = 2.0 * grad[k] - sp.ahead[k];
    sp.K = s_.K[i];
    sp.Z = s_.Z[i];
    return sp;
  }

  // The face state half a pair from the centre value w along its slope; an invalid one falls back to w.
  static FaceState face_state(const FaceState& w, const std::array<double, 3>& slope, const Eos& eos) {
    const FaceState f = at_face(w, slope, 1.0);
    return valid(eos, f) ? f : w;
  }

  struct Face {
    Vec<D> A;       // area vector from lo to hi
    double area;    // |A|
    Vec<D> n;       // A / |A|
    FaceFlux flux;  // velocities along n
    Vec<D> shear;   // tangential force on lo (on hi: its negative)
    double work;    // shear . (tangential velocity of the face): the work of `shear` on lo
  };

  // A face before its slopes and flux: its Riemann problem between the two centre values along
  // n and, with `reconstructed`, hi's centre value seen along -n (the slopes then give both
  // sides' face states, see finish).
  struct FaceWork {
    RiemannProblem problem;
    FaceState hi_centre;
    bool reconstructed;
  };

  // The face between lo < hi (hi may be a mirror), computed from (lo, hi) alone so that both
  // particles get bit-identical values and the exchanges cancel exactly. known_weight and
  // given_area as for face_work.
  bool face(std::size_t lo, std::size_t hi, ConservativeOrder q, Face& f, const double* known_weight = nullptr,
            const Vec<D>* given_area = nullptr) const {
    FaceWork w;
    SlopeProblem problems[2];
    if (!face_work(lo, site(lo), hi, q, f, w, problems, known_weight, given_area)) return false;
    if (w.reconstructed) {
      std::array<double, 3> slopes[2];
      characteristic_slopes(problems, q, o_.limiter, slopes);
      finish(w, slopes);
    }
    f.flux = lagrangian_riemann(w.problem.left, *w.problem.left_eos, w.problem.right, *w.problem.right_eos);
    return true;
  }

  // All of face() but the slopes and the flux: the geometry and shear in f, the rest in w; with
  // w.reconstructed, the slope problems of lo and hi in slopes[0] and [1]. `known_weight`: the
  // pair's weight from fit() (the same bits: displacements and weights are symmetric), or null;
  // `given_area`: the area vector to use instead of the pair's own (the surface closure's).
  // `a` is site(lo), which a row of lo's faces computes once.
  bool face_work(std::size_t lo, const Site& a, std::size_t hi, ConservativeOrder q, Face& f, FaceWork& w,
                 SlopeProblem* slopes, const double* known_weight = nullptr, const Vec<D>* given_area = nullptr) const {
    // A face of a particle marked in s.first_order is reconstructed at first order on both sides.
    if (!s_.first_order.empty() && (s_.first_order[lo] || s_.first_order[source(hi)])) q = ConservativeOrder::First;
    const Site b = site(hi);
    const Vec<D> d = box_.displacement(a.x, b.x);
    const double weight_ab = known_weight ? *known_weight : weight(a, b, d);
    if (weight_ab == 0.0) return false;
    f.A = given_area ? *given_area : area_of(a, b, lo, hi, d, weight_ab);
    f.area = f.A.norm();
    if (!(f.area > 0.0)) return false;
    f.n = f.A / f.area;
    const FaceState left{a.V, a.u.dot(f.n), a.P}, right{b.V, b.u.dot(f.n), b.P};
    w.problem = {left, right, a.eos, b.eos};
    w.reconstructed = q != ConservativeOrder::First;
    if (w.reconstructed) {
      const FaceState jump{right.V - left.V, right.u - left.u, right.P - left.P};
      // hi looks back along -n: its velocities change sign there and back.
      const Vec<D> back = -f.n;
      w.hi_centre = {b.V, b.u.dot(back), b.P};
      slopes[0] = slope_problem(lo, d, f.n, jump);
      slopes[1] = slope_problem(hi, -d, back, {-jump.V, jump.u, -jump.P});
    }
    f.shear.setZero();
    f.work = 0.0;
    if (o_.shear_dissipation > 0.0) {
      Vec<D> ua = a.u, ub = b.u;
      if (q != ConservativeOrder::First) {
        ua += 0.5 * (s_.grad_u[lo] * d);
        ub -= 0.5 * (reflect_matrix(hi, s_.grad_u[source(hi)]) * d);
      }
      Vec<D> jump = ub - ua;
      jump -= jump.dot(f.n) * f.n;
      const double Za = s_.impedance[lo], Zb = s_.impedance[source(hi)];
      f.shear = o_.shear_dissipation * 0.25 * (Za + Zb) * f.area * jump;
      Vec<D> u_t = 0.5 * (ua + ub);
      u_t -= u_t.dot(f.n) * f.n;
      f.work = f.shear.dot(u_t);
    }
    return true;
  }

  // The area vector of the pair (lo, hi) at displacement d with weight w (see the header).
  Vec<D> area_of(const Site& a, const Site& b, std::size_t lo, std::size_t hi, const Vec<D>& d, double w) const {
    return w * (a.vol * (s_.E_inv[lo] * d) + b.vol * (reflect_matrix(hi, s_.E_inv[source(hi)]) * d));
  }

  // Whether the surface closure corrects the face of (i, j): both in the closure (a surface
  // particle or in the band), not both on the surface. Those faces get their flux in close_band.
  bool closed_pair(std::size_t i, std::size_t j) const {
    const std::size_t n = p_.size();
    return o_.surface_closure && j < n && i < n && s_.near_surface[i] >= 1 && s_.near_surface[j] >= 1 &&
           (s_.near_surface[i] >= 2 || s_.near_surface[j] >= 2);
  }

  // The reconstructed face states of w's Riemann problem from the slopes of lo and hi.
  static void finish(FaceWork& w, const std::array<double, 3>* slopes) {
    w.problem.left = face_state(w.problem.left, slopes[0], *w.problem.left_eos);
    const FaceState r = face_state(w.hi_centre, slopes[1], *w.problem.right_eos);
    w.problem.right = {r.V, -r.u, r.P};
  }

  // Faces on their way through face()'s stages a chunk at a time: the slopes of all of them
  // (characteristic_slopes), then all Riemann problems (lagrangian_riemann_batch), so that the
  // divisions of different faces overlap; the same bits as face() face by face.
  struct FaceBatch {
    static constexpr int kChunk = 16;
    FaceWork work[kChunk];
    Index ids[kChunk];
    SlopeProblem slope_problems[2 * kChunk];
    std::array<double, 3> slopes[2 * kChunk];
    RiemannProblem problems[kChunk];
    FaceFlux fluxes[kChunk];
    int count = 0, slope_count = 0;
  };

  // The face (lo, hi) of stored face `id` into the batch (face_work's geometry and shear stored
  // now, its flux when the batch is flushed); a pair without a face gets a zero area vector.
  void add_face(FaceBatch& b, std::size_t lo, const Site& a, std::size_t hi, Index id, ConservativeOrder q,
                const double* known_weight, const Vec<D>* given_area = nullptr) {
    Face f;
    if (!face_work(lo, a, hi, q, f, b.work[b.count], &b.slope_problems[b.slope_count], known_weight, given_area)) {
      s_.faces[id].A.setZero();
      return;
    }
    s_.faces[id].A = f.A;
    if (!s_.shears.empty()) s_.shears[id] = {f.shear, f.work};
    if (b.work[b.count].reconstructed) b.slope_count += 2;
    b.ids[b.count++] = id;
    if (b.count == FaceBatch::kChunk) flush(b, q);
  }

  void flush(FaceBatch& b, ConservativeOrder q) {
    if (b.count == 0) return;
    characteristic_slopes(std::span<const SlopeProblem>(b.slope_problems, b.slope_count), q, o_.limiter,
                          std::span<std::array<double, 3>>(b.slopes, b.slope_count));
    int next = 0;
    for (int k = 0; k < b.count; ++k) {
      if (b.work[k].reconstructed) {
        finish(b.work[k], &b.slopes[next]);
        next += 2;
      }
      b.problems[k] = b.work[k].problem;
    }
    lagrangian_riemann_batch(std::span<const RiemannProblem>(b.problems, b.count),
                             std::span<FaceFlux>(b.fluxes, b.count));
    for (int k = 0; k < b.count; ++k) s_.faces[b.ids[k]].flux = b.fluxes[k];
    b.count = b.slope_count = 0;
  }

  // The faces of i with its higher partners (mirrors included), each computed once for both
  // sides and stored without what the area vector gives (area and normal).
  void lower_faces(std::size_t i, ConservativeOrder q) {
    FaceBatch batch;
    const Site a = site(i);
    for (Index k = s_.pairs.offsets[i]; k < s_.pairs.offsets[i + 1]; ++k) {
      const std::size_t j = static_cast<std::size_t>(s_.pairs.indices[k]);
      if (j < i) continue;
      const Index id = s_.face_of[k];
      if (closed_pair(i, j)) {  // the area vector only: close_band corrects it and adds the flux
        const Site b = site(j);
        s_.faces[id].A = area_of(a, b, i, j, box_.displacement(a.x, b.x), s_.weights[k]);
        continue;
      }
      add_face(batch, i, a, j, id, q, &s_.weights[k]);
    }
    flush(batch, q);
  }

  // Surface closure (PairwiseOptions::surface_closure): the faces of the band, the particles one
  // and two pairs inside the free surface (near_surface 2, 3), are corrected to close,
  //   A'_ij = A_ij + w_ij (g_j - g_i)   over the pairs within band and surface particles,
  // with g = 0 on the surface particles and, on the band, the solution of
  //   sum_j w_ij (g_j - g_i) = B_i = -sum_j A_ij,
  // by conjugate gradients (serial: independent of the thread count). The correction is
  // antisymmetric, so the exchanges still cancel; the band's open faces move to the surface
  // particles, which carry the vacuum pressure. The changed faces are recomputed with their new
  // area vectors.
  void close_band(ConservativeOrder q) {
    const std::size_t n = p_.size();
    auto& band = s_.band;
    band.clear();
    for (std::size_t i = 0; i < n; ++i)
      if (s_.near_surface[i] >= 2) band.push_back(static_cast<Index>(i));
    if (band.empty()) return;
    s_.band_slot.assign(n, -1);
    for (std::size_t b = 0; b < band.size(); ++b) s_.band_slot[band[b]] = static_cast<Index>(b);
    const std::int64_t m = static_cast<std::int64_t>(band.size());
    // Open faces of the band from the stored faces (a pair without a stored face is left as it is).
    s_.band_open.assign(band.size(), Vec<D>::Zero());
    auto in_closure = [&](Index j) { return j < static_cast<Index>(n) && s_.near_surface[j] >= 1; };
#pragma omp parallel for schedule(static) if (m >= kMinParallelParticles)
    for (std::int64_t b = 0; b < m; ++b) {
      const std::size_t i = static_cast<std::size_t>(band[b]);
      Vec<D> open = Vec<D>::Zero();
      for (Index k = s_.pairs.offsets[i]; k < s_.pairs.offsets[i + 1]; ++k) {
        const Index id = s_.face_of[k];
        if (id < 0) continue;
        const Index j = s_.pairs.indices[k];
        open -= static_cast<std::size_t>(j) > i ? s_.faces[id].A : Vec<D>(-s_.faces[id].A);
      }
      s_.band_open[b] = open;
    }
    // L g = -B with (L g)_i = g_i sum_j w_ij - sum_{j in band} w_ij g_j (j over the band and the
    // surface particles, g = 0 on the latter): symmetric positive definite, solved by conjugate
    // gradients, the D components side by side. The band's pairs within the closure first, as
    // (slot, weight) rows.
    auto& row_start = s_.band_row;
    auto& row_slot = s_.band_col;
    auto& row_weight = s_.band_weight;
    std::vector<double>& diagonal = s_.band_diagonal;
    // Counted and filled row by row in parallel, laid out by a prefix sum in between.
    row_start.resize(band.size() + 1);
    row_start[0] = 0;
    diagonal.assign(band.size(), 0.0);
#pragma omp parallel for schedule(static) if (m >= kMinParallelParticles)
    for (std::int64_t b = 0; b < m; ++b) {
      const std::size_t i = static_cast<std::size_t>(band[b]);
      Index count = 0;
      for (Index k = s_.pairs.offsets[i]; k < s_.pairs.offsets[i + 1]; ++k) {
        const Index j = s_.pairs.indices[k];
        if (s_.face_of[k] < 0 || !in_closure(j)) continue;
        diagonal[b] += s_.weights[k];
        count += s_.band_slot[j] >= 0;
      }
      row_start[b + 1] = count;
    }
    for (std::size_t b = 0; b < band.size(); ++b) row_start[b + 1] += row_start[b];
    row_slot.resize(static_cast<std::size_t>(row_start[band.size()]));
    row_weight.resize(row_slot.size());
#pragma omp parallel for schedule(static) if (m >= kMinParallelParticles)
    for (std::int64_t b = 0; b < m; ++b) {
      const std::size_t i = static_cast<std::size_t>(band[b]);
      Index e = row_start[b];
      for (Index k = s_.pairs.offsets[i]; k < s_.pairs.offsets[i + 1]; ++k) {
        const Index j = s_.pairs.indices[k];
        if (s_.face_of[k] < 0 || !in_closure(j) || s_.band_slot[j] < 0) continue;
        row_slot[e] = s_.band_slot[j];
        row_weight[e++] = s_.weights[k];
      }
    }
    const std::size_t nb = band.size();
    std::vector<Vec<D>>& x = s_.band_g;
    x.assign(nb, Vec<D>::Zero());
    std::vector<Vec<D>> r(nb), d(nb), Ld(nb);
    // Every sum over the band is taken over fixed blocks of kClosureBlock entries, in order within
    // a block and then block by block: the blocks run in parallel, and the sums (so the iterates)
    // do not depend on the thread count.
    const std::size_t n_blocks = (nb + kClosureBlock - 1) / kClosureBlock;
    std::vector<Vec<D>> partial(n_blocks);
    const auto blocks = static_cast<std::int64_t>(n_blocks);
    const bool parallel = nb >= static_cast<std::size_t>(kMinParallelParticles);
    auto block_sum = [&](auto&& entry) {
#pragma omp parallel for schedule(static) if (parallel)
      for (std::int64_t k = 0; k < blocks; ++k) {
        Vec<D> sum = Vec<D>::Zero();
        const std::size_t last = std::min(nb, static_cast<std::size_t>(k + 1) * kClosureBlock);
        for (std::size_t b = static_cast<std::size_t>(k) * kClosureBlock; b < last; ++b) sum += entry(b);
        partial[k] = sum;
      }
      Vec<D> total = Vec<D>::Zero();
      for (const Vec<D>& part : partial) total += part;
      return total;
    };
    Vec<D> rr = block_sum([&](std::size_t b) {
      r[b] = diagonal[b] > 0.0 ? Vec<D>(-s_.band_open[b]) : Vec<D>(Vec<D>::Zero());  // no closure pair: nothing to correct
      d[b] = r[b];
      return Vec<D>(r[b].cwiseProduct(r[b]));
    });
    const Vec<D> target = kClosureTolerance * kClosureTolerance * rr;
    for (int iteration = 0; iteration < kClosureIterations && (rr.array() > target.array()).any(); ++iteration) {
      const Vec<D> dLd = block_sum([&](std::size_t b) {
        Vec<D> sum = diagonal[b] * d[b];
        for (Index e = row_start[b]; e < row_start[b + 1]; ++e) sum -= row_weight[e] * d[row_slot[e]];
        Ld[b] = sum;
        return Vec<D>(d[b].cwiseProduct(sum));
      });
      // A converged component (or one without a right-hand side) stops moving.
      Vec<D> alpha = Vec<D>::Zero();
      for (int c = 0; c < D; ++c)
        if (rr[c] > target[c] && dLd[c] > 0.0) alpha[c] = rr[c] / dLd[c];
      const Vec<D> rr_next = block_sum([&](std::size_t b) {
        x[b] += alpha.cwiseProduct(d[b]);
        r[b] -= alpha.cwiseProduct(Ld[b]);
        return Vec<D>(r[b].cwiseProduct(r[b]));
      });
      Vec<D> beta = Vec<D>::Zero();
      for (int c = 0; c < D; ++c)
        if (rr[c] > 0.0) beta[c] = rr_next[c] / rr[c];
      const auto count = static_cast<std::int64_t>(nb);
#pragma omp parallel for schedule(static) if (parallel)
      for (std::int64_t b = 0; b < count; ++b) d[b] = r[b] + beta.cwiseProduct(d[b]);
      rr = rr_next;
    }
    // The corrected faces, each once from its lower particle's row (a surface particle's faces
    // with the band are corrected from the band particle's row when it is the lower one, and from
    // the surface particle's row otherwise).
    auto g_of = [&](Index j) { return s_.band_slot[j] >= 0 ? s_.band_g[s_.band_slot[j]] : Vec<D>(Vec<D>::Zero()); };
#pragma omp parallel for schedule(static) if (static_cast<std::int64_t>(n) >= kMinParallelParticles)
    for (std::int64_t ii = 0; ii < static_cast<std::int64_t>(n); ++ii) {
      const std::size_t i = static_cast<std::size_t>(ii);
      if (!in_closure(static_cast<Index>(i))) continue;
      FaceBatch batch;
      const Site a = site(i);
      for (Index k = s_.pairs.offsets[i]; k < s_.pairs.offsets[i + 1]; ++k) {
        const Index j = s_.pairs.indices[k];
        const Index id = s_.face_of[k];
        if (static_cast<std::size_t>(j) < i || id < 0 || !closed_pair(i, static_cast<std::size_t>(j))) continue;
        const Vec<D> A = s_.faces[id].A + s_.weights[k] * (g_of(j) - g_of(static_cast<Index>(i)));
        add_face(batch, i, a, static_cast<std::size_t>(j), id, q, &s_.weights[k], &A);
      }
      flush(batch, q);
    }
  }

  // Stored face `id` in full; false for no face. area and n are computed as face() does.
  bool stored_face(Index id, Face& f) const {
    const PairFace<D>& stored = s_.faces[id];
    f.A = stored.A;
    f.area = f.A.norm();
    if (!(f.area > 0.0)) return false;
    f.n = f.A / f.area;
    f.flux = stored.flux;
    if (s_.shears.empty()) {
      f.shear.setZero();
      f.work = 0.0;
    } else {
      f.shear = s_.shears[id].force;
      f.work = s_.shears[id].work;
    }
    return true;
  }

  // Whether particle i lies within two radii of an outflow side (its open face reaches that
  // far: a face uses both particles' fits).
  bool near_outflow(std::size_t i) const {
    const double reach = 2.0 * o_.support * s_.h[i];
    for (int k = 0; k < D; ++k) {
      if (box_.periodic[k]) continue;
      for (int side = 0; side < 2; ++side) {
        const double distance = side == 0 ? p_.x[i][k] - box_.lo[k] : box_.hi[k] - p_.x[i][k];
        if (boundary_[k][side] == BoundaryKind::Outflow && distance < reach) return true;
      }
    }
    return false;
  }

  void gather(std::size_t i, ConservativeOrder q) {
    double vol = 0.0, E = 0.0;
    Vec<D> mom = Vec<D>::Zero(), open = Vec<D>::Zero(), drift = Vec<D>::Zero();
    double faces = 0.0;
    Face f;
    for (Index k = s_.pairs.offsets[i]; k < s_.pairs.offsets[i + 1]; ++k) {
      const std::size_t j = static_cast<std::size_t>(s_.pairs.indices[k]);
      const bool is_lo = i < j;  // a mirror is always hi
      // A pair that j does not list has no stored face: computed here, from the same (lo, hi).
      const Index id = s_.face_of[k];
      if (!(id < 0 ? face(j, i, q, f) : stored_face(id, f))) continue;
      if (is_lo) {
        vol += f.area * f.flux.u_left;
        mom -= f.area * f.flux.P * f.n;
        mom += f.shear;
        E += f.work;
        E -= f.area * f.flux.P * f.flux.u_left;
        open -= f.A;
        drift += f.area * (f.flux.u_left - p_.u[i].dot(f.n)) * f.n;
        faces += f.area;
      } else {
        vol -= f.area * f.flux.u_right;
        mom += f.area * f.flux.P * f.n;
        mom -= f.shear;
        E -= f.work;
        E += f.area * f.flux.P * f.flux.u_right;
        open += f.A;
        drift += f.area * (f.flux.u_right - p_.u[i].dot(f.n)) * f.n;
        faces += f.area;
      }
    }
    // The open face moves with the particle, so a uniform translation changes no volume. Its
    // pressure is the particle's own at outflow sides, the vacuum pressure with free surfaces.
    const bool own = near_outflow(i);
    if (own || s_.near_surface[i]) {
      const double moving = open.dot(p_.u[i]);
      const double P_open = own ? p_.P[i] : o_.vacuum_pressure;
      vol += moving;
      mom -= P_open * open;
      E -= P_open * moving;
    }
    s_.motion[i] = faces > 0.0 ? Vec<D>(p_.u[i] + drift / faces) : p_.u[i];
    s_.rate_vol[i] = vol;
    s_.rate_mom[i] = mom;
    s_.rate_E[i] = E;
  }

  const Particles<D>& p_;
  const std::vector<Eos>& materials_;
  const Box<D>& box_;
  const BoundaryKinds<D>& boundary_;
  const BoundaryImages<D>& mirrors_;
  const PairwiseOptions& o_;
  PairwiseScratch<D>& s_;
};

// Particle i's kernel volume from its kernel sum: V = kernel_scale / (m omega), the scale m V omega
// of the first step, so that the initial volumes are kept exactly.
template <int D>
double kernel_volume(const Particles<D>& p, const PairwiseScratch<D>& s, std::size_t i) {
  return s.kernel_scale[i] / (p.m[i] * s.omega[i]);
}

// Particles whose update is still invalid keep the stage's start state (V1, u1, P1).
template <int D>
void keep_valid(Particles<D>& p, const std::vector<Eos>& materials, const PairwiseScratch<D>& s,
                ConservativeCounters& counters) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (is_valid_state(materials[p.material[i]], p.P[i], p.V[i]) && p.u[i].allFinite()) continue;
    ++counters.kept_old_state;
    p.V[i] = s.V1[i];
    p.u[i] = s.u1[i];
    p.P[i] = s.P1[i];
  }
}

// One forward-Euler stage from the start state (V0, u0, P0) with the rates in s; with
// `average` the result is averaged with the step's start in the conserved variables (the
// second SSP-RK2 stage). Returns the number of invalid particles (left as computed).
template <int D>
std::int64_t apply(Particles<D>& p, const std::vector<Eos>& materials, const PairwiseScratch<D>& s, double dt,
                   bool average, bool kernel) {
  std::int64_t invalid = 0;
  const std::int64_t n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for reduction(+ : invalid) schedule(static) if (n >= kMinParallelParticles)
  for (std::int64_t i = 0; i < n; ++i) {
    const Eos& eos = materials[p.material[i]];
    const double f = dt / p.m[i];
    double V = kernel ? kernel_volume(p, s, static_cast<std::size_t>(i)) : s.V1[i] + f * s.rate_vol[i];
    Vec<D> u = s.u1[i] + f * s.rate_mom[i];
    double E = internal_energy(eos, s.P1[i], s.V1[i]) + 0.5 * s.u1[i].squaredNorm() + f * s.rate_E[i];
    if (average) {
      if (!kernel) V = 0.5 * (V + s.V0[i]);
      u = 0.5 * (u + s.u0[i]);
      E = 0.5 * (E + internal_energy(eos, s.P0[i], s.V0[i]) + 0.5 * s.u0[i].squaredNorm());
    }
    p.V[i] = V;
    p.u[i] = u;
    p.P[i] = pressure_from_internal_energy(eos, E - 0.5 * u.squaredNorm(), V);
    if (!(is_valid_state(eos, p.P[i], V) && u.allFinite())) ++invalid;
  }
  return invalid;
}

// The candidates within R_ij of each other at the positions x (particles) and s.mirror_x,
// into s.pairs in the candidates' order.
template <int D>
void select_pairs(const std::vector<Vec<D>>& x, const BoundaryImages<D>& mirrors, const Box<D>& box, double support,
                  const NeighborList& candidates, PairwiseScratch<D>& s) {
  const std::size_t n = x.size();
  auto position = [&](Index j) -> const Vec<D>& { return j < static_cast<Index>(n) ? x[j] : s.mirror_x[j - n]; };
  auto spacing = [&](Index j) { return s.h[j < static_cast<Index>(n) ? j : mirrors.source[j - n]]; };
  fill_rows(n, {}, threads_for(n / 4),
            [&](std::size_t i, int, std::vector<Index>& out) {
              for (Index j : candidates.of(i)) {
                const double R = 0.5 * support * (s.h[i] + spacing(j));
                if (box.displacement(x[i], position(j)).squaredNorm() < R * R) out.push_back(j);
              }
            },
            s.pairs, s.rows);
}

// Numbers the faces of the pairs (see PairwiseScratch::face_of): row i's partners j > i in
// order, row after row; the position of i in row j < i (bisection: rows sorted by index) gets
// the face of that pair. Independent of the thread count.
inline void number_faces(const NeighborList& pairs, std::vector<Index>& face_of, std::size_t& count) {
  const std::int64_t n = static_cast<std::int64_t>(pairs.size());
  face_of.resize(pairs.indices.size());
  // Each row's count of higher partners, then their running sum as each row's first number.
  std::vector<Index> first(static_cast<std::size_t>(n) + 1, 0);
#pragma omp parallel for schedule(static) if (n >= kMinParallelParticles)
  for (std::int64_t i = 0; i < n; ++i) {
    Index higher = 0;
    for (Index j : pairs.of(i)) higher += j > i;
    first[i + 1] = higher;
  }
  for (std::int64_t i = 0; i < n; ++i) first[i + 1] += first[i];
  count = static_cast<std::size_t>(first[n]);
#pragma omp parallel for schedule(static) if (n >= kMinParallelParticles)
  for (std::int64_t i = 0; i < n; ++i) {
    Index next = first[i];
    for (Index k = pairs.offsets[i]; k < pairs.offsets[i + 1]; ++k)
      if (pairs.indices[k] > i) face_of[k] = next++;
  }
#pragma omp parallel for schedule(static) if (n >= kMinParallelParticles)
  for (std::int64_t i = 0; i < n; ++i) {
    for (Index k = pairs.offsets[i]; k < pairs.offsets[i + 1]; ++k) {
      const Index j = pairs.indices[k];
      if (j > i) continue;
      const auto row = pairs.of(j);
      const auto at = std::lower_bound(row.begin(), row.end(), static_cast<Index>(i));
      face_of[k] = at != row.end() && *at == i ? face_of[pairs.offsets[j] + (at - row.begin())] : -1;
    }
  }
}

// The faces of a step are not needed after it: their storage (about half the pairs times a
// face) is returned rather than kept resident beside the next step's neighbour search.
template <int D>
void release_faces(PairwiseScratch<D>& s) {
  decltype(s.faces)().swap(s.faces);
  std::vector<PairShear<D>>().swap(s.shears);
  std::vector<Index>().swap(s.face_of);
  decltype(s.weights)().swap(s.weights);
}

}  // namespace

template <int D>
void pairwise_images(const Particles<D>& p, const Box<D>& box, const BoundaryKinds<D>& boundary, double depth,
                     BoundaryImages<D>& images) {
  BoundaryKinds<D> kinds = boundary;
  for (auto& sides : kinds)
    for (BoundaryKind& k : sides)
      if (k == BoundaryKind::Outflow) k = BoundaryKind::Periodic;
  build_images<D>(p, box, kinds, depth, images, GhostVelocity::Source, FreeSideImages::SurfaceOnly);
}

namespace {

// Into bound, for each particle a, a bound on |dx_a - dx_j| over every particle j, where
// dx = to - from (into dx): the smaller of |dx_a| + max |dx| and the distance from dx_a to the
// farthest corner of the displacements' bounding box. The second is what lets a region that moves
// as one (Sod's post-shock gas) keep its lists: only relative motion counts.
template <int D>
void relative_motion(std::span<const Vec<D>> from, std::span<const Vec<D>> to, const Box<D>& box,
                     std::vector<Vec<D>>& dx, std::vector<double>& bound) {
  const std::int64_t count = static_cast<std::int64_t>(to.size());
  dx.resize(to.size());
  bound.resize(to.size());
  double largest = 0.0;
  double lo[D], hi[D];
  for (int k = 0; k < D; ++k) {
    lo[k] = std::numeric_limits<double>::infinity();
    hi[k] = -lo[k];
  }
#pragma omp parallel for reduction(max : largest, hi[:D]) reduction(min : lo[:D]) schedule(static) \
    if (count >= kMinParallelParticles)
  for (std::int64_t i = 0; i < count; ++i) {
    dx[i] = box.displacement(from[i], to[i]);
    largest = std::max(largest, dx[i].norm());
    for (int k = 0; k < D; ++k) {
      lo[k] = std::min(lo[k], dx[i][k]);
      hi[k] = std::max(hi[k], dx[i][k]);
    }
  }
#pragma omp parallel for schedule(static) if (count >= kMinParallelParticles)
  for (std::int64_t i = 0; i < count; ++i) {
    Vec<D> corner;
    for (int k = 0; k < D; ++k) corner[k] = std::max(dx[i][k] - lo[k], hi[k] - dx[i][k]);
    bound[i] = std::min(dx[i].norm() + largest, corner.norm());
  }
}

// Whether the lists of s (searched at s.x_ref within s.rho) hold every pair within the radii r at
// x: a pair (i, j) within max(r_i, r_j) = r_a now was within r_a + |dx_i - dx_j| at x_ref, so it
// is listed when r_a + b_a <= rho_a for every a, b from relative_motion (a margin of 1e-9 for the
// rounding of the distances).
template <int D>
bool lists_hold(PairSearch<D>& s, std::span<const Vec<D>> x, std::span<const double> r, const Box<D>& box,
                const BoundaryKinds<D>& boundary) {
  const std::size_t n = x.size();
  if (s.x_ref.size() != n || s.rho.size() != n || s.reach.size() != n) return false;
  for (const Vec<D>& xi : x)
    for (int k = 0; k < D; ++k)
      if ((boundary[k][0] == BoundaryKind::Wall && xi[k] < box.lo[k]) ||
          (boundary[k][1] == BoundaryKind::Wall && xi[k] > box.hi[k]))
        return false;
  relative_motion<D>(s.x_ref, x, box, s.moved, s.bound);
  for (std::size_t i = 0; i < n; ++i)
    if (!((r[i] + s.bound[i]) * (1.0 + 1e-9) <= s.rho[i])) return false;
  return true;
}

// The largest relative motion of the last step in units of the radii: max_i (b_i + max(0, r_i -
// r_last_i)) / r_i, b from relative_motion since the last call (s.x_last, s.r_last); -1 when
// there was no last call.
template <int D>
double step_motion(PairSearch<D>& s, std::span<const Vec<D>> x, std::span<const double> r, const Box<D>& box) {
  if (s.x_last.size() != x.size() || s.r_last.size() != x.size()) return -1.0;
  relative_motion<D>(s.x_last, x, box, s.moved, s.bound);
  double q = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) q = std::max(q, (s.bound[i] + std::max(0.0, r[i] - s.r_last[i])) / r[i]);
  return q;
}

// Whether a list searched now with the skin would be reused k = D - 1 times if the relative
// motion went on as in the last steps: q (g + ... + g^k) <= skin, q the last step's motion
// (step_motion), g >= 1 its growth over the last step that measured it (the step before, unless
// the lists were reused in between). The skin makes the search and the lists
// (1 + skin)^D times larger: in 2D one reuse pays for that (Sod 2D under the Hancock step), in 3D
// it takes two. A skin that cannot pay is not used: the vacuum ball's surface accelerates from
// rest and its spacings grow every step, which the growth term g foresees (docs/performance.md,
// "Round 5", item 2). With no last step, 2D takes the skin (cheap there), 3D waits for two.
template <int D>
bool skin_pays(double skin, double q, double q_before) {
  if (q < 0.0) return D == 2;
  if (D == 3 && q_before < 0.0) return false;
  const double g = q_before < 0.0 ? 1.0 : q_before > 0.0 ? std::max(1.0, q / q_before) : q > 0.0 ? HUGE_VAL : 1.0;
  double total = 0.0, step = q;
  for (int k = 0; k < D - 1; ++k) total += (step *= g);
  return total <= skin;
}

}  // namespace

template <int D>
void pairwise_candidates(std::span<const Vec<D>> sources, std::size_t n, const BoundaryImages<D>& mirrors,
                         std::span<const double> h, double support, double radius, const Box<D>& box,
                         const BoundaryKinds<D>& boundary, PairSearch<D>& s, NeighborList& candidates) {
  std::vector<double>& r = s.radii;
  r.resize(sources.size());
  for (std::size_t i = 0; i < sources.size(); ++i) r[i] = std::min(radius, support * h[i < n ? i : mirrors.source[i - n]]);
  const std::span<const Vec<D>> x = sources.first(n);
  const std::span<const double> r_particles(r.data(), n);
  const bool reuse = s.skin > 0.0 && lists_hold<D>(s, x, r_particles, box, boundary);
  bool skinned = reuse;
  if (!reuse && s.skin > 0.0) {  // the motion only where a search must decide (q_last: the last so measured)
    const double q = step_motion<D>(s, x, r_particles, box), q_before = s.q_last;
    s.q_last = q;
    skinned = skin_pays<D>(s.skin, q, q_before);
  }
  s.x_last.assign(x.begin(), x.end());
  s.r_last.assign(r_particles.begin(), r_particles.end());
  if (!skinned) {
    s.search.find_pairs(sources, n, r, box, candidates);
    ++s.searches;
    s.x_ref.clear();
    return;
  }
  if (reuse) {
    ++s.reuses;
  } else {
    const double cap = box.largest_search_radius();
    s.rho.resize(n);
    for (std::size_t i = 0; i < n; ++i) s.rho[i] = std::min((1.0 + s.skin) * r[i], cap);
    s.search.find_pairs(x, n, s.rho, box, s.reach);
    s.x_ref.assign(x.begin(), x.end());
    ++s.searches;
  }
  // The tests of find_pairs on the lists: j is a candidate of i when i finds it within r_i or j
  // finds i within r_j, each as the tree tests it (query unwrapped, source wrapped).
  s.wrapped.resize(sources.size());
  for (std::size_t j = 0; j < sources.size(); ++j) s.wrapped[j] = box.wrap(sources[j]);
  s.mirrors_first.assign(n + 1, 0);
  for (Index source : mirrors.source) ++s.mirrors_first[source + 1];
  for (std::size_t i = 0; i < n; ++i) s.mirrors_first[i + 1] += s.mirrors_first[i];
  s.mirrors_of.resize(mirrors.size());
  {
    std::vector<Index> next(s.mirrors_first.begin(), s.mirrors_first.end() - 1);
    for (std::size_t k = 0; k < mirrors.size(); ++k) s.mirrors_of[next[mirrors.source[k]]++] = static_cast<Index>(k);
  }
  auto pair = [&](std::size_t i, std::size_t j) {
    return squared_distance(box, sources[i], s.wrapped[j]) <= r[i] * r[i] ||
           squared_distance(box, sources[j], s.wrapped[i]) <= r[j] * r[j];
  };
  fill_rows(n, {}, threads_for(n / 4),
            [&](std::size_t i, int, std::vector<Index>& out) {
              const auto listed = s.reach.of(i);
              for (Index j : listed)
                if (pair(i, static_cast<std::size_t>(j))) out.push_back(j);
              if (mirrors.size() == 0) return;
              // Mirrors of i itself and of the particles listed with it, ascending.
              const std::size_t start = out.size();
              auto mirrors_of = [&](Index source) {
                for (Index k = s.mirrors_first[source]; k < s.mirrors_first[source + 1]; ++k) {
                  const std::size_t m = n + static_cast<std::size_t>(s.mirrors_of[k]);
                  if (pair(i, m)) out.push_back(static_cast<Index>(m));
                }
              };
              mirrors_of(static_cast<Index>(i));
              for (Index j : listed) mirrors_of(j);
              std::sort(out.begin() + static_cast<std::ptrdiff_t>(start), out.end());
            },
            candidates, s.rows);
}

template <int D>
void pairwise_begin_step(const Particles<D>& p, const Box<D>& box, const BoundaryImages<D>& mirrors, double support,
                         const NeighborList& candidates, std::span<const double> h, PairwiseScratch<D>& s) {
  const std::size_t n = p.size();
  s.h.assign(h.begin(), h.end());
  s.mirror_x = mirrors.x;
  select_pairs<D>(p.x, mirrors, box, support, candidates, s);
  number_faces(s.pairs, s.face_of, s.face_count);
  // Surface particles and those up to two pairs away: their open faces reach that far.
  s.near_surface.assign(n, 0);
  for (Index i : mirrors.surface) s.near_surface[i] = 1;
  for (std::uint8_t hop = 1; hop <= 2; ++hop)
    for (std::size_t i = 0; i < n; ++i)
      if (s.near_surface[i] == hop)
        for (Index j : s.pairs.of(i))
          if (j < static_cast<Index>(n) && s.near_surface[j] == 0) s.near_surface[j] = hop + 1;
}

template <int D>
void pairwise_rates(const Particles<D>& p, const std::vector<Eos>& materials, const Box<D>& box,
                    const BoundaryKinds<D>& boundary, const BoundaryImages<D>& mirrors, const PairwiseOptions& o,
                    ConservativeOrder q, PairwiseScratch<D>& s) {
  Faces<D>(p, materials, box, boundary, mirrors, o, s).rates(q);
}

template <int D>
void pairwise_kernel_sums(const Box<D>& box, double support, const BoundaryImages<D>& mirrors,
                          const PairwiseScratch<D>& s, const std::vector<Vec<D>>& x, const std::vector<Vec<D>>& m,
                          std::vector<double>& omega) {
  const std::int64_t n = static_cast<std::int64_t>(x.size());
  omega.resize(x.size());
#pragma omp parallel for schedule(static) if (n >= kMinParallelParticles)
  for (std::int64_t i = 0; i < n; ++i) {
    const double Ri = support * s.h[i];
    double sum = 1.0 / std::pow(Ri, D);  // W(0) = 1
    for (Index j : s.pairs.of(static_cast<std::size_t>(i))) {
      const bool mirror = j >= n;
      const double R = 0.5 * support * (s.h[i] + s.h[mirror ? mirrors.source[j - n] : j]);
      const Vec<D>& xj = mirror ? m[j - n] : x[j];
      sum += wendland(box.displacement(x[i], xj).norm() / R) / std::pow(R, D);
    }
    omega[i] = sum;
  }
}

template <int D>
double pairwise_stable_dt(const Particles<D>& p, const std::vector<Eos>& materials, const Box<D>& box,
                          const BoundaryImages<D>& mirrors, std::span<const Vec<D>> sources,
                          const NeighborList& candidates, std::span<const double> h, bool kernel_volumes,
                          PairCfl length, double cfl) {
  // Per pair of neighbours: their distance over the larger sound speed plus their closing
  // speed. The global l_min / max(c, |u|) pairs the smallest gap (Sedov's compressed shell)
  // with the largest sound speed (its hot, rarefied centre) and was 50 times smaller.
  // The lists of find_pairs are symmetric among particles and a pair's bound is the same bits
  // from either side, so each pair of particles is taken once, from its lower particle.
  // PairCfl::Spacing: at a contact between lattices of different spacings (Sod's equal-mass
  // sides) pairs come closer than either particle's spacing, 0.28 h at Sod 2D's, and |d_ij| then
  // sets a step 3.5 times shorter than the cells' own sizes need; the mean spacing takes its
  // place, and the pair's own closing, |d_ij| / closing speed, keeps the particles from crossing.
  const std::size_t n = p.size();
  const std::int64_t count = static_cast<std::int64_t>(n);
  std::vector<double> sound(n);
#pragma omp parallel for schedule(static) if (count >= kMinParallelParticles)
  for (std::int64_t i = 0; i < count; ++i) sound[i] = sound_speed(materials[p.material[i]], p.P[i], p.V[i]);
  auto velocity = [&](Index j) {
    return j < static_cast<Index>(n) ? p.u[j] : reflected<D>(mirrors, j - n, p.u[mirrors.source[j - n]]);
  };
  double dt = std::numeric_limits<double>::infinity();
#pragma omp parallel for reduction(min : dt) schedule(static) if (count >= kMinParallelParticles)
  for (std::int64_t i = 0; i < count; ++i) {
    for (Index j : candidates.of(i)) {
      if (j < i) continue;
      const Vec<D> d = box.displacement(p.x[i], sources[j]);
      const double r = d.norm();
      const double closing = std::max(0.0, -(velocity(j) - p.u[i]).dot(d) / r);
      const std::size_t sj = j < static_cast<Index>(n) ? static_cast<std::size_t>(j) : mirrors.source[j - n];
      const bool spacing = length == PairCfl::Spacing;
      const double gap = kernel_volumes || spacing ? std::max(r, 0.5 * (h[i] + h[sj])) : r;
      dt = std::min(dt, gap / (std::max(sound[i], sound[sj]) + closing));
      if (spacing && closing > 0.0) dt = std::min(dt, r / closing);
    }
  }
  return cfl * dt;
}

template <int D>
ConservativeCounters pairwise_flux_step(Particles<D>& p, const std::vector<Eos>& materials, const Box<D>& box,
                                        const BoundaryKinds<D>& boundary, const BoundaryImages<D>& mirrors,
                                        const PairwiseOptions& o, const NeighborList& candidates,
                                        std::span<const double> h, double dt, PairwiseScratch<D>& s) {
  ConservativeCounters counters;
  const std::size_t n = p.size();
  if (n == 0) return counters;
  // Pairs within R_ij at the start; the stage reuses them (its particles moved by less than a
  // spacing, and the weight vanishes smoothly at R_ij).
  pairwise_begin_step<D>(p, box, mirrors, o.support, candidates, h, s);
  s.x0 = p.x;
  s.u0 = p.u;
  s.V0 = p.V;
  s.P0 = p.P;
  const bool kernel = o.kernel_volumes;
  if (kernel && s.kernel_scale.empty()) {
    pairwise_kernel_sums<D>(box, o.support, mirrors, s, p.x, mirrors.x, s.omega);
    s.kernel_scale.resize(n);
    for (std::size_t i = 0; i < n; ++i) s.kernel_scale[i] = p.m[i] * p.V[i] * s.omega[i];
    s.kernel_ids = p.id;
  } else if (kernel && s.kernel_ids != p.id) {
    throw std::logic_error("pairwise_flux_step: kernel volumes need the particles of the first step, in its order");
  }

  // The positions a stage moves to, with its mirrors (x_mirror = c + R x_source, R the
  // reflection): x0 + dt w0 for the first, x0 + dt (w0 + w1) / 2 for the second (SSP-RK2), w the
  // particles' motion at the stage's start. Kernel volumes need them (and the kernel sums there)
  // before the stage's update; otherwise they follow it.
  // x0 + shift(i) for the particles (wrapped into the box) and the mirrors moved with their
  // sources, x_mirror + R shift(source).
  auto place = [&](auto&& shift, std::vector<Vec<D>>& x, std::vector<Vec<D>>& mirror_x) {
    x.resize(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = box.wrap(s.x0[i] + shift(i));
    mirror_x = mirrors.x;
    for (std::size_t k = 0; k < mirrors.size(); ++k) mirror_x[k] += reflected<D>(mirrors, k, shift(mirrors.source[k]));
  };
  auto move = [&](bool average) {
    if (!average) s.w0 = s.motion;
    place([&](std::size_t i) -> Vec<D> {
            return average ? Vec<D>(0.5 * dt * (s.w0[i] + s.motion[i])) : Vec<D>(dt * s.w0[i]);
          },
          s.x_new, s.mirror_new);
    if (kernel) pairwise_kernel_sums<D>(box, o.support, mirrors, s, s.x_new, s.mirror_new, s.omega);
  };

  // An update that left `invalid` particles invalid is redone at first order from the stage's
  // start (V1, u1, P1), with `remove`: after moving with the first-order rates' motion (the
  // Hancock step, whose positions follow its rates); particles still invalid keep that start.
  auto lower_invalid = [&](std::int64_t invalid, bool average, bool remove) {
    if (invalid > 0 && o.order != ConservativeOrder::First) {
      counters.lowered_to_first_order += invalid;
      p.u = s.u1;
      p.V = s.V1;
      p.P = s.P1;
      pairwise_rates<D>(p, materials, box, boundary, mirrors, o, ConservativeOrder::First, s);
      if (remove) move(average);
      invalid = apply(p, materials, s, dt, average, kernel);
    }
    if (invalid > 0) keep_valid(p, materials, s, counters);
  };

  // One stage from the current state of p.
  auto stage = [&](bool average) {
    s.u1 = p.u;
    s.V1 = p.V;
    s.P1 = p.P;
    pairwise_rates<D>(p, materials, box, boundary, mirrors, o, o.order, s);
    if (kernel) move(average);
    lower_invalid(apply(p, materials, s, dt, average, kernel), average, false);
  };

  if (o.step == PairStep::Hancock && o.order != ConservativeOrder::First) {
    // One stage (MUSCL-Hancock): the rates at the predicted half-step state (Faces::predict), at
    // the positions half a step on with the particles' velocities (the faces' geometry second
    // order in time as well), applied to the start state; the particles then move with the
    // stage's motion. Kernel volumes take the predicted volumes from the kernel sums at the half
    // step's positions, and the new ones from those at the new positions. Invalid updates are
    // redone at first order from the start state, as a stage of SSP-RK2 is.
    s.u1 = p.u;
    s.V1 = p.V;
    s.P1 = p.P;
    Faces<D>(p, materials, box, boundary, mirrors, o, s).predict(0.5 * dt);
    place([&](std::size_t i) -> Vec<D> { return Vec<D>(0.5 * dt * s.u0[i]); }, p.x, s.mirror_x);
    if (kernel) {
      pairwise_kernel_sums<D>(box, o.support, mirrors, s, p.x, s.mirror_x, s.omega);
      for (std::size_t i = 0; i < n; ++i) s.V_half[i] = kernel_volume(p, s, i);
    }
    p.u = s.u_half;
    p.V = s.V_half;
    p.P = s.P_half;
    pairwise_rates<D>(p, materials, box, boundary, mirrors, o, o.order, s);
    p.x = s.x0;
    p.u = s.u1;
    p.V = s.V1;
    p.P = s.P1;
    s.mirror_x = mirrors.x;
    move(false);
    lower_invalid(apply(p, materials, s, dt, false, kernel), false, true);
    p.x = s.x_new;
    release_faces(s);
    return counters;
  }

  stage(false);
  if (!kernel) move(false);
  p.x = s.x_new;
  if (o.order == ConservativeOrder::First) {
    release_faces(s);
    return counters;
  }
  s.mirror_x = s.mirror_new;
  stage(true);
  if (!kernel) move(true);
  p.x = s.x_new;
  release_faces(s);
  return counters;
}

#define LPM_PAIRWISE_INSTANTIATE(D)                                                                                 \
  template void pairwise_images<D>(const Particles<D>&, const Box<D>&, const BoundaryKinds<D>&, double,              \
                                   BoundaryImages<D>&);                                                              \
  template void pairwise_candidates<D>(std::span<const Vec<D>>, std::size_t, const BoundaryImages<D>&,            \
                                       std::span<const double>, double, double, const Box<D>&,                       \
                                       const BoundaryKinds<D>&, PairSearch<D>&, NeighborList&);                      \
  template void pairwise_begin_step<D>(const Particles<D>&, const Box<D>&, const BoundaryImages<D>&, double,         \
                                       const NeighborList&, std::span<const double>, PairwiseScratch<D>&);           \
  template void pairwise_rates<D>(const Particles<D>&, const std::vector<Eos>&, const Box<D>&,                       \
                                  const BoundaryKinds<D>&, const BoundaryImages<D>&, const PairwiseOptions&,         \
                                  ConservativeOrder, PairwiseScratch<D>&);                                           \
  template void pairwise_kernel_sums<D>(const Box<D>&, double, const BoundaryImages<D>&, const PairwiseScratch<D>&,  \
                                        const std::vector<Vec<D>>&, const std::vector<Vec<D>>&,                      \
                                        std::vector<double>&);                                                       \
  template double pairwise_stable_dt<D>(const Particles<D>&, const std::vector<Eos>&, const Box<D>&,                 \
                                        const BoundaryImages<D>&, std::span<const Vec<D>>, const NeighborList&,      \
                                        std::span<const double>, bool, PairCfl, double);                             \
  template ConservativeCounters pairwise_flux_step<D>(Particles<D>&, const std::vector<Eos>&, const Box<D>&,         \
                                                      const BoundaryKinds<D>&, const BoundaryImages<D>&,             \
                                                      const PairwiseOptions&, const NeighborList&,                   \
                                                      std::span<const double>, double, PairwiseScratch<D>&);

LPM_PAIRWISE_INSTANTIATE(1)
LPM_PAIRWISE_INSTANTIATE(2)
LPM_PAIRWISE_INSTANTIATE(3)

}  // namespace lpm
