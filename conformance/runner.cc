#include "conformance/runner.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <thread>

#include <pugixml.hpp>

#include "codec/decoder/decoded_output.h"
#include "codec/decoder/decoder.h"
#include "codec/decoder/level_of_detail.h"
#include "codec/decoder/md5.h"
#include "codec/encoder/encoder.h"
#include "codec/encoder/named_options.h"
#include "codec/famc_stream.h"
#include "codec/io/file_io.h"
#include "codec/io/float_text.h"
#include "codec/ld/ld_segment_layers.h"
#include "codec/mesh/animation_io.h"
#include "codec/mesh/mesh_io.h"
#include "codec/trace/famc_trace.h"

extern char** environ;

namespace famc::conformance {

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::kSuccess: return "SUCCESS";
    case Verdict::kFail: return "FAIL";
    case Verdict::kError: return "ERROR";
    case Verdict::kNotSupported: return "NOT_SUPPORTED";
    case Verdict::kTimeout: return "TIMEOUT";
  }
  return "?";
}

std::string geometry_text(const Geometry& g) {
  std::string out =
      "frames " + std::to_string(g.frames) + " vertices " + std::to_string(g.vertices) + "\n";
  out.reserve(g.coords.size() * 12 + g.normal_values.size() * 12 + 64);
  append_vectors_text(g.coords.data(), g.coords.size() / 3, out);
  if (g.has_normals) {
    out += "normals " + std::to_string(g.frames) + " count " + std::to_string(g.normals) + "\n";
    append_vectors_text(g.normal_values.data(), g.normal_values.size() / 3, out);
  }
  if (g.has_colors) {
    out += "colors " + std::to_string(g.frames) + " count " + std::to_string(g.colors) + "\n";
    append_vectors_text(g.color_values.data(), g.color_values.size() / 3, out);
  }
  return out;
}

