add_executable(nauplius
  main.cc
  paper_command.cc
  command_support.cc
  abnormal_command.cc
  brackets_command.cc
  csv_table.cc
  extremal_report.cc
  guess_file.cc
  problem_options.cc
  shoot_command.cc
  flow_command.cc
  simulate_command.cc
  sweep_command.cc)
target_link_libraries(nauplius PRIVATE nauplius_core nauplius_hamiltonian nauplius_shooting nauplius_abnormal CLI11::CLI11
                      nlohmann_json::nlohmann_json fmt::fmt)
