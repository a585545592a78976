# libFuzzer programs over the fuzzed entry points (fuzz_entries.h), built only with clang and
# -DNAUPLIUS_FUZZ=ON (scripts/fuzz.sh); the replay test runs in every build.
if(NAUPLIUS_FUZZ)
  foreach(target bc_text value_expression guess_file csv_table case_file)
    add_executable(fuzz_${target} fuzz_main.cc fuzz_entries.cc)
    target_compile_definitions(fuzz_${target} PRIVATE NAUPLIUS_FUZZ_TARGET="${target}")
    target_include_directories(fuzz_${target} PRIVATE ${CMAKE_SOURCE_DIR})
    target_link_libraries(fuzz_${target} PRIVATE nauplius::shooting_io)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
