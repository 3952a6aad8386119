// Running a command line from a test: its exit code and what it printed.
#pragma once

#include <string>

namespace famc::test {

struct CommandResult {
  int exit_code = -1;  // -1: it did not exit normally
  std::string out, err;
};

// Runs `command` with /bin/sh, standard output and error captured.
CommandResult run_command(const std::string& command);

// A new empty folder under /tmp, for the files a test writes.
std::string make_temp_dir(const std::string& prefix);

}  // namespace famc::test