namespace {

using Clock = std::chrono::steady_clock;

std::string md5_of(const std::vector<uint8_t>& bytes) {
  decoder::Md5 m;
  m.update(bytes.data(), bytes.size());
  return m.hex();
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The first "byte N" in an error message, or -1.
int64_t error_offset_of(const std::string& message) {
  size_t pos = 0;
  while ((pos = message.find("byte ", pos)) != std::string::npos) {
    pos += 5;
    size_t end = pos;
    while (end < message.size() && std::isdigit(static_cast<unsigned char>(message[end]))) ++end;
    if (end > pos) return std::strtoll(message.substr(pos, end - pos).c_str(), nullptr, 10);
  }
  return -1;
}

std::string code_name(StatusCode code) {
  switch (code) {
    case StatusCode::kOk: return "ok";
    case StatusCode::kInvalidStream: return "invalid_stream";
    case StatusCode::kTruncated: return "truncated";
    case StatusCode::kInvalidArgument: return "invalid_argument";
    case StatusCode::kIoError: return "io_error";
    case StatusCode::kUnsupported: return "unsupported";
  }
  return "?";
}

std::string text_of(const std::vector<uint8_t>& bytes) {
  return std::string(bytes.begin(), bytes.end());
}

// The parts of a case's judgement, filled by the built-in or the external decoder.
struct Judge {
  explicit Judge(CaseResult& result) : r(result) {}
  CaseResult& r;
  bool error = false;
  std::vector<std::string> errors;

  void fail(const Divergence& d) { r.divergences.push_back(d); }
  void fail(const std::string& check, const std::string& text) {
    Divergence d;
    d.check = check;
    d.text = text;
    r.divergences.push_back(d);
  }
  void cannot_judge(const std::string& why) {
    error = true;
    errors.push_back(why);
  }
  void finish() {
    if (error) {
      r.verdict = Verdict::kError;
      r.message = errors.front();
      for (size_t i = 1; i < errors.size(); ++i) r.message += "; " + errors[i];
    } else if (!r.divergences.empty()) {
      r.verdict = Verdict::kFail;
      r.message = r.divergences.front().text;
      for (size_t i = 1; i < r.divergences.size(); ++i) r.message += "; " + r.divergences[i].text;
    }
  }
};

// The reference expectations of a decode case: checked before anything is decoded.
struct References {
  std::optional<Geometry> geometry;
  double coord_tolerance = 0;
  std::optional<std::string> trace;
};

void load_references(const Case& c, Judge& j, References& refs) {
  if (c.decoded) {
    auto bytes = read_file(c.decoded->path);
    if (!bytes.ok()) {
      j.cannot_judge("reference decoded text: " + bytes.status().message());
    } else if (!c.decoded->md5.empty() && lower(c.decoded->md5) != md5_of(*bytes)) {
      j.cannot_judge("reference decoded text " + c.decoded->path + ": md5 " + md5_of(*bytes) +
                     ", the manifest says " + c.decoded->md5);
    } else {
      auto g = parse_decoded_text(
          std::string_view(reinterpret_cast<const char*>(bytes->data()), bytes->size()),
          c.decoded->path);
      if (!g.ok()) {
        j.cannot_judge("reference decoded text: " + g.status().message());
      } else {
        const double diag = c.decoded->bbox_diag ? *c.decoded->bbox_diag : bbox_diagonal(*g);
        refs.coord_tolerance = c.decoded->coord_tolerance ? *c.decoded->coord_tolerance
                                                          : c.decoded->coord_tolerance_bbox * diag;
        refs.geometry = std::move(*g);
      }
    }
  }
  if (c.trace) {
    auto bytes = read_file(*c.trace);
    if (!bytes.ok())
      j.cannot_judge("reference trace: " + bytes.status().message());
    else
      refs.trace = text_of(*bytes);
  }
}

void judge_geometry(const Case& c, const References& refs, Geometry& actual, Judge& j) {
  if (!refs.geometry) return;
  if (!refs.geometry->has_colors) {
    actual.has_colors = false;
    actual.colors = 0;
    actual.color_values.clear();
  }
  auto d = compare_geometry(actual, *refs.geometry, refs.coord_tolerance,
                            c.decoded->normal_tolerance, c.decoded->color_tolerance, &j.r.stats);
  if (d) j.fail(*d);
}

void judge_rejection(const Case& c, const std::string& message, const std::string& code, Judge& j) {
  const ErrorExpectation& x = *c.error;
  j.r.error_message = message;
  j.r.error_offset = error_offset_of(message);
  j.r.error_code = code;
  j.r.checks.push_back("rejection");
  if (!x.contains.empty() && message.find(x.contains) == std::string::npos)
    j.fail("rejection",
           "rejection: the error '" + message + "' does not contain '" + x.contains + "'");
  if (x.offset >= 0 && j.r.error_offset != x.offset)
    j.fail("rejection", "rejection: the error names byte " + std::to_string(j.r.error_offset) +
                            ", expected byte " + std::to_string(x.offset) + " ('" + message + "')");
  if (!x.code.empty() && !code.empty() && code != x.code)
    j.fail("rejection", "rejection: error code " + code + ", expected " + x.code);
}

// ------------------------------------------------------------------ the built-in decoder

// `given_mesh`: the static mesh, else the case's file. `decoded_out`: also decode without a
// reference, and keep the geometry (encoder cases compare it with their reconstruction).
void run_builtin(const Case& c, const std::vector<uint8_t>& bytes, const RunOptions& options,
                 int decode_threads, Judge& j, const StaticMesh* given_mesh = nullptr,
                 Geometry* decoded_out = nullptr) {
  CaseResult& r = j.r;
  References refs;
  if (c.type != CaseType::kInvalid) load_references(c, j, refs);
  // --generate decodes even when the old expectations are missing or broken.
  if (j.error && !options.keep_outputs) return;

  std::optional<StaticMesh> mesh;
  if (given_mesh) {
    mesh = *given_mesh;
  } else if (!c.mesh.empty()) {
    auto m = read_static_mesh(c.mesh);
    if (!m.ok()) return j.cannot_judge("static mesh: " + m.status().message());
    mesh = std::move(*m);
  }

  decoder::DecodeOptions opt;
  opt.snr_layers = c.options.snr_layers;
  opt.spatial_layers = c.options.spatial_layers;
  opt.temporal_layers = c.options.temporal_layers;
  opt.lenient = c.options.lenient;
  opt.threads = decode_threads;

  if (c.type == CaseType::kInvalid) {
    Status st;
    if (mesh) {
      decoder::NullSink sink;
      auto res = decoder::decode_stream(bytes.data(), bytes.size(), *mesh, opt, sink);
      st = res.status();
    } else {
      st = read_stream(bytes.data(), bytes.size()).status();
    }
    if (st.ok()) return j.fail("rejection", "rejection: the decoder accepted the stream");
    return judge_rejection(c, st.message(), code_name(st.code()), j);
  }

  if (c.roundtrip) {
    r.checks.push_back("roundtrip");
    auto parsed = read_stream(bytes.data(), bytes.size());
    std::vector<uint8_t> out;
    Status st = parsed.ok() ? write_stream(*parsed, out) : parsed.status();
    if (!st.ok()) {
      j.fail("roundtrip", "roundtrip: " + st.message());
    } else if (auto d =
                   compare_bytes(out.data(), out.size(), bytes.data(), bytes.size(), "roundtrip")) {
      j.fail(*d);
    }
  }

  if (refs.trace || options.keep_outputs) {
    TraceResult t = trace_stream(bytes.data(), bytes.size(), mesh ? &*mesh : nullptr);
    if (refs.trace) {
      r.checks.push_back("trace");
      if (auto d = compare_traces(t.text, *refs.trace)) {
        if (!t.status.ok()) d->text += " (the trace stopped: " + t.status.message() + ")";
        j.fail(*d);
      }
    }
    if (t.status.ok() && options.keep_outputs) r.trace_text = std::move(t.text);
  }

  if (!refs.geometry && !options.keep_outputs && !decoded_out) return;
  if (!mesh) return j.cannot_judge("decoding needs a static mesh (<mesh path=...>)");
  // Spatial scalability: the level of detail of the first N layers (as `famc decode`).
  std::optional<decoder::LevelOfDetail> lod;
  if (opt.spatial_layers > 0) {
    auto parsed = read_stream(bytes.data(), bytes.size());
    if (parsed.ok()) {
      for (const AnimationSegment& seg : parsed->segments) {
        if (seg.transformType < 2 || !seg.LD.newLayeredDecompositionNeeded) continue;
        auto d = ld_segment_decomposition(seg.LD, *mesh, nullptr);
        if (d.ok() && opt.spatial_layers < static_cast<int>((*d)->layers.size())) {
          auto l = decoder::level_of_detail(*mesh, **d, opt.spatial_layers);
          if (l.ok()) lod = std::move(*l);
        }
        break;
      }
    }
  }
  decoder::AnimationCollector frames;
  frames.mesh = lod ? &lod->mesh : &*mesh;
  std::optional<decoder::LevelOfDetailSink> lod_sink;
  decoder::FrameSink* sink = &frames;
  if (lod) sink = &lod_sink.emplace(*lod, frames);
  r.checks.push_back("decoded");
  auto res = decoder::decode_stream(bytes.data(), bytes.size(), *mesh, opt, *sink);
  if (!res.ok()) {
    r.error_message = res.status().message();
    r.error_offset = error_offset_of(res.status().message());
    return j.fail("decoder", "decoder: the stream was rejected: " + res.status().message() + " (" +
                                 code_name(res.status().code()) + ")");
  }
  Geometry g;
  g.frames = frames.layout.frames;
  g.vertices = frames.layout.vertices;
  g.coords = std::move(frames.coords);
  g.has_normals = frames.layout.normals_animated;
  g.normals = g.has_normals ? frames.layout.normals : 0;
  g.normal_values = std::move(frames.normals);
  g.has_colors = frames.layout.colors_animated;
  g.colors = g.has_colors ? frames.layout.colors : 0;
  g.color_values = std::move(frames.colors);
  if (options.keep_outputs) {
    Geometry canonical = g;
    canonical.has_colors = false;  // the canonical text has no colours (CanonicalTextSink)
    r.decoded_text = geometry_text(canonical);
    r.bbox_diag = bbox_diagonal(g);
  }
  if (decoded_out) *decoded_out = g;
  judge_geometry(c, refs, g, j);
}

// --------------------------------------------------------------- an external decoder

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char ch : s) {
    if (ch == '\'')
      out += "'\\''";
    else
      out += ch;
  }
  return out + "'";
}

