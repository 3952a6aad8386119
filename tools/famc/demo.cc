// famc demo: the quick start's main job. Writes a small stream made by the project's own
// entropy coders and generated writer, with its static mesh (and the invalid-stream
// regression cases beside it), reads them back, and shows info, trace, decode and validate.

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "codec/decoder/decoded_output.h"
#include "codec/decoder/decoder.h"
#include "codec/demo_stream.h"
#include "codec/invalid_streams.h"
#include "codec/io/file_io.h"
#include "codec/mesh/mesh_io.h"
#include "codec/trace/famc_trace.h"
#include "codec/validate/validator.h"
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
  const std::string mesh_path = dir + "/demo.static.wrl";
  Status st = write_file_atomic(stream_path, *bytes);
  if (!st.ok()) return report(st, "demo");
  st = write_static_mesh(mesh_path, make_demo_mesh());
  if (!st.ok()) return report(st, "demo");

  // Everything below reads the files back, as a user's stream would be read.
  auto again = read_file(stream_path);
  if (!again.ok()) return report(again.status(), "demo");
  auto mesh = read_static_mesh(mesh_path);
  if (!mesh.ok()) return report(mesh.status(), "demo");
  const std::string summary = stream_summary(stream_path, *again, st);
  if (!st.ok()) return report(st, stream_path);
  TraceResult trace = trace_stream(again->data(), again->size(), &*mesh);
  if (!trace.status.ok()) return report(trace.status, stream_path);
  // What `famc trace --level symbols` does: decode every CABAC block, which checks them all.
  TraceResult symbols = trace_stream(again->data(), again->size(), &*mesh, TraceLevel::kSymbols);
  if (!symbols.status.ok()) return report(symbols.status, stream_path);
  const std::string trace_path = dir + "/demo.trace.tsv";
  st = write_file_atomic(trace_path, trace.text);
  if (!st.ok()) return report(st, "demo");

  // The validator's regression cases: DIR/invalid/NAME.famc, and what each breaks.
  auto invalid = make_invalid_streams();
  if (!invalid.ok()) return report(invalid.status(), "demo");
  const std::string bad_dir = dir + "/invalid";
  if (::mkdir(bad_dir.c_str(), 0755) != 0 && errno != EEXIST)
    return report(Status(StatusCode::kIoError, bad_dir + ": " + std::strerror(errno)), "demo");
  for (const InvalidMesh& m : invalid->meshes) {
    st = write_static_mesh(bad_dir + "/" + m.name, m.mesh);
    if (!st.ok()) return report(st, "demo");
  }
  std::string expected = "# stream\tstatic mesh\trule\telement\tbyte offset\n";
  for (const InvalidStream& b : invalid->streams) {
    st = write_file_atomic(bad_dir + "/" + b.name + ".famc", b.bytes);
    if (!st.ok()) return report(st, "demo");
    expected += b.name + ".famc\t" + (b.mesh.empty() ? "../demo.static.wrl" : b.mesh) + "\t" +
                b.rule + "\t" + b.element + "\t" + std::to_string(b.byte_offset) + "\n";
  }
  st = write_file_atomic(bad_dir + "/expected.tsv", expected);
  if (!st.ok()) return report(st, "demo");

  // Decode and validate, as a user would next.
  const std::string decoded_path = dir + "/demo.decoded.txt";
  decoder::CanonicalTextSink decoded_sink(decoded_path, *mesh);
  auto decoded = decoder::decode_stream(again->data(), again->size(), *mesh, {}, decoded_sink);
  if (!decoded.ok()) return report(decoded.status(), stream_path);
  const ValidationReport valid = validate_stream(again->data(), again->size(), &*mesh);
  if (!valid.conforms())
    return report(Status(StatusCode::kInvalidStream, valid.violations[0].message), stream_path);

  std::printf("== famc info %s\n%s\n== famc trace %s (also in %s)\n%s", stream_path.c_str(),
              summary.c_str(), stream_path.c_str(), trace_path.c_str(), trace.text.c_str());
  std::printf("\n== famc decode %s -o %s\n%zu segment(s), %zu frame(s) of %zu vertices decoded\n",
              stream_path.c_str(), decoded_path.c_str(), decoded->segments, decoded->frames,
              mesh->num_vertices());
  std::printf(
      "\n== famc validate %s\n%s conforms: syntax, every CABAC stream consumed exactly, "
      "every decoding rule (static mesh: %s)\n",
      stream_path.c_str(), stream_path.c_str(), mesh_path.c_str());
  std::printf(
      "\nNext: famc trace %s --level symbols   (what each CABAC block decodes to)\n"
      "      famc validate %s/invalid/truncated.famc --static-mesh %s   (a broken one)\n",
      stream_path.c_str(), dir.c_str(), mesh_path.c_str());
  return 0;
}

}  // namespace famc::cli
