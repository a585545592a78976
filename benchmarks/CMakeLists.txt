# nauplius_add_benchmark(<name> <source> <libs...>): a Google Benchmark program with the shared
# main of benchmark_main.cc.
function(nauplius_add_benchmark name source)
  add_executable(${name} ${source} benchmark_main.cc)
  target_link_libraries(${name} PRIVATE ${ARGN} benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE NAUPLIUS_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data")
endfunction()

nauplius_add_benchmark(flow_benchmark flow_benchmark.cc nauplius::hamiltonian)
nauplius_add_benchmark(shooting_benchmark shooting_benchmark.cc nauplius::shooting_io nlohmann_json::nlohmann_json)
# Its own main (it prints a wall-time table after the runs).
add_executable(global_search_benchmark global_search_benchmark.cc)
target_link_libraries(global_search_benchmark PRIVATE nauplius::shooting_io benchmark::benchmark)
nauplius_add_benchmark(sweep_benchmark sweep_benchmark.cc nauplius::shooting_io)
nauplius_add_benchmark(box_benchmark box_benchmark.cc nauplius::shooting_search)
nauplius_add_benchmark(second_order_benchmark second_order_benchmark.cc nauplius::shooting_search)
add_executable(search_quality_benchmark search_quality_benchmark.cc)
target_link_libraries(search_quality_benchmark PRIVATE nauplius::shooting_search
                      nlohmann_json::nlohmann_json fmt::fmt)
add_executable(atlas_benchmark atlas_benchmark.cc)
target_link_libraries(atlas_benchmark PRIVATE nauplius::shooting_io)

# Peers for benchmarks/peers/compare.sh: a user's direct transcription with Ipopt (independent
# of the library's direct stage; it shares only the model and the BC grammar).
add_library(nauplius_peers STATIC peers/trapezoidal_nlp.cc)
target_include_directories(nauplius_peers PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(nauplius_peers PUBLIC nauplius::shooting_problem PRIVATE PkgConfig::IPOPT)
add_executable(ipopt_peer peers/ipopt_peer.cc)
target_link_libraries(ipopt_peer PRIVATE nauplius_peers nauplius::hamiltonian)
if(NAUPLIUS_BUILD_TESTS AND NOT NAUPLIUS_SANITIZE AND EXISTS /usr/bin/python3)
  add_test(NAME peers_answer_the_problem
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/peers/test_peers.py)
  set_tests_properties(peers_answer_the_problem PROPERTIES
    ENVIRONMENT "NAUPLIUS_IPOPT_PEER=$<TARGET_FILE:ipopt_peer>" TIMEOUT 300)
endif()
# The box search against the peers' Ipopt multistart (benchmarks/README.md, "box_quality").
add_executable(box_quality_benchmark box_quality_benchmark.cc)
target_link_libraries(box_quality_benchmark PRIVATE nauplius_peers nauplius::shooting_io
                      nlohmann_json::nlohmann_json fmt::fmt)
# The library's stage-wise interior point against Ipopt (benchmarks/README.md, "interior point").
add_executable(interior_point_benchmark interior_point_benchmark.cc)
target_link_libraries(interior_point_benchmark PRIVATE nauplius::shooting_search fmt::fmt)
