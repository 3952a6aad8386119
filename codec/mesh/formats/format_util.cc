#include "codec/mesh/formats/format_util.h"

#include <fmt/format.h>

namespace famc::formats {

std::string quote(std::string_view s) {
  constexpr size_t kMax = 40;
  if (s.size() > kMax) return fmt::format("'{}...'", s.substr(0, kMax));
  return fmt::format("'{}'", s);
}

Status line_error(const std::string& name, int line, StatusCode code, const std::string& msg) {
  return Status(code, fmt::format("{}:{}: {}", name, line, msg));
}

Status byte_error(const std::string& name, size_t offset, StatusCode code, const std::string& msg) {
  return Status(code, fmt::format("{}: byte {}: {}", name, offset, msg));
}

void fan(const std::vector<int32_t>& polygon, std::vector<Face>& faces) {
  for (size_t k = 1; k + 1 < polygon.size(); ++k)
    faces.push_back({polygon[0], polygon[k], polygon[k + 1]});
}

}  // namespace famc::formats
