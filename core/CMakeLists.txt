nauplius_library(core
  SOURCES closed_form_fields.cc growth_vector.cc leg_box.cc lie_brackets.cc swimmer_model.cc
  PUBLIC Eigen3::Eigen Threads::Threads)