std::string option_flags(const DecodeSettings& o) {
  std::string s;
  if (o.snr_layers >= 0) s += " --snr-layers " + std::to_string(o.snr_layers);
  if (o.spatial_layers > 0) s += " --spatial-layers " + std::to_string(o.spatial_layers);
  if (o.temporal_layers > 0) s += " --temporal-layers " + std::to_string(o.temporal_layers);
  if (o.lenient) s += " --lenient";
  return s.empty() ? s : s.substr(1);
}

std::string expand_template(const std::string& t,
                            const std::vector<std::pair<std::string, std::string>>& values) {
  std::string out;
  size_t i = 0;
  while (i < t.size()) {
    bool done = false;
    if (t[i] == '{') {
      for (const auto& [key, value] : values) {
        if (t.compare(i, key.size(), key) == 0) {
          out += value;
          i += key.size();
          done = true;
          break;
        }
      }
    }
    if (!done) out += t[i++];
  }
  return out;
}

struct ProcessResult {
  bool started = false, timed_out = false;
  int exit_code = -1;  // or 128 + signal
  std::string error;
};

ProcessResult run_command(const std::string& command, const std::string& out_path,
                          const std::string& err_path, double timeout_seconds) {
  ProcessResult pr;
  posix_spawn_file_actions_t fa;
  posix_spawnattr_t attr;
  posix_spawn_file_actions_init(&fa);
  posix_spawnattr_init(&attr);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  std::string sh = "/bin/sh", dash_c = "-c", cmd = command;
  char* argv[] = {sh.data(), dash_c.data(), cmd.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, "/bin/sh", &fa, &attr, argv, environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) {
    pr.error = std::string("cannot start /bin/sh: ") + std::strerror(rc);
    return pr;
  }
  pr.started = true;
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_seconds);
  int status = 0;
  auto sleep = std::chrono::milliseconds(1);
  for (;;) {
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) {
      pr.error = std::string("waitpid: ") + std::strerror(errno);
      return pr;
    }
    if (timeout_seconds > 0 && Clock::now() >= deadline) {
      ::kill(-pid, SIGKILL);
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      pr.timed_out = true;
      return pr;
    }
    std::this_thread::sleep_for(sleep);
    sleep = std::min(sleep * 2, std::chrono::milliseconds(20));
  }
  // The shell may have left children of its own in the group.
  ::kill(-pid, SIGKILL);
  if (WIFEXITED(status))
    pr.exit_code = WEXITSTATUS(status);
  else if (WIFSIGNALED(status))
    pr.exit_code = 128 + WTERMSIG(status);
  return pr;
}

