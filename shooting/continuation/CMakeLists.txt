nauplius_library(shooting_continuation
  SOURCES continuation.cc
  PUBLIC nauplius::shooting_solver
  PRIVATE fmt::fmt)
