// famc inspect: the stream analyser page (tools/inspect/report.h). Reads the inputs, builds the
// page, writes it whole or not at all.

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

#include "codec/io/file_io.h"
#include "codec/mesh/animation_io.h"
#include "tools/famc/commands.h"
#include "tools/famc/limit_options.h"
#include "tools/inspect/report.h"

namespace famc::cli {

namespace {

// A count option in [lo, hi]; false (with `rc` set) on a usage error.
bool count_option(const Command& c, const Args& a, const std::string& name, long lo, long hi,
                  long& value, int& rc) {
  const std::string v = a.option(name);
  if (v.empty()) return true;
  char* end = nullptr;
  const long n = std::strtol(v.c_str(), &end, 10);
  if (*end || n < lo || n > hi) {
    rc = usage_error(c, name + " takes a count " + std::to_string(lo) + ".." + std::to_string(hi) +
                            ", not '" + v + "'");
    return false;
  }
  value = n;
  return true;
}

std::string file_name(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

int cmd_inspect(const Command& c, int argc, char** argv) {
  Args a;
  int rc = 0;
  if (!parse_args(c, argc, argv,
                  with_limit_options({"-o", "--static-mesh", "--original", "--level",
                                      "--view-frames", "--threads"}),
                  a, rc))
    return rc;
  if (a.positional.size() != 1) return usage_error(c, "expects one STREAM");
  const std::string out = a.option("-o");
  if (out.empty()) return usage_error(c, "give -o REPORT.html");
  const std::string level = a.option("--level", "syntax");
  if (level != "syntax" && level != "symbols")
    return usage_error(c, "--level is syntax or symbols, not '" + level + "'");
  inspect::ReportInput in;
  if (!parse_limit_options(c, a, in.limits, rc)) return rc;
  long view_frames = 0, threads = 0;
  if (!count_option(c, a, "--view-frames", 1, 1 << 20, view_frames, rc)) return rc;
  if (!count_option(c, a, "--threads", 0, 256, threads, rc)) return rc;

  const std::string& stream = a.positional[0];
  auto bytes = read_file(stream);
  if (!bytes.ok()) return report(bytes.status(), "inspect");
  auto mesh = find_static_mesh(a, stream, level == "symbols");
  if (!mesh.ok()) return report(mesh.status(), "inspect");
  // The mesh find_static_mesh read: given, or NAME.static.wrl beside NAME.famc.
  std::string mesh_name = a.option("--static-mesh");
  if (mesh_name.empty() && mesh->has_value()) {
    const bool famc = stream.size() > 5 && stream.compare(stream.size() - 5, 5, ".famc") == 0;
    mesh_name = stream.substr(0, stream.size() - (famc ? 5 : 0)) + ".static.wrl";
  }

  // The original reads alone when it can (a .wrl has its own mesh), else with the static mesh.
  std::optional<Animation> original;
  const std::string original_path = a.option("--original");
  if (!original_path.empty()) {
    auto anim = read_animation(original_path);
    if (!anim.ok() && !mesh_name.empty()) anim = read_animation(original_path, mesh_name);
    if (!anim.ok()) return report(anim.status(), original_path);
    original = std::move(*anim);
  }
  auto libraries = inspect::find_page_libraries();
  if (!libraries.ok()) return report(libraries.status(), "inspect");

  Status summary_status;
  in.name = file_name(stream);
  in.stream = &*bytes;
  in.mesh = mesh->has_value() ? &**mesh : nullptr;
  in.mesh_name = file_name(mesh_name);
  in.original = original ? &*original : nullptr;
  in.original_name = file_name(original_path);
  in.symbols = level == "symbols";
  in.view_frames = static_cast<size_t>(view_frames);
  in.threads = static_cast<int>(threads);
  in.info = stream_summary(in.name, *bytes, summary_status);
  inspect::ReportStats stats;
  auto page = inspect::build_report(in, *libraries, &stats);
  if (!page.ok()) return report(page.status(), "inspect");
  Status st = write_file_atomic(out, *page);
  if (!st.ok()) return report(st, "inspect");
  std::fprintf(stderr, "famc inspect: %s: %zu bytes, %zu decode(s) in the 3D view, %zu frame(s)\n",
               out.c_str(), page->size(), stats.variants, stats.frames_shown);
  for (const std::string& note : stats.notes)
    std::fprintf(stderr, "famc inspect: %s\n", note.c_str());
  return 0;
}

}  // namespace famc::cli