std::string tail_of(const std::string& text, size_t max_chars) {
  std::string t = text;
  while (!t.empty() && (t.back() == '\n' || t.back() == '\r')) t.pop_back();
  if (t.size() > max_chars) t = "..." + t.substr(t.size() - max_chars);
  return t;
}

std::string last_line(const std::string& text) {
  std::string t = tail_of(text, text.size());
  const size_t nl = t.rfind('\n');
  return nl == std::string::npos ? t : t.substr(nl + 1);
}

void run_external(const Case& c, const std::string& work_dir, const RunOptions& options,
                  double timeout, Judge& j, Geometry* decoded_out = nullptr) {
  CaseResult& r = j.r;
  References refs;
  if (c.type != CaseType::kInvalid) load_references(c, j, refs);
  // --generate decodes even when the old expectations are missing or broken.
  if (j.error && !options.keep_outputs) return;
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(work_dir, ec);
  if (ec) return j.cannot_judge("cannot create " + work_dir + ": " + ec.message());
  const std::string out = work_dir + "/decoded.txt", trace = work_dir + "/trace.tsv";
  const std::string cmd =
      expand_template(options.decoder_cmd, {{"{stream}", shell_quote(c.stream)},
                                            {"{mesh}", shell_quote(c.mesh)},
                                            {"{out}", shell_quote(out)},
                                            {"{trace}", shell_quote(trace)},
                                            {"{options}", option_flags(c.options)},
                                            {"{name}", shell_quote(c.name)}});
  const bool wants_trace = options.decoder_cmd.find("{trace}") != std::string::npos;
  ProcessResult pr = run_command(cmd, work_dir + "/stdout", work_dir + "/stderr", timeout);
  std::string err;
  if (auto e = read_file(work_dir + "/stderr"); e.ok()) err = text_of(*e);
  r.decoder_log = tail_of(err, 2000);
  if (!pr.started) return j.cannot_judge(pr.error);
  if (pr.timed_out) {
    r.verdict = Verdict::kTimeout;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", timeout);
    r.message = std::string("the decoder ran past the timeout of ") + buf + " s";
    return;
  }
  if (c.type == CaseType::kInvalid) {
    if (pr.exit_code == 0) return j.fail("rejection", "rejection: the decoder exited with 0");
    return judge_rejection(c, last_line(err), "", j);
  }
  if (pr.exit_code != 0)
    return j.fail("decoder", "decoder: exited with " + std::to_string(pr.exit_code) +
                                 (err.empty() ? std::string() : ": " + last_line(err)));
  if (refs.trace || (options.keep_outputs && wants_trace)) {
    if (!wants_trace) {
      // The trace is not asked of this decoder.
    } else if (auto t = read_file(trace); !t.ok()) {
      if (refs.trace) j.fail("trace", "trace: the decoder wrote no trace to {trace}");
    } else {
      if (refs.trace) {
        r.checks.push_back("trace");
        if (auto d = compare_traces(text_of(*t), *refs.trace)) j.fail(*d);
      }
      if (options.keep_outputs) r.trace_text = text_of(*t);
    }
  }
  if (!refs.geometry && !options.keep_outputs && !decoded_out) return;
  r.checks.push_back("decoded");
  auto bytes = read_file(out);
  if (!bytes.ok()) return j.fail("decoder", "decoder: wrote no decoded text to {out}");
  auto g = parse_decoded_text(
      std::string_view(reinterpret_cast<const char*>(bytes->data()), bytes->size()),
      "decoder output");
  if (!g.ok()) return j.fail("decoder", "decoder output: " + g.status().message());
  if (options.keep_outputs) {
    r.decoded_text = text_of(*bytes);
    r.bbox_diag = bbox_diagonal(*g);
  }
  if (decoded_out) *decoded_out = *g;
  judge_geometry(c, refs, *g, j);
}

