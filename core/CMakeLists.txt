nauplius_library(core
  SOURCES background_loop.cc closed_form_fields.cc errors.cc growth_vector.cc heap_reuse.cc leg_box.cc lie_brackets.cc stop_token.cc swimmer_model.cc thread_pool.cc
          optimal_control/interior_point.cc optimal_control/riccati_kkt.cc
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE fmt::fmt)
