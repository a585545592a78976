nauplius_library(shooting_search
  SOURCES candidates.cc direct_transcription.cc global_search.cc
  PUBLIC nauplius::shooting_solver
  PRIVATE fmt::fmt)