bool selected(const Case& c, const RunOptions& o) {
  if (o.only.empty()) return true;
  for (const std::string& s : o.only)
    if (c.name == s || c.name.find(s) != std::string::npos) return true;
  return false;
}

// The stream's md5 against the manifest's; `expected_path` (optional) is a copy of the
// expected stream, for the first differing byte.
void check_stream_md5(const Case& c, const std::vector<uint8_t>& bytes,
                      const std::string& expected_path, Judge& j) {
  CaseResult& r = j.r;
  r.stream_md5 = md5_of(bytes);
  if (c.stream_md5.empty()) return;
  r.checks.push_back("stream-md5");
  if (lower(c.stream_md5) == r.stream_md5) return;
  Divergence d;
  std::string where;
  if (!expected_path.empty()) {
    auto ref = read_file(expected_path);
    if (!ref.ok()) {
      j.cannot_judge("reference stream: " + ref.status().message());
    } else if (auto b = compare_bytes(bytes.data(), bytes.size(), ref->data(), ref->size(),
                                      "stream-md5")) {
      d = *b;
      where = "; " + b->text.substr(std::string("stream-md5: ").size());
    }
  }
  d.check = "stream-md5";
  d.text = "stream-md5: " + r.stream_md5 + ", expected " + c.stream_md5 + " (" +
           std::to_string(bytes.size()) + " bytes" + where + ")";
  j.fail(d);
}

