nauplius_library(hamiltonian
  SOURCES abnormal_flow.cc flow_run.cc normal_flow.cc normal_hamiltonian.cc ode_solver.cc prescribed_stroke.cc
  PUBLIC nauplius::core
  PRIVATE SUNDIALS::cvodes SUNDIALS::nvecserial SUNDIALS::sunmatrixdense
          SUNDIALS::sunlinsoldense)
