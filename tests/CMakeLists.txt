include(GoogleTest)

# nauplius_add_test(<name> SOURCES <files...> LIBS <targets...>)
function(nauplius_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main nlohmann_json::nlohmann_json)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    NAUPLIUS_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    NAUPLIUS_EXAMPLES_DIR="${CMAKE_SOURCE_DIR}/examples"
    NAUPLIUS_EXECUTABLE="$<TARGET_FILE:nauplius>")
  # NO_PRETTY_VALUES: parameterized cases are named by their suffix, not by the bytes of GetParam().
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES)
endfunction()

nauplius_add_test(core_tests
  SOURCES core/dual_test.cc core/swimmer_model_test.cc core/lie_brackets_test.cc
          core/growth_vector_test.cc core/leg_box_test.cc core/thread_pool_test.cc
          core/stop_token_test.cc core/heap_reuse_test.cc core/background_loop_test.cc
          core/optimal_control/riccati_kkt_test.cc core/optimal_control/interior_point_test.cc
  LIBS nauplius::core)

nauplius_add_test(cli_tests
  SOURCES cli/brackets_cli_test.cc cli/flow_simulate_cli_test.cc cli/shoot_cli_test.cc
          cli/abnormal_cli_test.cc cli/sweep_cli_test.cc cli/atlas_cli_test.cc
          cli/cli_test_support.cc
  LIBS nauplius::core)
add_dependencies(cli_tests nauplius)

nauplius_add_test(hamiltonian_tests
  SOURCES hamiltonian/normal_hamiltonian_test.cc hamiltonian/normal_flow_test.cc
          hamiltonian/prescribed_stroke_test.cc hamiltonian/abnormal_flow_test.cc
          hamiltonian/ode_solver_test.cc
  LIBS nauplius::hamiltonian)
nauplius_add_test(allocation_tests
  SOURCES hamiltonian/allocation_test.cc
  LIBS nauplius::hamiltonian)

nauplius_add_test(shooting_tests
  SOURCES shooting/problem/boundary_conditions_test.cc shooting/problem/value_expression_test.cc
          shooting/problem/symmetries_test.cc shooting/search/candidates_test.cc
          shooting/solver/multiple_shooting_test.cc shooting/solver/constructed_multi_arc_test.cc
          shooting/solver/verification_test.cc
          shooting/search/direct_transcription_test.cc shooting/search/box_test.cc shooting/search/global_search_test.cc shooting/search/sweep_test.cc
          shooting/search/atlas_test.cc shooting/io/case_file_test.cc shooting/io/result_json_test.cc
          shooting/continuation/continuation_test.cc
          shooting/analysis/second_order_test.cc
  LIBS nauplius::shooting_io)

nauplius_add_test(fuzz_replay_tests
  SOURCES fuzz/fuzz_replay_test.cc fuzz/fuzz_entries.cc
  LIBS nauplius::shooting_io)
target_compile_definitions(fuzz_replay_tests PRIVATE NAUPLIUS_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz")

nauplius_add_test(abnormal_tests
  SOURCES abnormal/abnormal_test.cc
  LIBS nauplius::abnormal)

# The generated bad-input campaign and the audit's regressions, against the built program.
if(NOT NAUPLIUS_SANITIZE AND NOT NAUPLIUS_SANITIZE_THREAD AND EXISTS /usr/bin/python3)
  add_test(NAME cli_bad_input
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_bad_input.py)
  set_tests_properties(cli_bad_input PROPERTIES
    ENVIRONMENT "NAUPLIUS_CLI=$<TARGET_FILE:nauplius>" TIMEOUT 900 LABELS long)
  add_test(NAME cli_atlas_resume
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_atlas_resume.py)
  set_tests_properties(cli_atlas_resume PROPERTIES
    ENVIRONMENT "NAUPLIUS_CLI=$<TARGET_FILE:nauplius>" TIMEOUT 600 LABELS long)
  if(TARGET nauplius-atlas AND EXISTS /usr/bin/mpirun)
    add_test(NAME cli_atlas_mpi
             COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_atlas_mpi.py)
    set_tests_properties(cli_atlas_mpi PROPERTIES
      ENVIRONMENT "NAUPLIUS_CLI=$<TARGET_FILE:nauplius>;NAUPLIUS_ATLAS_MPI=$<TARGET_FILE:nauplius-atlas>"
      TIMEOUT 600 LABELS long)
  endif()
endif()

# Install into a temporary prefix and build a program against it with find_package(nauplius)
# (not in the sanitizer build: the downstream program is built without the sanitizers).
if(NOT NAUPLIUS_SANITIZE AND NOT NAUPLIUS_SANITIZE_THREAD)
  add_test(NAME install_and_find_package
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/run_downstream.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(install_and_find_package PROPERTIES TIMEOUT 600 LABELS long)
endif()

# Labels of the long GoogleTest cases, applied after their discovery.
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/long_tests.cmake)
