// famc demo: the quick start's main job. Writes a small stream with the generated
// writer, reads it back, and shows its summary and trace.

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "codec/demo_stream.h"
#include "codec/io/file_io.h"
#include "codec/trace_tsv.h"
#include "tools/famc/commands.h"

namespace famc::cli {

int cmd_demo(const Command& c, int argc, char** argv) {
  Args a;
  int rc = 0;
  if (!parse_args(c, argc, argv, {"-o"}, a, rc)) return rc;
  if (!a.positional.empty()) return usage_error(c, "takes no positional arguments");
  const std::string dir = a.option("-o", "famc-demo");
  if (::mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST)
    return report(Status(StatusCode::kIoError, dir + ": " + std::strerror(errno)), "demo");

  auto bytes = write_demo_stream();
  if (!bytes.ok()) return report(bytes.status(), "demo");
  const std::string stream_path = dir + "/demo.famc";
  Status st = write_file_atomic(stream_path, *bytes);
  if (!st.ok()) return report(st, "demo");

  // Everything below reads the file back, as a user's stream would be read.
  auto again = read_file(stream_path);
  if (!again.ok()) return report(again.status(), "demo");
  const std::string summary = stream_summary(stream_path, *again, st);
  if (!st.ok()) return report(st, stream_path);
  TsvTrace trace;
  st = parse_stream(
      again->data(), again->size(), [](AnimationSegment&, size_t, size_t) { return Status(); },
      &trace);
  if (!st.ok()) return report(st, stream_path);
  const std::string trace_path = dir + "/demo.trace.tsv";
  st = write_file_atomic(trace_path, trace.text());
  if (!st.ok()) return report(st, "demo");

  std::printf("== famc info %s\n%s\n== famc trace %s (also in %s)\n%s", stream_path.c_str(),
              summary.c_str(), stream_path.c_str(), trace_path.c_str(), trace.text().c_str());
  std::printf(
      "\nThe CABAC payloads of this stream are placeholder bytes: it is valid at the syntax\n"
      "level (every header, size and rule), not decodable.\n");
  return 0;
}

}  // namespace famc::cli
