#include "forms/particle/SemiDiscretisation.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "geometry/Threads.hpp"
#include "forms/StateCheck.hpp"
#include "forms/particle/Limiter.hpp"
#include "scheme/RadialSource.hpp"
#include "scheme/Characteristics.hpp"
#include "scheme/Upwind.hpp"

namespace lpm {

double default_support(int dim, int spatial_order) {
  if (dim == 1 || spatial_order <= 2) return 3.1;
  return spatial_order == 3 ? 4.1 : 5.1;
}

template <int D>
SemiDiscretisation<D>::SemiDiscretisation(const Box<D>& box, const BoundaryKinds<D>& boundary,
                                          std::vector<Eos> materials, const Particles<D>& initial,
                                          const MolOptions& options)
    : box_(box), boundary_(boundary), materials_(std::move(materials)), options_(options) {
  if (options_.spatial_order < 1 || options_.spatial_order > 4)
    throw std::invalid_argument("MolOptions.spatial_order must be 1..4, got " + std::to_string(options_.spatial_order));
  if (!(options_.skin >= 0.0)) throw std::invalid_argument("MolOptions.skin must be >= 0");
  if (options_.support <= 0.0) options_.support = default_support(D, options_.spatial_order);
  if (options_.geometry_alpha != 0 && (D != 1 || options_.geometry_alpha < 0 || options_.geometry_alpha > 2 ||
                                       box_.lo[0] < 0.0 || box_.periodic[0]))
    throw std::invalid_argument("radial geometry needs D = 1, alpha 1 or 2, a non-periodic box and lo >= 0");
  if (initial.size() == 0) throw std::invalid_argument("SemiDiscretisation: no particles");
  for (const std::int32_t mat : initial.material)
    if (mat < 0 || static_cast<std::size_t>(mat) >= materials_.size())
      throw std::invalid_argument("SemiDiscretisation: material " + std::to_string(mat) + " has no EOS");
  for (const auto& sides : boundary_)
    for (BoundaryKind k : sides) has_images_ = has_images_ || k != BoundaryKind::Periodic;
  m_ = initial.m;
  id_ = initial.id;
  material_ = initial.material;
  work_ = initial;
  for (auto& x : work_.x) x = box_.wrap(x);
  build_list();
}

template <int D>
void SemiDiscretisation<D>::pack(const Particles<D>& p, std::span<double> y) const {
  const std::size_t n = particle_count();
  check_size(p.size(), n, "pack (particles)");
  check_size(y.size(), state_size(), "pack");
  double* x = y.data();
  double* u = x + n * D;
  double* V = u + n * D;
  double* P = V + n;
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < D; ++k) {
      x[i * D + k] = p.x[i][k];
      u[i * D + k] = p.u[i][k];
    }
    V[i] = p.V[i];
    P[i] = p.P[i];
  }
}

template <int D>
void SemiDiscretisation<D>::load(std::span<const double> y, Particles<D>& p) const {
  const std::size_t n = particle_count();
  const double* x = y.data();
  const double* u = x + n * D;
  const double* V = u + n * D;
  const double* P = V + n;
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < D; ++k) {
      p.x[i][k] = x[i * D + k];
      p.u[i][k] = u[i * D + k];
    }
    p.x[i] = box_.wrap(p.x[i]);
    p.V[i] = V[i];
    p.P[i] = P[i];
  }
}

template <int D>
void SemiDiscretisation<D>::unpack(std::span<const double> y, Particles<D>& p) const {
  check_size(y.size(), state_size(), "unpack");
  p.resize(particle_count());
  load(y, p);
  p.m = m_;
  p.id = id_;
  p.material = material_;
}

template <int D>
std::size_t SemiDiscretisation<D>::count_invalid(std::span<const double> y) {
  const std::size_t n = particle_count();
  check_size(y.size(), state_size(), "state");
  const double* x = y.data();
  const double* u = x + n * D;
  const double* V = u + n * D;
  const double* P = V + n;
  std::size_t bad = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::span<const double> xi(x + i * D, D), ui(u + i * D, D);
    if (admissible_particle(materials_[material_[i]], P[i], V[i], xi, ui)) continue;
    if (bad++ == 0) last_invalid_ = invalid_particle(i, id_[i], P[i], V[i], xi, ui);
  }
  return bad;
}

template <int D>
std::size_t SemiDiscretisation<D>::check_and_load(std::span<const double> y) {
  if (const std::size_t bad = count_invalid(y); bad > 0) return bad;
  load(y, work_);
  return 0;
}

