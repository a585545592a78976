// The paper's closed-form claims (docs/model.md §2, §4, §5, §7; §9 asks the program to say
// which hold), each re-measured here with the number behind its verdict. `nauplius paper`
// prints them.
#pragma once

#include <string>
#include <vector>

namespace nauplius::abnormal {

struct PaperClaim {
  std::string section, claim;
  std::string verdict;  // "confirmed", "refuted", "corrected"
  double measured = 0.0;
  std::string measure;  // what `measured` is
  std::string note;
};

// Every claim, in section order (about a second). Throws core::NumericalError if an
// integration fails.
std::vector<PaperClaim> MeasurePaperClaims();

}  // namespace nauplius::abnormal
