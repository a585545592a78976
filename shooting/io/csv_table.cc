#include "nauplius/shooting/io/csv_table.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <set>

#include "nauplius/core/errors.h"
#include "nauplius/shooting/io/files.h"

namespace nauplius::shooting {

namespace {

std::string_view Trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::vector<std::string> Split(std::string_view line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    fields.emplace_back(Trim(line.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) return fields;
    start = comma + 1;
  }
}

std::string Join(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? "," : "") + names[i];
  return s;
}

// A field that is exactly one finite number (no spaces inside, nothing after it).
bool ParseNumber(const std::string& field, double& value) {
  if (field.empty()) return false;
  const char* begin = field.data();
  if (*begin == '+') ++begin;  // from_chars does not take a leading '+'
  const auto [end, error] = std::from_chars(begin, field.data() + field.size(), value);
  return error == std::errc() && end == field.data() + field.size() && std::isfinite(value);
}

std::string Printable(const std::string& text) {
  std::string out;
  for (char c : text.substr(0, 60)) out += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  return out;
}

void CheckHeader(const std::vector<std::string>& header, const std::string& where) {
  std::set<std::string> seen;
  for (const std::string& name : header) {
    if (name.empty()) throw core::InputError(where + ": the header has an empty column name");
    if (!seen.insert(name).second) {
      throw core::InputError(where + ": column '" + Printable(name) + "' appears twice");
    }
  }
}

}  // namespace

int CsvTable::column(const std::string& name) const {
  const auto it = std::find(header.begin(), header.end(), name);
  return it == header.end() ? -1 : static_cast<int>(it - header.begin());
}

bool CsvTable::has(const std::vector<std::string>& names) const {
  return std::all_of(names.begin(), names.end(),
                     [&](const std::string& n) { return column(n) >= 0; });
}

CsvTable ParseCsv(std::string_view text, const std::string& where) {
  CsvTable table;
  bool have_header = false;
  int line_number = 0;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t newline = text.find('\n', start);
    if (newline == std::string_view::npos) newline = text.size();
    const std::string_view line = text.substr(start, newline - start);
    start = newline + 1;
    ++line_number;
    if (Trim(line).empty()) {
      if (newline == text.size()) break;
      continue;
    }
    const std::string at = where + " line " + std::to_string(line_number);
    std::vector<std::string> fields = Split(line);
    if (!have_header) {
      CheckHeader(fields, at);
      table.header = std::move(fields);
      have_header = true;
      continue;
    }
    if (fields.size() != table.header.size()) {
      throw core::InputError(fmt::format("{}: expected {} values ({}), got {}", at,
                                         table.header.size(), Join(table.header), fields.size()));
    }
    if (table.rows.size() >= kMaxCsvRows) {
      throw core::InputError(fmt::format("{}: more than {} rows", where, kMaxCsvRows));
    }
    std::vector<double> row(fields.size());
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (!ParseNumber(fields[i], row[i])) {
        throw core::InputError(at + ": '" + Printable(fields[i]) + "' is not a finite number");
      }
    }
    table.rows.push_back(std::move(row));
    if (newline == text.size()) break;
  }
  if (!have_header) throw core::InputError(where + " is empty");
  return table;
}

CsvTable ReadCsv(const std::string& path, const std::string& what) {
  return ParseCsv(ReadInputFile(path, what), what + " '" + path + "'");
}

void RequireColumns(const CsvTable& table, const std::vector<std::string>& names,
                    const std::string& where) {
  std::vector<std::string> missing;
  for (const std::string& name : names) {
    if (table.column(name) < 0) missing.push_back(name);
  }
  if (!missing.empty()) {
    throw core::InputError(where + ": header must have the columns " + Join(names) + " (missing " +
                           Join(missing) + ")");
  }
}

std::vector<std::vector<double>> Columns(const CsvTable& table,
                                         const std::vector<std::string>& names) {
  std::vector<int> index;
  for (const std::string& name : names) index.push_back(table.column(name));
  std::vector<std::vector<double>> out;
  out.reserve(table.rows.size());
  for (const auto& row : table.rows) {
    std::vector<double> values;
    values.reserve(index.size());
    for (int i : index) values.push_back(row[std::size_t(i)]);
    out.push_back(std::move(values));
  }
  return out;
}

void WriteCsv(const std::string& path, const std::vector<std::string>& header,
              const std::vector<std::vector<double>>& rows) {
  CsvWriter writer(path, header);
  for (const auto& row : rows) writer.Row(row.data(), row.size());
  writer.Commit();
}

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& header)
    : file_(path) {
  file_.Append(Join(header) + '\n');
}

void CsvWriter::Row(const double* values, std::size_t count) {
  line_.clear();
  for (std::size_t i = 0; i < count; ++i)
    fmt::format_to(std::back_inserter(line_), "{}{:.17g}", i ? "," : "", values[i]);
  line_ += '\n';
  file_.Append(line_);
}

}  // namespace nauplius::shooting
