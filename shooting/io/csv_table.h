// Numeric CSV files for the CLI: leg paths (`simulate --legs`), guess trajectories
// (`shoot --guess`), and trajectory output (`--csv`).
#pragma once

#include <string>
#include <vector>

namespace nauplius::shooting {

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
};

// Reads a CSV file whose first line is exactly `expected_header` (comma-separated names,
// spaces ignored) and whose other lines hold that many numbers. Blank lines are skipped.
// Throws std::invalid_argument naming the file and line for every problem.
CsvTable ReadCsv(const std::string& path, const std::vector<std::string>& expected_header,
                 const std::string& what);

// Writes a header and rows with 17 significant digits. Throws std::invalid_argument when the
// file cannot be written.
void WriteCsv(const std::string& path, const std::vector<std::string>& header,
              const std::vector<std::vector<double>>& rows);

}  // namespace nauplius::shooting
