// JSON text for the command line's reports: the library's (codec/io/json_text.h).
#pragma once

#include "codec/io/json_text.h"

namespace famc::cli {

using ::famc::json_number;
using ::famc::json_string;

}  // namespace famc::cli
