// famc-coverage-streams DIR: writes the hand-built streams of the coverage suite
// (conformance/coverage_streams.h) as DIR/NAME.famc with DIR/NAME.static.wrl, and
// DIR/made.tsv (name, purpose). Run by conformance/suites/make_famc_coverage_suite.py.

#include <cstdio>
#include <string>

#include "codec/io/file_io.h"
#include "codec/mesh/mesh_io.h"
#include "conformance/coverage_streams.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: famc-coverage-streams DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  auto made = famc::conformance::make_coverage_streams();
  if (!made.ok()) {
    std::fprintf(stderr, "famc-coverage-streams: %s\n", made.status().message().c_str());
    return 1;
  }
  std::string list = "# name\tpurpose\n";
  for (const famc::conformance::MadeStream& s : *made) {
    famc::Status st = famc::write_file_atomic(dir + "/" + s.name + ".famc", s.bytes);
    if (st.ok()) st = famc::write_static_mesh(dir + "/" + s.name + ".static.wrl", s.mesh);
    if (!st.ok()) {
      std::fprintf(stderr, "famc-coverage-streams: %s\n", st.message().c_str());
      return 1;
    }
    list += s.name + "\t" + s.purpose + "\n";
  }
  famc::Status st = famc::write_file_atomic(dir + "/made.tsv", list);
  if (!st.ok()) {
    std::fprintf(stderr, "famc-coverage-streams: %s\n", st.message().c_str());
    return 1;
  }
  std::printf("%zu streams written to %s\n", made->size(), dir.c_str());
  return 0;
}
