# bisac::core - the system model (docs/model.md, sections 1-6).
add_library(bisac_core STATIC
  channel.cc
  channel_error.cc
  crb.cc
  episode.cc
  ekf.cc
  # Trackers: the registry and one file per tracker (SPEC section 2).
  tracker_registry.cc
  ekf_tracker.cc
  iekf_tracker.cc
  ukf_tracker.cc
  covariance_floor.cc  # the tracker's eigenvalue floors, apart for compile cost (issue 11)
  measurement.cc
  motion.cc
  reference_solver.cc
  robust_snr.cc
  sca_optimizer.cc
  scenario.cc
  slot_problem.cc
  # The SCA of Algorithm 1 (issue 11), one unit per step.
  least_violation_plan.cc
  infeasible_policy.cc
  sca_slot.cc
  sca_starts.cc
  sca_dense.cc
  sca_planar.cc
  sca_subproblem.cc
  sca_surrogate.cc
  # Planners (issue 13): the interface, the registry and one file per planner.
  planner.cc
  planner_registry.cc
  sca_planner.cc
  static_planner.cc
  semi_dynamic_planner.cc
  maneuverable_planner.cc
  non_robust_planner.cc
  geometric_planner.cc
  # The receding-horizon planner (SPEC section 6, "lookahead"), one unit per concept.
  horizon_covariance.cc
  horizon_problem.cc
  horizon_solver.cc
  lookahead_planner.cc
  scientific_format.cc  # the per-slot log line's numbers, exact and fast (issue 11)
)
add_library(bisac::core ALIAS bisac_core)
target_include_directories(bisac_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)  # installed: cmake/BisacInstall.cmake
target_link_libraries(bisac_core
  PUBLIC Eigen3::Eigen bisac::random123 bisac::options
  PRIVATE Ceres::ceres ${BISAC_NLOPT_TARGET})
# Build cost (issue 11, item 5): Eigen/Core, which every unit includes (~2 s of CPU each),
# is parsed once, into a precompiled header.
target_precompile_headers(bisac_core PRIVATE <Eigen/Core>)
