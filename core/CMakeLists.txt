# Shared by every stage: errors, units, checked YAML and CSV reading, text and JSON files, atomic output files.
usbl_add_library(core
  SOURCES src/units.cpp src/csv.cpp src/yaml_reader.cpp src/atomic_file.cpp src/suggest.cpp src/json.cpp
          src/messages.cpp src/input_file.cpp src/output_checks.cpp src/precision.cpp
  DEPENDS Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json)