// An encoder case: the built-in encoder on the input, the stream's md5, then the stream
// decoded (by the decoder under test) and judged as a decode case's, and against the
// encoder's own reconstruction, which the decoder must reproduce bit for bit.
void run_encode(const Case& c, const RunOptions& options, int threads, const std::string& work_dir,
                double timeout, Judge& j) {
  CaseResult& r = j.r;
  auto anim = read_animation(c.input, c.mesh);
  if (!anim.ok()) return j.cannot_judge("input: " + anim.status().message());
  encoder::EncodeOptions o;
  o.threads = threads;  // the stream does not depend on it; the case may still set it
  auto parsed = encoder::apply_named_options(c.encoder_options, o);
  if (!parsed.ok()) return j.cannot_judge("encoder options: " + parsed.status().message());
  encoder::resolve_relative_error(*parsed, anim->mesh.coords, o);
  r.checks.push_back("encoder");
  auto res = encoder::encode_animation(*anim, o);
  if (!res.ok())
    return j.fail("encoder", "encoder: " + res.status().message() + " (" +
                                 code_name(res.status().code()) + ")");
  const std::string expected_path = !c.stream.empty() ? c.stream : c.stream_reference;
  check_stream_md5(c, res->stream, expected_path, j);
  if (options.keep_outputs) r.stream_bytes = res->stream;
  if (j.error && !options.keep_outputs) return;

  Geometry decoded;
  const size_t failed = r.divergences.size();
  if (options.decoder_cmd.empty()) {
    run_builtin(c, res->stream, options, threads, j, &anim->mesh, &decoded);
  } else {
    // The other decoder reads files: the stream and its static mesh, as famc encode writes them.
    std::error_code ec;
    std::filesystem::create_directories(work_dir, ec);
    Case written = c;
    written.stream = work_dir + "/encoded.famc";
    written.mesh = work_dir + "/encoded.static.wrl";
    if (Status st = write_file_atomic(written.stream, res->stream); !st.ok())
      return j.cannot_judge(st.message());
    if (Status st = write_static_mesh(written.mesh, anim->mesh); !st.ok())
      return j.cannot_judge(st.message());
    run_external(written, work_dir + "/decode", options, timeout, j, &decoded);
  }
  if (r.verdict == Verdict::kTimeout || j.error) return;
  for (size_t i = failed; i < r.divergences.size(); ++i)
    if (r.divergences[i].check == "decoder") return;  // nothing decoded to compare
  Geometry reconstruction;
  reconstruction.frames = anim->frames;
  reconstruction.vertices = anim->vertices();
  reconstruction.coords = res->coords;
  reconstruction.has_normals = !res->normals.empty();
  reconstruction.normals = reconstruction.has_normals ? anim->mesh.num_normals() : 0;
  reconstruction.normal_values = res->normals;
  // The canonical text of another decoder has no colours.
  reconstruction.has_colors = !res->colors.empty() && decoded.has_colors;
  reconstruction.colors = reconstruction.has_colors ? anim->mesh.num_colors() : 0;
  if (reconstruction.has_colors) reconstruction.color_values = res->colors;
  r.checks.push_back("reconstruction");
  if (auto d = compare_geometry(decoded, reconstruction, 0, 0, 0, nullptr)) {
    d->text =
        "reconstruction: the decoder's output is not the encoder's reconstruction: " + d->text;
    d->check = "reconstruction";
    j.fail(*d);
  }
}

