nauplius_library(shooting_analysis
  SOURCES second_order.cc elastica_fit.cc
  PUBLIC nauplius::shooting_solver
  PRIVATE fmt::fmt)
