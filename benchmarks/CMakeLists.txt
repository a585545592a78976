# nauplius_add_benchmark(<name> <source> <libs...>)
function(nauplius_add_benchmark name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE NAUPLIUS_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data")
endfunction()

nauplius_add_benchmark(flow_benchmark flow_benchmark.cc nauplius::hamiltonian)
nauplius_add_benchmark(shooting_benchmark shooting_benchmark.cc nauplius::shooting_io nlohmann_json::nlohmann_json)
nauplius_add_benchmark(global_search_benchmark global_search_benchmark.cc nauplius::shooting_io)
nauplius_add_benchmark(sweep_benchmark sweep_benchmark.cc nauplius::shooting_io)
add_executable(search_quality_benchmark search_quality_benchmark.cc)
target_link_libraries(search_quality_benchmark PRIVATE nauplius::shooting_search
                      nlohmann_json::nlohmann_json fmt::fmt)