CaseResult run_one(const Suite& suite, const Case& c, const RunOptions& options, int decode_threads,
                   const std::string& work_dir) {
  const auto start = Clock::now();
  CaseResult r;
  r.name = c.name;
  r.type = c.type;
  Judge j(r);
  const double timeout = options.timeout_seconds > 0
                             ? options.timeout_seconds
                             : (c.timeout_seconds > 0 ? c.timeout_seconds : suite.timeout_seconds);
  if (c.type == CaseType::kEncode) {
    run_encode(c, options, decode_threads, work_dir, timeout, j);
  } else if (auto bytes = read_file(c.stream); !bytes.ok()) {
    j.cannot_judge("stream: " + bytes.status().message());
  } else {
    check_stream_md5(c, *bytes, c.stream_reference, j);
    if (options.decoder_cmd.empty())
      run_builtin(c, *bytes, options, decode_threads, j);
    else
      run_external(c, work_dir, options, timeout, j);
  }
  if (r.verdict != Verdict::kTimeout && r.verdict != Verdict::kNotSupported) j.finish();
  r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return r;
}

std::string make_work_root() {
  const char* tmp = std::getenv("TMPDIR");
  std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/famc-conform-XXXXXX";
  if (!::mkdtemp(pattern.data())) return "";
  return pattern;
}

}  // namespace

CaseResult run_case(const Suite& suite, const Case& c, const RunOptions& options) {
  const std::string root = options.decoder_cmd.empty() ? "" : make_work_root();
  CaseResult res = run_one(suite, c, options, 0, root + "/0");
  if (!root.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(root, ec);
  }
  return res;
}

std::vector<CaseResult> run_suite(const Suite& suite, const RunOptions& options) {
  std::vector<const Case*> cases;
  for (const Case& c : suite.cases)
    if (selected(c, options)) cases.push_back(&c);
  std::vector<CaseResult> results(cases.size());
  int jobs =
      options.jobs > 0 ? options.jobs : static_cast<int>(std::thread::hardware_concurrency());
  jobs = std::max(1, std::min<int>(jobs, static_cast<int>(std::max<size_t>(cases.size(), 1))));
  const int decode_threads = jobs > 1 ? 1 : 0;
  std::string root;
  if (!options.decoder_cmd.empty()) root = make_work_root();
  std::atomic<size_t> next{0};
  std::mutex mu;
  auto worker = [&] {
    for (;;) {
      const size_t i = next.fetch_add(1);
      if (i >= cases.size()) return;
      const std::string dir = root + "/" + std::to_string(i);
      CaseResult r = root.empty() && !options.decoder_cmd.empty()
                         ? CaseResult{}
                         : run_one(suite, *cases[i], options, decode_threads, dir);
      if (root.empty() && !options.decoder_cmd.empty()) {
        r.name = cases[i]->name;
        r.type = cases[i]->type;
        r.verdict = Verdict::kError;
        r.message = "cannot create a temporary folder";
      }
      if (!root.empty()) {
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
      }
      std::lock_guard<std::mutex> lock(mu);
      results[i] = std::move(r);
      if (options.on_case) options.on_case(results[i]);
    }
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < jobs; ++t) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  if (!root.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(root, ec);
  }
  return results;
}

Summary summarize(const std::vector<CaseResult>& results, double seconds) {
  Summary s;
  s.seconds = seconds;
  for (const CaseResult& r : results) {
    ++s.total;
    s.values += r.stats.values;
    s.exact += r.stats.exact;
    switch (r.verdict) {
      case Verdict::kSuccess: ++s.success; break;
      case Verdict::kFail: ++s.fail; break;
      case Verdict::kError: ++s.error; break;
      case Verdict::kNotSupported: ++s.not_supported; break;
      case Verdict::kTimeout: ++s.timeout; break;
    }
  }
  return s;
}

// ------------------------------------------------------------------------------ generate

namespace {

pugi::xml_node child_or_new(pugi::xml_node parent, const char* name) {
  pugi::xml_node n = parent.child(name);
  return n ? n : parent.append_child(name);
}

void set_attr(pugi::xml_node n, const char* name, const std::string& value) {
  pugi::xml_attribute a = n.attribute(name);
  if (!a) a = n.append_attribute(name);
  a.set_value(value.c_str());
}

Status write_expectation(const std::string& path, const std::string& text, bool force,
                         std::vector<std::string>* log) {
  if (auto old = read_file(path); old.ok()) {
    if (text_of(*old) == text) return Status();
    if (!force)
      return Status(StatusCode::kIoError,
                    path + ": exists and differs from the decoder's output (give --force)");
  }
  FAMC_TRY(write_file_atomic(path, text));
  if (log) log->push_back("wrote " + path);
  return Status();
}

}  // namespace

