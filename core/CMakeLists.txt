# bisac::core - the system model (SPEC.md sections 1-6).
add_library(bisac_core STATIC
  channel.cc
  channel_error.cc
  crb.cc
  episode.cc
  ekf.cc
  measurement.cc
  motion.cc
  reference_solver.cc
  robust_snr.cc
  sca_optimizer.cc
  scheme.cc
  scenario.cc
  slot_problem.cc
  least_violation_plan.cc
  sca_slot.cc
  sca_starts.cc
  sca_subproblem.cc
  sca_surrogate.cc
)
add_library(bisac::core ALIAS bisac_core)
target_include_directories(bisac_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(bisac_core
  PUBLIC Eigen3::Eigen bisac::random123 bisac::options
  PRIVATE Ceres::ceres)