template <int D>
double SemiDiscretisation<D>::desired_radius() const {
  double h_max = 0.0;
  for (std::size_t i = 0; i < particle_count(); ++i) {
    const double mV = m_[i] * work_.V[i];
    h_max = std::max(h_max, options_.geometry_alpha == 0 ? std::pow(mV, 1.0 / D)
                                                          : radial_spacing(options_.geometry_alpha, mV, work_.x[i][0]));
  }
  return std::min(options_.support * h_max, box_.largest_search_radius());
}

template <int D>
double SemiDiscretisation<D>::max_displacement() const {
  // Displacements relative to their mean: a pair's distance changes by at most the difference
  // of the two displacements, and a common drift changes no pair.
  const std::size_t n = particle_count();
  displacement_.resize(n);
  Vec<D> mean = Vec<D>::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    displacement_[i] = box_.displacement(built_at_[i], work_.x[i]);
    mean += displacement_[i];
  }
  mean /= static_cast<double>(n);
  double d2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) d2 = std::max(d2, (displacement_[i] - mean).squaredNorm());
  return std::sqrt(d2);
}

template <int D>
bool SemiDiscretisation<D>::skin_exceeded(double fraction) const {
  return max_displacement() > fraction * skin_length_;
}

template <int D>
void SemiDiscretisation<D>::build_list() {
  const ScopedSeconds timed(seconds_.neighbors);
  radius_ = desired_radius();
  // The stencils need r; a short periodic axis takes its room out of the skin.
  skin_length_ = std::min(options_.skin * radius_, box_.largest_search_radius() - radius_);
  const std::span<const Vec<D>> x(work_.x);
  search_used_ = search_.find(x, x, box_, radius_ + skin_length_, options_.search, true, verlet_);
  built_at_ = work_.x;
  ++counters_.list_builds;
}

template <int D>
std::vector<double> SemiDiscretisation<D>::history() const {
  std::vector<double> h = {radius_, skin_length_};
  for (const Vec<D>& x : built_at_)
    for (int k = 0; k < D; ++k) h.push_back(x[k]);
  return h;
}

template <int D>
void SemiDiscretisation<D>::restore_history(std::span<const double> data) {
  if (data.size() != 2 + D * built_at_.size())
    throw std::invalid_argument("SemiDiscretisation::restore_history: " + std::to_string(data.size()) +
                                " values for " + std::to_string(built_at_.size()) + " particles");
  const ScopedSeconds timed(seconds_.neighbors);
  radius_ = data[0];
  skin_length_ = data[1];
  for (std::size_t i = 0; i < built_at_.size(); ++i)
    for (int k = 0; k < D; ++k) built_at_[i][k] = data[2 + D * i + k];
  // The list of that build: the same search at the same positions.
  const std::span<const Vec<D>> x(built_at_);
  search_used_ = search_.find(x, x, box_, radius_ + skin_length_, options_.search, true, verlet_);
}

template <int D>
void SemiDiscretisation<D>::begin_step(std::span<const double> y) {
  try {
    if (check_and_load(y) > 0) return;  // rhs reports it
    if (skin_exceeded(0.25) || desired_radius() > radius_ + 0.5 * skin_length_) build_list();
  } catch (const std::exception&) {
    // A size mismatch; the next rhs returns -1 for it.
  }
}

template <int D>
void SemiDiscretisation<D>::update_geometry() {
  const std::size_t n = particle_count();
  const std::span<const Vec<D>> x(work_.x);
  bool images = false;
  if (has_images_) {
    const ScopedSeconds timed(seconds_.images);
    build_images<D>(work_, box_, boundary_, radius_, images_);
    source_positions<D>(x, images_, sources_);
    images = images_.size() > 0;
    if (images)
      image_search_.find(std::span<const Vec<D>>(images_.x), x, box_, radius_, options_.search, false, image_pairs_);
  } else {
    sources_.assign(work_.x.begin(), work_.x.end());
  }
  const ScopedSeconds timed(seconds_.neighbors);
  // The search's own test and order (Neighbor.hpp), so the lists equal a fresh search within r.
  const double r2 = radius_ * radius_;
  const int threads = threads_for(n / 4);  // light work per particle
  if (row_parts_.size() < static_cast<std::size_t>(threads)) row_parts_.resize(threads);
  fill_rows(n, {}, threads,
            [&](std::size_t i, int t, std::vector<Index>& out) {
              std::vector<Neighbor>& row = row_parts_[t].value;
              row.clear();
              for (const Index j : verlet_.of(i)) {
                const double d2 = squared_distance(box_, x[i], x[j]);
                if (d2 <= r2) row.push_back({j, d2});
              }
              // The Verlet row is in the order of the build's distances, so nearly in today's:
              // insertion sort is about one pass. The image part, in its search's order, is
              // merged in. (index, d2) pairs are distinct, so this is the order std::sort gives.
              for (std::size_t a = 1; a < row.size(); ++a)
                for (std::size_t b = a; b > 0 && row[b] < row[b - 1]; --b) std::swap(row[b], row[b - 1]);
              if (images) {
                const auto fluid_end = static_cast<std::ptrdiff_t>(row.size());
                for (const Index k : image_pairs_.of(i))
                  row.push_back({static_cast<Index>(n + k), squared_distance(box_, x[i], images_.x[k])});
                std::sort(row.begin() + fluid_end, row.end());
                std::inplace_merge(row.begin(), row.begin() + fluid_end, row.end());
              }
              for (const Neighbor& nb : row) out.push_back(nb.index);
            },
            neighbors_, rows_);
}

