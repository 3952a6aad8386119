#include "tools/famc/limit_options.h"

#include <cerrno>
#include <cstdlib>

namespace famc::cli {

bool parse_limit_options(const Command& c, const Args& a, decoder::DecodeLimits& limits, int& rc) {
  for (const std::string& name : kLimitOptions) {
    const std::string value = a.option(name);
    if (value.empty()) continue;
    char* end = nullptr;
    errno = 0;
    const unsigned long long n = std::strtoull(value.c_str(), &end, 10);
    // At most 2^40: a count of frames, or of MiB, and no overflow when scaled to bytes.
    if (*end || errno || value[0] == '-' || n < 1 || n > (1ull << 40)) {
      rc = usage_error(c, name + " takes a positive integer, not '" + value + "'");
      return false;
    }
    if (name == "--max-frames")
      limits.max_frames = static_cast<size_t>(n);
    else
      limits.max_memory_bytes = static_cast<size_t>(n) << 20;
  }
  return true;
}

std::vector<std::string> with_limit_options(std::vector<std::string> options) {
  options.insert(options.end(), kLimitOptions.begin(), kLimitOptions.end());
  return options;
}

}  // namespace famc::cli
