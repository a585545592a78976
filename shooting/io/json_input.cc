#include "nauplius/shooting/io/json_input.h"

#include <fmt/format.h>

#include "nauplius/core/errors.h"

namespace nauplius::shooting {

std::string_view WithoutByteOrderMark(std::string_view text) {
  return text.substr(0, 3) == "\xEF\xBB\xBF" ? text.substr(3) : text;
}

nlohmann::json ParseJsonInput(std::string_view text, const std::string& where) {
  auto limit_depth = [&](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
    if (depth > kMaxJsonDepth) {
      throw core::InputError(
          fmt::format("{} is nested deeper than {} levels", where, kMaxJsonDepth));
    }
    return true;
  };
  try {
    return nlohmann::json::parse(WithoutByteOrderMark(text), limit_depth);
  } catch (const nlohmann::json::exception& e) {
    throw core::InputError(where + " is not valid JSON: " + e.what());
  }
}

}  // namespace nauplius::shooting
