add_library(nauplius_abnormal STATIC
  abnormal_curves.cc
  abnormal_report.cc
  curve_checks.cc
  reduced_flow_run.cc)
target_link_libraries(nauplius_abnormal PUBLIC nauplius_hamiltonian nauplius_core)
