add_library(nauplius_hamiltonian STATIC
  abnormal_flow.cc
  normal_flow.cc
  normal_hamiltonian.cc
  ode_solver.cc
  prescribed_stroke.cc)
target_link_libraries(nauplius_hamiltonian PUBLIC nauplius_core
  PRIVATE SUNDIALS::cvodes SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense)
