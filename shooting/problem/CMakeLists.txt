nauplius_library(shooting_problem
  SOURCES boundary_conditions.cc shooting_problem.cc value_expression.cc
  PUBLIC nauplius::hamiltonian nauplius::core
  PRIVATE fmt::fmt)
