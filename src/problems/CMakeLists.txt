# The problem kinds (`fluid.initial.kind`): one file each, listed in Registry.cpp.
add_library(lpm_problems STATIC
  Registry.cpp
  Read.cpp
  Uniform.cpp
  GaussianPulse.cpp
  Riemann.cpp
  SoundWave.cpp
  YeeVortex.cpp
  GreshoVortex.cpp
  Noh.cpp
  Sedov.cpp
  KelvinHelmholtz.cpp
  RotatingDisk.cpp)
target_link_libraries(lpm_problems PUBLIC lpm_reader lpm_reference lpm_scene lpm_particles PRIVATE fmt::fmt)

# A problem's exact or reference solution: its kind's, else the fine grid's.
add_library(lpm_problem_reference STATIC ProblemReference.cpp)
target_link_libraries(lpm_problem_reference PUBLIC lpm_config lpm_problems lpm_reference PRIVATE fmt::fmt)
