nauplius_library(abnormal
  SOURCES abnormal_curves.cc abnormal_json.cc abnormal_report.cc curve_checks.cc paper_claims.cc reduced_flow_run.cc
  PUBLIC nauplius::hamiltonian nauplius::core nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt)