Status generate_suite(const Suite& suite, const std::vector<CaseResult>& results,
                      const std::string& out_path, bool force, std::vector<std::string>* log) {
  FAMC_ASSIGN_OR_RETURN(std::vector<uint8_t> xml, read_file(suite.path));
  pugi::xml_document doc;
  if (!doc.load_buffer(xml.data(), xml.size(), pugi::parse_default | pugi::parse_comments))
    return Status(StatusCode::kInvalidArgument, suite.path + ": cannot parse");
  pugi::xml_node root = doc.document_element();
  for (pugi::xml_node n : root.children("case")) {
    const std::string name = n.attribute("name").value();
    const CaseResult* r = nullptr;
    for (const CaseResult& x : results)
      if (x.name == name) r = &x;
    if (!r) continue;
    if (!r->stream_md5.empty()) set_attr(child_or_new(n, "stream"), "md5", r->stream_md5);
    if (r->type == CaseType::kEncode) {
      pugi::xml_node s = n.child("stream");
      if (s && s.attribute("path") && !r->stream_bytes.empty()) {
        const std::string spath =
            resolve_path(suite.base_dir, expand_variables(s.attribute("path").value()));
        FAMC_TRY(write_expectation(spath, text_of(r->stream_bytes), force, log));
      }
      // Only the expectations the case asks for: its decode case may hold the others.
      if (!n.child("decoded") && !n.child("trace")) continue;
    }
    if (r->type == CaseType::kInvalid) {
      if (!r->error_message) {
        if (log) log->push_back(name + ": the decoder accepted the stream; no <error> written");
        continue;
      }
      pugi::xml_node e = child_or_new(n, "error");
      set_attr(e, "contains", *r->error_message);
      if (r->error_offset >= 0) set_attr(e, "offset", std::to_string(r->error_offset));
      if (!r->error_code.empty()) set_attr(e, "code", r->error_code);
      continue;
    }
    if (!r->decoded_text) {
      if (log)
        log->push_back(name + ": no decoded output (" +
                       (r->message.empty() ? std::string("?") : r->message) + ")");
      continue;
    }
    pugi::xml_node d = child_or_new(n, "decoded");
    if (!d.attribute("path")) set_attr(d, "path", name + ".decoded.txt");
    const std::string dpath =
        resolve_path(suite.base_dir, expand_variables(d.attribute("path").value()));
    FAMC_TRY(write_expectation(dpath, *r->decoded_text, force, log));
    set_attr(d, "md5", decoder::md5_hex(*r->decoded_text));
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.6g", r->bbox_diag);
    set_attr(d, "bbox-diag", buf);
    if (!d.attribute("coord-tolerance") && !d.attribute("coord-tolerance-bbox"))
      set_attr(d, "coord-tolerance-bbox", "1e-6");
    if (!d.attribute("normal-tolerance")) set_attr(d, "normal-tolerance", "1e-5");
    if (r->trace_text) {
      pugi::xml_node t = child_or_new(n, "trace");
      if (!t.attribute("path")) set_attr(t, "path", name + ".trace.tsv");
      const std::string tpath =
          resolve_path(suite.base_dir, expand_variables(t.attribute("path").value()));
      FAMC_TRY(write_expectation(tpath, *r->trace_text, force, log));
    }
  }
  std::ostringstream os;
  doc.save(os, "  ", pugi::format_default, pugi::encoding_utf8);
  const std::string target = out_path.empty() ? suite.path : out_path;
  FAMC_TRY(write_file_atomic(target, os.str()));
  if (log) log->push_back("wrote " + target);
  return Status();
}

}  // namespace famc::conformance
