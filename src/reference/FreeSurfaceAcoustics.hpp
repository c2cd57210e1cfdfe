#pragma once
// Linear acoustics of a fluid disk (2D) or ball (3D) of radius R at rest with the pressure P = 0
// (the vacuum pressure) on its surface, from an initial pressure perturbation p0(r) with no
// velocity: the reference of a free-surface problem at small amplitude (issue 17's disk).
//
//   p(r, t) = sum_n a_n phi_n(r) cos(c k_n t),   u_r(r, t) = sum_n a_n psi_n(r) sin(c k_n t) / (rho c),
//   rho(r, t) = rho0 + p / c^2,
// 2D: phi_n = J0(k_n r), psi_n = J1(k_n r), k_n R the n-th zero of J0;
// 3D: phi_n = j0(k_n r) = sin(k_n r) / (k_n r), psi_n = j1(k_n r), k_n R = n pi;
// a_n = int_0^R p0 phi_n r^(D-1) dr / int_0^R phi_n^2 r^(D-1) dr (the phi_n are orthogonal on
// [0, R] with that weight), by Gauss-Legendre quadrature. From rho0 u_t = -p_r and
// p_t = -rho0 c^2 div u, with c the sound speed of the undisturbed state. The surface is taken at
// its initial radius: the particles' displacement is O(amplitude / (rho0 c^2)) of R.
#include <functional>
#include <vector>

namespace lpm {

struct FreeSurfaceAcoustics {
  int dimension = 2;
  double radius = 1.0;
  double density = 1.0;      // rho0
  double sound_speed = 1.0;  // c
  std::vector<double> k, a;  // wave numbers and amplitudes of the modes
};

// The first `modes` modes of p0 (a function of r on [0, R]).
FreeSurfaceAcoustics free_surface_acoustics(int dimension, double radius, double density, double sound_speed,
                                            const std::function<double(double)>& p0, int modes = 80);

struct AcousticState {
  double pressure, radial_velocity;  // perturbation pressure, u_r
};
AcousticState acoustic_state(const FreeSurfaceAcoustics& s, double r, double t);

}  // namespace lpm
