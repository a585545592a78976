nauplius_library(shooting_search
  SOURCES candidates.cc leg_conditions.cc segments_for_energy.cc box_starts.cc box_search.cc direct_transcription.cc interior_point_direct.cc stagewise_direct.cc box_structure.cc
          canonical_frame.cc atlas.cc
          global_search.cc sweep.cc
  PUBLIC nauplius::shooting_continuation nauplius::shooting_analysis
  PRIVATE fmt::fmt PkgConfig::IPOPT)
