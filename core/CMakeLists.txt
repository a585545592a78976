add_library(nauplius_core STATIC
  closed_form_fields.cc
  growth_vector.cc
  leg_box.cc
  lie_brackets.cc
  swimmer_model.cc)
target_include_directories(nauplius_core PUBLIC ${NAUPLIUS_SOURCE_ROOT})
target_link_libraries(nauplius_core PUBLIC Eigen3::Eigen)
