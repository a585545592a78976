nauplius_library(shooting_io
  SOURCES csv_table.cc guess_file.cc
  PUBLIC nauplius::shooting_continuation nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt)
