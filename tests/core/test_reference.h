// Access to the independent reference values of tests/data/reference (see its README).
#pragma once

#include <Eigen/Core>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace nauplius::testing {

inline nlohmann::json LoadReference(const std::string& name) {
  const std::string path = std::string(NAUPLIUS_TEST_DATA_DIR) + "/reference/" + name;
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  return nlohmann::json::parse(in);
}

// A JSON array of numbers or decimal strings as a vector.
inline Eigen::VectorXd ToVector(const nlohmann::json& array) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(array.size()));
  for (std::size_t i = 0; i < array.size(); ++i) {
    v[static_cast<Eigen::Index>(i)] =
        array[i].is_string() ? std::stod(array[i].get<std::string>()) : array[i].get<double>();
  }
  return v;
}

}  // namespace nauplius::testing
