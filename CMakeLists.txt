cmake_minimum_required(VERSION 3.22)
project(nauplius VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Static libraries that can be linked into shared objects (the Python module, downstream code).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(NAUPLIUS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(NAUPLIUS_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(NAUPLIUS_BUILD_PYTHON "Build the Python module (bindings/python)" ON)
# AddressSanitizer + UndefinedBehaviorSanitizer over everything (scripts/sanitizer-tests.sh);
# any undefined behaviour aborts the test that hit it.
option(NAUPLIUS_SANITIZE "Build with -fsanitize=address,undefined" OFF)
# ThreadSanitizer (scripts/sanitizer-tests.sh builds the threaded tests with it).
option(NAUPLIUS_SANITIZE_THREAD "Build with -fsanitize=thread" OFF)
if(NAUPLIUS_SANITIZE_THREAD)
  add_compile_options(-O1 -g -fsanitize=thread)
  add_link_options(-fsanitize=thread)
endif()
# libFuzzer builds (clang only; scripts/fuzz.sh): every library instrumented for coverage with
# AddressSanitizer + UndefinedBehaviorSanitizer, the fuzz programs of tests/fuzz.
option(NAUPLIUS_FUZZ "Build the libFuzzer programs of tests/fuzz (clang)" OFF)
if(NAUPLIUS_FUZZ)
  add_compile_options(-O1 -g -fsanitize=fuzzer-no-link,address,undefined
                      -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(NAUPLIUS_SANITIZE)
  add_compile_options(-O1 -fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
include(cmake/NaupliusLibrary.cmake)

# Dependencies: Debian 12 packages only (scripts/install-dependencies.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6.4 REQUIRED CONFIG COMPONENTS cvodes nvecserial sunmatrixdense
             sunlinsoldense)
find_package(Ceres 2.1 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3.11 CONFIG REQUIRED)
find_package(fmt CONFIG REQUIRED)
find_package(Threads REQUIRED)
# Ipopt (coinor-libipopt-dev) for the interior-point direct stage with the leg box.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET GLOBAL ipopt)

add_compile_options(-Wall -Wextra)
add_compile_definitions(NAUPLIUS_VERSION="${PROJECT_VERSION}")

add_subdirectory(core)
add_subdirectory(hamiltonian)
add_subdirectory(shooting)
add_subdirectory(abnormal)
add_subdirectory(cli)

nauplius_install_package()
install(FILES LICENSE CITATION.cff DESTINATION ${CMAKE_INSTALL_DOCDIR})

if(NAUPLIUS_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(NAUPLIUS_BUILD_TESTS)
  find_package(GTest CONFIG REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(NAUPLIUS_BUILD_BENCHMARKS)
  find_package(benchmark CONFIG REQUIRED)
  add_subdirectory(benchmarks)
endif()

if(NAUPLIUS_BUILD_PYTHON)
  # Debian's interpreter, whatever python3 comes first on PATH.
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  add_subdirectory(bindings)
endif()