template <int D>
void SemiDiscretisation<D>::build_operators_now() {
  const ScopedSeconds timed(seconds_.operators);
  const int p = options_.spatial_order;
  const bool limit = options_.limited && p >= 2;
  const std::span<const Vec<D>> src(sources_);
  // Every set in one call, grouped by stencil side so that each particle's candidates are
  // gathered once and the sets of one side share their eligible-point order (Operators.cpp):
  // per one-sided stencil, the fit of order p (upwind-biased for p >= 3; with the limiter's
  // curvatures at p = 2), then with the limiter the order-2 curvature fit (p >= 3) and the
  // order-1 fit.
  enum Role { high, curvature, first };
  std::vector<WlsOptions> sets;
  std::vector<std::pair<Role, Stencil>> roles;
  auto add = [&](Role role, int order, bool second, Stencil stencil) {
    WlsOptions o;
    o.weight = options_.weight;
    o.order = order;
    o.second_derivatives = second;
    o.axis_rows_only = true;  // axis k applies only d/dx_k and d2/dx_k^2
    o.stencil = stencil;
    sets.push_back(o);
    roles.emplace_back(role, stencil);
  };
  for (const Stencil& st : one_sided_stencils(D, StencilKind::one_sided)) {
    add(high, p, limit && p == 2, p >= 3 ? Stencil{StencilKind::upwind_biased, st.axis, st.side} : st);
    if (limit && p >= 3) add(curvature, 2, true, st);
    if (limit) add(first, 1, false, st);
  }
  build_operator_sets<D>(src, neighbors_, box_, std::span<const WlsOptions>(sets), built_, build_scratch_);
  for (std::size_t k = 0; k < sets.size(); ++k) {
    auto& into = roles[k].first == high ? high_ : roles[k].first == curvature ? curvature_ : first_;
    std::swap(into[roles[k].second.axis][roles[k].second.side < 0 ? 0 : 1], built_[k]);
  }
}

template <int D>
void SemiDiscretisation<D>::extend_fields() {
  const ScopedSeconds timed(seconds_.images);
  const std::size_t n = particle_count(), m = sources_.size();
  for (int k = 0; k < D; ++k) {
    std::vector<double>& out = u_ext_[k];
    out.resize(m);
    u_scratch_.resize(n);
    for (std::size_t i = 0; i < n; ++i) u_scratch_[i] = work_.u[i][k];
    if (m > n) {
      extend_velocity<D>(images_, u_scratch_, k, out);
    } else {
      std::copy(u_scratch_.begin(), u_scratch_.end(), out.begin());
    }
  }
  P_ext_.resize(m);
  if (m > n) {
    extend_pressure<D>(images_, work_.P, options_.vacuum_pressure, P_ext_);
  } else {
    std::copy(work_.P.begin(), work_.P.end(), P_ext_.begin());
  }
}

