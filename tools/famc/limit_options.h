// --max-frames and --max-memory of famc decode, validate and trace: the caps of
// codec/decoder/limits.h, for untrusted streams.
#pragma once

#include <string>
#include <vector>

#include "codec/decoder/limits.h"
#include "tools/famc/commands.h"

namespace famc::cli {

// The value options to add to parse_args.
inline const std::vector<std::string> kLimitOptions = {"--max-frames", "--max-memory"};
// Fills `limits` from the options; false (with `rc` set) on a usage error.
bool parse_limit_options(const Command& c, const Args& a, decoder::DecodeLimits& limits, int& rc);

// parse_args' value options plus kLimitOptions.
std::vector<std::string> with_limit_options(std::vector<std::string> options);

}  // namespace famc::cli
