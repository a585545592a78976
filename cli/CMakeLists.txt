add_executable(nauplius
  main.cc
  abnormal_command.cc
  atlas_command.cc
  analyze_command.cc
  brackets_command.cc
  command_support.cc
  extremal_report.cc
  gnuplot.cc
  flow_command.cc
  paper_command.cc
  problem_options.cc
  shoot_command.cc
  simulate_command.cc
  sweep_command.cc)
target_link_libraries(nauplius PRIVATE nauplius::nauplius CLI11::CLI11
                      nlohmann_json::nlohmann_json fmt::fmt)
install(TARGETS nauplius RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# `nauplius-atlas`: the atlas on MPI ranks (Debian's OpenMPI), built when MPI is found.
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND AND NOT NAUPLIUS_SANITIZE AND NOT NAUPLIUS_SANITIZE_THREAD)
  add_executable(nauplius-atlas atlas_mpi_main.cc atlas_command.cc command_support.cc gnuplot.cc
                 problem_options.cc)
  target_link_libraries(nauplius-atlas PRIVATE nauplius::nauplius CLI11::CLI11
                        nlohmann_json::nlohmann_json fmt::fmt MPI::MPI_CXX)
  install(TARGETS nauplius-atlas RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# The case files (--case NAME): next to the executable in the build tree, under
# share/nauplius when installed (cli/problem_options.cc looks in both places).
file(GLOB case_files CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/examples/*.json)
foreach(case_file ${case_files})
  get_filename_component(case_name ${case_file} NAME)
  configure_file(${case_file} ${CMAKE_CURRENT_BINARY_DIR}/examples/${case_name} COPYONLY)
endforeach()
install(FILES ${case_files} DESTINATION ${CMAKE_INSTALL_DATADIR}/nauplius/examples)
