nauplius_library(shooting_io
  SOURCES analyze_run.cc csv_table.cc files.cc guess_file.cc json_input.cc problem_spec.cc
          result_json.cc shoot_run.cc atlas_run.cc figure_spec.cc simulate_run.cc
  PUBLIC nauplius::shooting_search nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt)
