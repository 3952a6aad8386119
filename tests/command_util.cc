#include "tests/command_util.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

#include "tests/test_util.h"

namespace famc::test {

std::string make_temp_dir(const std::string& prefix) {
  std::string pattern = "/tmp/" + prefix + "-XXXXXX";
  return ::mkdtemp(pattern.data()) ? pattern : std::string();
}

CommandResult run_command(const std::string& command) {
  static const std::string dir = make_temp_dir("famc-command");
  const std::string out = dir + "/stdout", err = dir + "/stderr";
  const int status = std::system((command + " >" + out + " 2>" + err).c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

}  // namespace famc::test
