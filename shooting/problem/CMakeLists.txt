nauplius_library(shooting_problem
  SOURCES arc_structure.cc boundary_conditions.cc node_guesses.cc shooting_problem.cc symmetries.cc
          value_expression.cc
  PUBLIC nauplius::hamiltonian nauplius::core
  PRIVATE fmt::fmt)
