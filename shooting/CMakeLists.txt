add_library(nauplius_shooting STATIC
  value_expression.cc)
target_link_libraries(nauplius_shooting PUBLIC nauplius_core)