template <int D>
int SemiDiscretisation<D>::rhs(double /*t*/, std::span<const double> y, std::span<double> ydot) {
  ++counters_.rhs_calls;
  try {
    check_size(ydot.size(), state_size(), "rhs (ydot)");
    const std::size_t bad = check_and_load(y);
    if (bad > 0) {
      std::fill(ydot.begin(), ydot.end(), 0.0);
      ++counters_.invalid_returns;
      counters_.invalid_particles += static_cast<std::int64_t>(bad);
      return static_cast<int>(std::min<std::size_t>(bad, INT_MAX));
    }
    if (skin_exceeded(0.5)) {
      build_list();
      ++counters_.rebuilds_in_rhs;
    }
    update_geometry();
    build_operators_now();
    extend_fields();
    const ScopedSeconds timed(seconds_.update);

    const std::size_t n = particle_count();
    double* xdot = ydot.data();
    double* udot = xdot + n * D;
    double* Vdot = udot + n * D;
    double* Pdot = Vdot + n;
    const bool limit = options_.limited && options_.spatial_order >= 2;
    const std::span<const double> P(P_ext_);
    const std::int64_t n_particles = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static) if (n_particles >= kMinParallelParticles)
    for (std::int64_t i = 0; i < n_particles; ++i) {
      const Eos& eos = materials_[material_[i]];
      const double Vi = work_.V[i], Pi = work_.P[i];
      const SweepMaterial mat = sweep_material(eos, Pi, Vi);
      const double a = std::sqrt(mat.K);
      double V_t = 0.0, P_t = 0.0;
      for (int k = 0; k < D; ++k) {
        const std::span<const double> u(u_ext_[k]);
        const WlsOperators<D>& left = high_[k][0];
        const WlsOperators<D>& right = high_[k][1];
        const Derivative dx = first_derivative(k);
        OneSidedDerivatives du{apply(left, dx, i, u), apply(right, dx, i, u)};
        OneSidedDerivatives dP{apply(left, dx, i, P), apply(right, dx, i, P)};
        if (limit) {
          const Derivative dxx = second_derivative(k, k);
          const auto& curv = options_.spatial_order == 2 ? high_[k] : curvature_[k];
          const double u_xx_l = apply(curv[0], dxx, i, u), P_xx_l = apply(curv[0], dxx, i, P);
          const double u_xx_r = apply(curv[1], dxx, i, u), P_xx_r = apply(curv[1], dxx, i, P);
          const double curv_l = plus_wave(u_xx_l, P_xx_l, a), curv_r = plus_wave(u_xx_r, P_xx_r, a);
          const double mcurv_l = minus_wave(u_xx_l, P_xx_l, a), mcurv_r = minus_wave(u_xx_r, P_xx_r, a);
          const double up_p = plus_wave(apply(first_[k][0], dx, i, u), apply(first_[k][0], dx, i, P), a);
          const double up_m = minus_wave(apply(first_[k][1], dx, i, u), apply(first_[k][1], dx, i, P), a);
          const double high_p = plus_wave(du.left, dP.left, a);     // w+ = a u + P from its upwind (left) side
          const double high_m = minus_wave(du.right, dP.right, a);  // w- = -a u + P from its upwind (right) side
          const double wp_x = limited_upwind_derivative(high_p, up_p, curv_l, curv_r);
          const double wm_x = limited_upwind_derivative(high_m, up_m, mcurv_r, mcurv_l);
          // upwind_rate sees the left derivatives only through a u_l + P_l (w+) and the right ones
          // through -a u_r + P_r (w-): the limited characteristic slopes go in as P derivatives.
          du = {0.0, 0.0};
          dP = {wp_x, wm_x};
        }
        const SweepState r = upwind_rate(SweepState{Vi, work_.u[i][k], Pi}, mat, du, dP, OneSidedDerivatives{}, 0.0,
                                         SecondOrderTerms::None);
        V_t += r.V;
        P_t += r.P;
        udot[i * D + k] = r.u;
        xdot[i * D + k] = work_.u[i][k];
      }
      if constexpr (D == 1) {
        // Radial symmetry: the divergence alpha u / r that the planar derivatives do not see.
        // A particle on or past the axis has none (as NativeStepper's source step keeps it).
        if (options_.geometry_alpha != 0 && work_.x[i][0] > 0.0) {
          const RadialState r = radial_source_rates(
              eos, RadialState{Vi, Pi}, radial_divergence(options_.geometry_alpha, work_.u[i][0], work_.x[i][0]));
          V_t += r.V;
          P_t += r.P;
        }
      }
      Vdot[i] = V_t;
      Pdot[i] = P_t;
    }
    return 0;
  } catch (const std::exception& e) {
    last_error_ = e.what();
    return -1;
  }
}

template <int D>
double SemiDiscretisation<D>::stable_dt(std::span<const double> y, double cfl) {
  if (check_and_load(y) > 0) return 0.0;
  if (skin_exceeded(0.5)) build_list();
  update_geometry();
  double l_min = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < particle_count(); ++i) {
    const auto nb = neighbors_.of(i);
    if (!nb.empty()) l_min = std::min(l_min, box_.displacement(work_.x[i], sources_[nb[0]]).norm());
  }
  double s_max = 0.0;
  for (std::size_t i = 0; i < particle_count(); ++i) {
    const double c = sound_speed(materials_[material_[i]], work_.P[i], work_.V[i]);
    s_max = std::max({s_max, c, work_.u[i].cwiseAbs().maxCoeff()});
  }
  return cfl * l_min / s_max;
}

