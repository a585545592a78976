# The only Ceres user.
nauplius_library(shooting_solver
  SOURCES extremal.cc flow_pool.cc multiple_shooting.cc shooting_system.cc
          verification.cc
  PUBLIC nauplius::shooting_problem
  PRIVATE Ceres::ceres fmt::fmt)
