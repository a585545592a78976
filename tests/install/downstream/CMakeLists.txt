# A program outside the nauplius tree, built against an installed nauplius.
cmake_minimum_required(VERSION 3.22)
project(nauplius_downstream LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(nauplius REQUIRED)
add_executable(row_a row_a.cc)
target_link_libraries(row_a PRIVATE nauplius::nauplius)
