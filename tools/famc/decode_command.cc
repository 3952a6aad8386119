// famc decode: the transform 0/1 decoder on the command line.

#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "codec/decoder/decoded_output.h"
#include "codec/decoder/decoder.h"
#include "codec/decoder/level_of_detail.h"
#include "codec/famc_stream.h"
#include "codec/io/file_io.h"
#include "codec/mesh/animation_io.h"
#include "codec/mesh/gltf_writer.h"
#include "codec/mesh/mesh_io.h"
#include "tools/famc/commands.h"
#include "tools/famc/limit_options.h"

namespace famc::cli {

namespace {

bool is_directory(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

int cmd_decode(const Command& c, int argc, char** argv) {
  // Flags without values are taken out before the common option parser sees the rest.
  bool lenient = false, hashes = false;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--lenient")
      lenient = true;
    else if (a == "--frame-hashes")
      hashes = true;
    else
      rest.push_back(argv[i]);
  }
  Args a;
  int rc = 0;
  if (!parse_args(c, static_cast<int>(rest.size()), rest.data(),
                  with_limit_options({"-o", "--static-mesh", "--snr-layers", "--spatial-layers",
                                      "--temporal-layers", "--mesh-format", "--symbols"}),
                  a, rc))
    return rc;
  if (a.positional.size() != 1) return usage_error(c, "expects one STREAM");
  const std::string out = a.option("-o");
  if (out.empty() && !hashes && a.option("--symbols").empty())
    return usage_error(c, "nothing to do: give -o OUT, --frame-hashes or --symbols FILE");

  decoder::DecodeOptions opt;
  opt.lenient = lenient;
  // The next segment decoded while the sink takes one (decoder.cc): it holds a second
  // segment's frames (chicken DCT: peak +3 MiB, still below the decoder's before issue 15),
  // for 15-25 % less wall time.
  opt.overlap_sink = true;
  if (!parse_limit_options(c, a, opt.limits, rc)) return rc;
  if (!a.option("--snr-layers").empty()) {
    char* end = nullptr;
    const long n = std::strtol(a.option("--snr-layers").c_str(), &end, 10);
    if (*end || n < 0 || n > 255) return usage_error(c, "--snr-layers takes a count 0..255");
    opt.snr_layers = static_cast<int>(n);
  }
  for (auto [name, field] : {std::pair<const char*, int*>{"--spatial-layers", &opt.spatial_layers},
                             {"--temporal-layers", &opt.temporal_layers}}) {
    if (a.option(name).empty()) continue;
    char* end = nullptr;
    const long n = std::strtol(a.option(name).c_str(), &end, 10);
    if (*end || n < 1 || n > 16) return usage_error(c, std::string(name) + " takes a count 1..16");
    *field = static_cast<int>(n);
  }

  // Where the frames go, checked before any decoding.
  std::unique_ptr<decoder::FrameSink> file_sink;
  std::string pattern;
  if (!out.empty()) {
    if (ends_with(out, ".txt") || is_gltf_path(out)) {
      // made once the mesh is read
    } else if (out.find('%') != std::string::npos) {
      pattern = out;
    } else if (ends_with(out, "/") || is_directory(out)) {
      const std::string fmt = a.option("--mesh-format", "ply");
      if (fmt != "off" && fmt != "obj" && fmt != "ply" && fmt != "drc" && fmt != "wrl")
        return usage_error(c, "--mesh-format is one of off, obj, ply, drc, wrl");
      if (!is_directory(out))
        return report(Status(StatusCode::kIoError, out + ": no such folder"), "decode");
      pattern = out + (ends_with(out, "/") ? "" : "/") + "frame_%05d." + fmt;
    } else {
      return usage_error(c,
                         "OUT is NAME.txt, NAME.gltf, NAME.glb, a folder, or a pattern such as "
                         "frames/f%04d.ply");
    }
    if (!pattern.empty()) {
      const std::string why = decoder::MeshFramesSink::check_pattern(pattern);
      if (!why.empty()) return usage_error(c, why);
    }
  }

  const std::string& stream = a.positional[0];
  auto bytes = FileBytes::read(stream);
  if (!bytes.ok()) return report(bytes.status(), "decode");
  auto mesh = find_static_mesh(a, stream, true);
  if (!mesh.ok()) return report(mesh.status(), "decode");
  const StaticMesh* m_ptr = &**mesh;

  // Spatial scalability: the output is the level of detail of the first N layers, with its
  // own vertices and connectivity (from the stream's first layered decomposition).
  std::optional<decoder::LevelOfDetail> lod;
  if (opt.spatial_layers > 0) {
    auto l =
        decoder::stream_level_of_detail(bytes->data(), bytes->size(), **mesh, opt.spatial_layers);
    if (!l.ok()) return report(l.status(), stream);
    lod = std::move(*l);
  }
  const StaticMesh& m = lod ? lod->mesh : **mesh;

  decoder::TeeSink sinks;
  if (is_gltf_path(out)) {
    // Uniform keys, one frame a second (the convention of animation_io.h); animated normals
    // and colours go to the morph targets too.
    file_sink = std::make_unique<decoder::GltfSink>(out, m);
    sinks.add(file_sink.get());
  } else if (!out.empty()) {
    if (pattern.empty())
      file_sink = std::make_unique<decoder::CanonicalTextSink>(out, m);
    else
      file_sink = std::make_unique<decoder::MeshFramesSink>(pattern, m);
    sinks.add(file_sink.get());
  }
  decoder::FrameHashSink hash_sink(stdout);
  if (hashes) sinks.add(&hash_sink);
  decoder::SymbolDumpWriter symbols;
  if (!a.option("--symbols").empty()) opt.symbols = &symbols;

  std::optional<decoder::LevelOfDetailSink> lod_sink;
  decoder::FrameSink* first = &sinks;
  if (lod) first = &lod_sink.emplace(*lod, sinks);
  auto result = decoder::decode_stream(bytes->data(), bytes->size(), *m_ptr, opt, *first);
  std::fflush(stdout);
  if (!result.ok()) return report(result.status(), stream);
  for (const decoder::Violation& v : result->violations)
    std::fprintf(stderr, "famc decode: %s: rule broken, decoding went on: %s\n", stream.c_str(),
                 decoder::describe(v).c_str());
  if (opt.symbols) {
    Status st = write_file_atomic(a.option("--symbols"), symbols.text());
    if (!st.ok()) return report(st, "decode");
  }
  return 0;
}

}  // namespace famc::cli
