// JSON inputs (guess files, case files) parsed within bounds (docs/guarantees.md, "Limits"):
// nesting deeper than kMaxJsonDepth is refused while parsing — a 64 MiB "[[[[…" costs
// microseconds and no memory instead of gigabytes — and a UTF-8 byte-order mark is skipped.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace nauplius::shooting {

// Deeper than any document the program writes (3 levels) or reads back.
inline constexpr int kMaxJsonDepth = 64;

// The text without a leading UTF-8 byte-order mark (EF BB BF).
std::string_view WithoutByteOrderMark(std::string_view text);

// Throws core::InputError naming `where`: not valid JSON (with the parser's reason), or nested
// deeper than kMaxJsonDepth.
nlohmann::json ParseJsonInput(std::string_view text, const std::string& where);

}  // namespace nauplius::shooting
