add_library(nauplius_shooting STATIC
  boundary_conditions.cc
  continuation.cc
  direct_transcription.cc
  global_search.cc
  search_candidates.cc
  extremal.cc
  flow_pool.cc
  multiple_shooting.cc
  shooting_problem.cc
  shooting_residuals.cc
  shooting_system.cc
  value_expression.cc
  verification.cc)
target_link_libraries(nauplius_shooting PUBLIC nauplius_hamiltonian nauplius_core fmt::fmt
  PRIVATE Ceres::ceres Threads::Threads)
