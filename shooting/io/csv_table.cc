#include "nauplius/shooting/io/csv_table.h"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace nauplius::shooting {

namespace {

std::string Trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(
        Trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}

std::string Join(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? "," : "") + names[i];
  return s;
}

}  // namespace

CsvTable ReadCsv(const std::string& path, const std::vector<std::string>& expected_header,
                 const std::string& what) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot read " + what + " '" + path + "'");
  CsvTable table;
  std::string line;
  int line_number = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++line_number;
    if (Trim(line).empty()) continue;
    std::vector<std::string> fields = Split(line);
    const std::string where = what + " '" + path + "' line " + std::to_string(line_number);
    if (!have_header) {
      if (fields != expected_header) {
        throw std::invalid_argument(what + " '" + path + "': header must be '" +
                                    Join(expected_header) + "', got '" + Trim(line) + "'");
      }
      table.header = fields;
      have_header = true;
      continue;
    }
    if (fields.size() != expected_header.size()) {
      throw std::invalid_argument(where + ": expected " + std::to_string(expected_header.size()) +
                                  " values, got " + std::to_string(fields.size()));
    }
    std::vector<double> row;
    for (const std::string& field : fields) {
      char* end = nullptr;
      const double value = std::strtod(field.c_str(), &end);
      if (field.empty() || end != field.c_str() + field.size() || !std::isfinite(value)) {
        throw std::invalid_argument(where + ": '" + field + "' is not a finite number");
      }
      row.push_back(value);
    }
    table.rows.push_back(std::move(row));
  }
  if (!have_header) throw std::invalid_argument(what + " '" + path + "' is empty");
  return table;
}

void WriteCsv(const std::string& path, const std::vector<std::string>& header,
              const std::vector<std::vector<double>>& rows) {
  std::ofstream out(path);
  if (!out) throw std::invalid_argument("cannot write CSV file '" + path + "'");
  out << Join(header) << '\n';
  for (const auto& row : rows) {
    for (std::size_t i = 0; i < row.size(); ++i)
      out << (i ? "," : "") << fmt::format("{:.17g}", row[i]);
    out << '\n';
  }
  if (!out) throw std::invalid_argument("cannot write CSV file '" + path + "'");
}

}  // namespace nauplius::shooting
