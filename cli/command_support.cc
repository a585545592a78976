#include "cli/command_support.h"

#include <fstream>
#include <iostream>
#include <stdexcept>

namespace nauplius::cli {

void AddOutputOptions(CLI::App& command, OutputOptions& options) {
  command.add_option("--json", options.json_path,
                     "Write the result as JSON to FILE ('-' = standard output)")
      ->type_name("FILE");
}

void EmitJson(const OutputOptions& options, const nlohmann::json& document) {
  if (options.json_path == "-") {
    std::cout << document.dump(2) << '\n';
    return;
  }
  std::ofstream out(options.json_path);
  if (!out) throw std::invalid_argument("cannot write JSON file '" + options.json_path + "'");
  out << document.dump(2) << '\n';
  if (!out) throw std::invalid_argument("cannot write JSON file '" + options.json_path + "'");
}

}  // namespace nauplius::cli
