nauplius_library(shooting_continuation
  SOURCES continuation.cc sweep.cc
  PUBLIC nauplius::shooting_search
  PRIVATE fmt::fmt)