template <int D>
std::optional<RatePattern> SemiDiscretisation<D>::rate_pattern() const {
  const std::size_t n = particle_count();
  if (verlet_.size() != n) return std::nullopt;
  const bool images = has_images_ && images_.size() > 0 && image_pairs_.size() == n;
  return pattern_within_hops(
      n,
      [&](std::size_t i, std::vector<std::int32_t>& row) {
        for (const Index j : verlet_.of(i)) row.push_back(static_cast<std::int32_t>(j));
        if (!images) return;
        for (const Index k : image_pairs_.of(i)) {
          row.push_back(static_cast<std::int32_t>(images_.source[k]));
          for (Index r = images_.velocity_offsets[k]; r < images_.velocity_offsets[k + 1]; ++r)
            row.push_back(static_cast<std::int32_t>(images_.velocity_fluid[r]));
        }
      },
      1, StateBlocks{{D, D, 1, 1}});
}

template <int D>
std::vector<typename SemiDiscretisation<D>::JacobianEntry> SemiDiscretisation<D>::stencil_jacobian() const {
  std::vector<JacobianEntry> out;
  const std::size_t n = particle_count();
  if (options_.limited || options_.geometry_alpha != 0 || sources_.size() != n || work_.size() != n) return out;
  const std::size_t u0 = n * D, V0 = 2 * n * D, P0 = 2 * n * D + n;
  for (std::size_t i = 0; i < n; ++i) {
    const SweepMaterial mat = sweep_material(materials_[material_[i]], work_.P[i], work_.V[i]);
    const double a = std::sqrt(mat.K), c = work_.V[i] * a;
    for (int k = 0; k < D; ++k) out.push_back({i * D + k, u0 + i * D + k, 1.0});  // x' = u
    for (int k = 0; k < D; ++k) {
      const Derivative dx = first_derivative(k);
      // The weights of j in the left and right operators of axis k (0 where j is not in one).
      for (int side = 0; side < 2; ++side) {
        const WlsOperators<D>& ops = high_[k][side];
        const int row = ops.row[static_cast<int>(dx)];
        const auto nb = ops.neighbors_of(i);
        const auto w = ops.weights_of(i, row);
        for (std::size_t m = 0; m < nb.size(); ++m) {
          const std::size_t j = static_cast<std::size_t>(nb[m]);
          if (j == i) continue;
          const double wL = side == 0 ? w[m] : 0.0, wR = side == 1 ? w[m] : 0.0;
          const double dut_du = 0.5 * c * (wR - wL), dut_dP = -0.5 * c * (wL + wR) / a;
          const double dPt_du = -0.5 * c * a * (wL + wR), dPt_dP = 0.5 * c * (wR - wL);
          out.push_back({u0 + i * D + k, u0 + j * D + k, dut_du});
          out.push_back({u0 + i * D + k, P0 + j, dut_dP});
          out.push_back({P0 + i, u0 + j * D + k, dPt_du});
          out.push_back({P0 + i, P0 + j, dPt_dP});
          out.push_back({V0 + i, u0 + j * D + k, -dPt_du / mat.K});
          out.push_back({V0 + i, P0 + j, -dPt_dP / mat.K});
        }
      }
    }
  }
  // One entry per (row, col): the contributions of both sides and all axes summed.
  std::sort(out.begin(), out.end(), [](const JacobianEntry& x, const JacobianEntry& y) {
    return x.row != y.row ? x.row < y.row : x.col < y.col;
  });
  std::vector<JacobianEntry> merged;
  for (const JacobianEntry& e : out) {
    if (!merged.empty() && merged.back().row == e.row && merged.back().col == e.col) merged.back().value += e.value;
    else merged.push_back(e);
  }
  return merged;
}

template <int D>
std::string SemiDiscretisation<D>::description() const {
  const int q = options_.spatial_order;
  std::string s = "particle form, upwind WLS order " + std::to_string(q) + (q >= 3 ? ", upwind-biased" : ", one-sided");
  if (options_.limited) s += ", limited (with the limiter's order 1 and curvature fits)";
  if (options_.geometry_alpha != 0) s += options_.geometry_alpha == 1 ? ", cylindrical source" : ", spherical source";
  return s;
}

template class SemiDiscretisation<1>;
template class SemiDiscretisation<2>;
template class SemiDiscretisation<3>;

}  // namespace lpm
