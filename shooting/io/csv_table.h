// Numeric CSV files (docs/cli.md "Files"): leg paths (`simulate --legs`), guess trajectories
// (`shoot --guess`), and trajectory output (`--csv`). A header of distinct column names, then
// rows of that many finite numbers; blank lines are skipped; columns are found by name, so
// extra columns are ignored.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "nauplius/shooting/io/files.h"

namespace nauplius::shooting {

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  // Index of the column named `name`, or −1.
  int column(const std::string& name) const;
  bool has(const std::vector<std::string>& names) const;
};

// Parses CSV text. `where` names the source in messages ("guess file 'g.csv'"). Throws
// core::InputError naming the line for every problem (no header, duplicate or empty names,
// wrong field counts, a field that is not a finite number, more than kMaxCsvRows rows).
inline constexpr std::size_t kMaxCsvRows = 1000000;
CsvTable ParseCsv(std::string_view text, const std::string& where);

// Reads and parses a file (files.h: regular, bounded). `what` names it ("leg file").
CsvTable ReadCsv(const std::string& path, const std::string& what);

// Throws core::InputError unless every column of `names` is present, naming the missing ones.
void RequireColumns(const CsvTable& table, const std::vector<std::string>& names,
                    const std::string& where);

// The values of `names` (in that order) from every row.
std::vector<std::vector<double>> Columns(const CsvTable& table,
                                         const std::vector<std::string>& names);

// Writes a header and rows with 17 significant digits, atomically (files.h). Throws
// core::IoError when the file cannot be written.
void WriteCsv(const std::string& path, const std::vector<std::string>& header,
              const std::vector<std::vector<double>>& rows);

// The same, a row at a time (for tables too large to hold: flow --samples 10⁷); the file
// appears only on Commit().
class CsvWriter {
 public:
  CsvWriter(const std::string& path, const std::vector<std::string>& header);
  void Row(const double* values, std::size_t count);
  void Commit() { file_.Commit(); }

 private:
  AtomicFileWriter file_;
  std::string line_;
};

}  // namespace nauplius::shooting
