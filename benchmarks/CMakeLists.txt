# nauplius_add_benchmark(<name> <source> <libs...>)
function(nauplius_add_benchmark name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} benchmark::benchmark)
  target_include_directories(${name} PRIVATE ${NAUPLIUS_SOURCE_ROOT})
endfunction()

nauplius_add_benchmark(flow_benchmark flow_benchmark.cc nauplius_hamiltonian)
nauplius_add_benchmark(shooting_benchmark shooting_benchmark.cc nauplius_shooting nlohmann_json::nlohmann_json)
