// famc bench: the project's encoder against the reference encoder's streams.
//   rd     the compression table of issue #6: for each reference case, our stream at the
//          reference's max error, decoded by our decoder and measured (codec/metrics), with
//          its target ratio; exit 1 when a target is missed, so that it works as a check.
//   speed  encoder speed against the reference encoder's published timings (bench_speed.cc).
//   decode decoder speed end to end against the reference decoder's (bench_decode.cc).
// Without the shared material each prints "skipped" and exits 0.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "codec/encoder/encoder.h"
#include "codec/io/file_io.h"
#include "codec/mesh/animation_io.h"
#include "codec/mesh/draco_frames.h"
#include "codec/mesh/mesh_io.h"
#include "codec/mesh/meshopt_frames.h"
#include "codec/mesh/synthetic_animation.h"
#include "codec/metrics/metrics.h"
#include "tools/famc/bench_util.h"
#include "tools/famc/commands.h"
#include "tools/famc/json_text.h"

namespace famc::cli {

namespace {

using bench::Common;
using bench::exists;
using bench::mode_name;
using bench::si;

// The reference encoder's published timing (bench_util.h), 0 when there is none.
double published_seconds(const std::string& model, int transform) {
  const bench::EncoderTiming* t = bench::encoder_timing(model, transform);
  return t ? t->seconds : 0;
}

using TsvRow = std::map<std::string, std::string>;

// case name -> row, by the header's column names.
StatusOr<std::map<std::string, TsvRow>> read_cases(const std::string& path) {
  FAMC_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, read_file(path));
  std::vector<std::vector<std::string>> lines;
  std::vector<std::string> fields(1);
  for (uint8_t b : bytes) {
    if (b == '\r') continue;
    if (b == '\n') {
      if (!(fields.size() == 1 && fields[0].empty())) lines.push_back(std::move(fields));
      fields.assign(1, "");
    } else if (b == '\t') {
      fields.emplace_back();
    } else {
      fields.back().push_back(static_cast<char>(b));
    }
  }
  if (!(fields.size() == 1 && fields[0].empty())) lines.push_back(std::move(fields));
  if (lines.empty() || lines[0].empty() || lines[0][0] != "case")
    return Status(StatusCode::kInvalidArgument, path + ": no header line starting with 'case'");
  std::map<std::string, TsvRow> rows;
  for (size_t i = 1; i < lines.size(); ++i) {
    if (lines[i].size() != lines[0].size())
      return Status(StatusCode::kInvalidArgument,
                    path + ":" + std::to_string(i + 1) + ": " + std::to_string(lines[i].size()) +
                        " fields, the header has " + std::to_string(lines[0].size()));
    TsvRow row;
    for (size_t k = 0; k < lines[0].size(); ++k) row[lines[0][k]] = lines[i][k];
    rows[lines[i][0]] = std::move(row);
  }
  return rows;
}

StatusOr<double> number(const TsvRow& row, const std::string& column, const std::string& where) {
  auto it = row.find(column);
  if (it == row.end())
    return Status(StatusCode::kInvalidArgument, where + ": no column '" + column + "'");
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  if (it->second.empty() || *end != '\0' || !std::isfinite(v))
    return Status(StatusCode::kInvalidArgument,
                  where + ": " + column + " '" + it->second + "' is not a number");
  return v;
}

// One encoding of an input, decoded by our decoder and measured against the input.
struct Measured {
  size_t bytes = 0;
  double max_abs = 0, rmse = 0, kg = 0;
  double seconds = 0, vertex_frames_per_second = 0;
  int transform = 0, clusters = 0;
  bool matches_decoder = true;  // the encoder's reconstruction is what the decoder outputs
};

// Decoded coordinates measured against the input: their bytes, errors and coding time.
StatusOr<Measured> measure_coords(const Animation& input, const std::vector<float>& coords,
                                  size_t bytes, double seconds) {
  Animation decoded = input;
  decoded.coords = coords;
  FAMC_ASSIGN_OR_RETURN(metrics::CoordinateErrors e, metrics::coordinate_errors(input, decoded));
  Measured m;
  m.bytes = bytes;
  m.max_abs = e.max_abs;
  m.rmse = e.rmse;
  m.kg = e.kg;
  m.seconds = seconds;
  const double vf = double(input.vertices()) * double(input.frames);
  m.vertex_frames_per_second = seconds > 0 ? vf / seconds : 0;
  return m;
}

StatusOr<Measured> encode_and_measure(const Animation& input, const encoder::EncodeOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  FAMC_ASSIGN_OR_RETURN(encoder::EncodeResult r, encoder::encode_animation(input, o));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  FAMC_ASSIGN_OR_RETURN(
      Animation decoded,
      metrics::decode_animation(r.stream.data(), r.stream.size(), input.mesh, o.threads));
  FAMC_ASSIGN_OR_RETURN(Measured m,
                        measure_coords(input, decoded.coords, r.stream.size(), seconds));
  m.transform = r.transform;
  m.clusters = r.clusters;
  m.matches_decoder = r.coords == decoded.coords;
  return m;
}

// Draco per frame at the fewest position bits (8 to 20) whose max error is within `e`, and
// meshopt's morph targets at `e`.
StatusOr<Measured> draco_within(const Animation& input, double e) {
  for (int bits = 8; bits <= 20; ++bits) {
    const auto t0 = std::chrono::steady_clock::now();
    FAMC_ASSIGN_OR_RETURN(DracoFramesResult d, draco_frames(input, bits));
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    FAMC_ASSIGN_OR_RETURN(Measured m, measure_coords(input, d.coords, d.bytes, s));
    if (m.max_abs <= e) return m;
  }
  return Status(StatusCode::kInvalidArgument, "Draco: no position bits up to 20 within the error");
}

StatusOr<Measured> meshopt_within(const Animation& input, double e) {
  const auto t0 = std::chrono::steady_clock::now();
  FAMC_ASSIGN_OR_RETURN(MeshoptFramesResult d, meshopt_frames(input, e));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return measure_coords(input, d.coords, d.bytes, s);
}

// A model of the rd table: its input and where its reference streams and cases are.
struct Model {
  std::string name;
  std::string input, input_mesh;  // input_mesh "" = found beside the input
  std::string streams;            // folder of <case>.famc (and <case>.static.wrl or the model's)
  std::string stream_mesh;        // "" = <case>.static.wrl
  const std::map<std::string, TsvRow>* cases = nullptr;
  double target_transform_coding = 0;  // ratio for DCT and lifting
  bool auto_row = false;
};

struct RdRow {
  std::string name, model, mode;
  int transform = 0;
  double allowed = 0;  // E
  size_t ref_bytes = 0;
  double ref_max_abs = 0, ref_kg = NAN;
  std::string ref_mode;  // auto rows: the reference compared with
  double target = 0;     // 0: a baseline's row, for the record (no target)
  std::optional<Measured> ours;
  double ratio = NAN;
  bool pass = false;
  double published = 0;
  std::string error;
};

void print_rd_header() {
  std::printf("%-18s %-9s %9s %11s %9s %11s %6s %6s %9s %9s %5s %8s %7s %8s  %s\n", "case", "mode",
              "ref_bytes", "ref_maxerr", "bytes", "maxerr", "ratio", "target", "kg", "ref_kg", "K",
              "enc_s", "vf/s", "speedup", "result");
}

void print_rd_row(const RdRow& r) {
  if (!r.ours) {
    std::printf("%-18s %-9s %9zu %11.6g %9s %11s %6s %6.2f %9s %9s %5s %8s %7s %8s  FAIL: %s\n",
                r.name.c_str(), r.mode.c_str(), r.ref_bytes, r.ref_max_abs, "-", "-", "-", r.target,
                "-", "-", "-", "-", "-", "-", r.error.c_str());
    return;
  }
  const Measured& m = *r.ours;
  char speedup[32] = "-";
  if (r.published > 0 && m.seconds > 0)
    std::snprintf(speedup, sizeof speedup, "%.1fx", r.published / m.seconds);
  char ref_kg[32] = "-";
  if (std::isfinite(r.ref_kg)) std::snprintf(ref_kg, sizeof ref_kg, "%.6g", r.ref_kg);
  std::string mode = r.mode;
  if (r.transform == -1) mode += "=" + std::string(mode_name(m.transform));
  std::string result = r.target <= 0 ? "baseline" : r.pass ? "pass" : "FAIL";
  if (r.target > 0 && !r.pass && m.max_abs > r.allowed) result += " (max error)";
  if (!r.ref_mode.empty()) result += " vs ref " + r.ref_mode;
  if (!m.matches_decoder) result += " [reconstruction != decoder]";
  std::printf("%-18s %-9s %9zu %11.6g %9zu %11.6g %6.3f %6.2f %9.6g %9s %5d %8.2f %7s %8s  %s\n",
              r.name.c_str(), mode.c_str(), r.ref_bytes, r.ref_max_abs, m.bytes, m.max_abs, r.ratio,
              r.target, m.kg, ref_kg, m.clusters, m.seconds, si(m.vertex_frames_per_second).c_str(),
              speedup, result.c_str());
}

std::string rd_row_json(const RdRow& r) {
  std::string o =
      "    {\"case\": " + json_string(r.name) + ", \"model\": " + json_string(r.model) +
      ", \"mode\": " + json_string(r.mode) + ", \"transform\": " + std::to_string(r.transform) +
      ", \"max_error_allowed\": " + json_number(r.allowed) +
      ", \"ref_bytes\": " + std::to_string(r.ref_bytes) +
      ", \"ref_max_abs_err\": " + json_number(r.ref_max_abs) +
      ", \"ref_kg\": " + json_number(r.ref_kg) + ", \"target_ratio\": " + json_number(r.target) +
      ", \"pass\": " + (r.pass ? "true" : "false");
  if (!r.ref_mode.empty()) o += ", \"ref_mode\": " + json_string(r.ref_mode);
  if (r.published > 0) o += ", \"ref_published_encode_seconds\": " + json_number(r.published);
  if (r.ours) {
    const Measured& m = *r.ours;
    o += ", \"bytes\": " + std::to_string(m.bytes) +
         ", \"max_abs_err\": " + json_number(m.max_abs) + ", \"rmse\": " + json_number(m.rmse) +
         ", \"kg\": " + json_number(m.kg) + ", \"ratio\": " + json_number(r.ratio) +
         ", \"transform_used\": " + std::to_string(m.transform) +
         ", \"clusters\": " + std::to_string(m.clusters) +
         ", \"encode_seconds\": " + json_number(m.seconds) +
         ", \"vertex_frames_per_second\": " + json_number(m.vertex_frames_per_second) +
         ", \"reconstruction_matches_decoder\": " + (m.matches_decoder ? "true" : "false");
    if (r.published > 0 && m.seconds > 0)
      o += ", \"speedup_vs_published\": " + json_number(r.published / m.seconds);
  } else {
    o += ", \"error\": " + json_string(r.error);
  }
  return o + "}";
}

int bench_rd(const Command& c, int argc, char** argv) {
  Args a;
  Common common;
  int rc = 0;
  if (!bench::parse_common(c, argc, argv, {}, a, common, rc)) return rc;
  const std::string& shared = common.shared;
  const std::string data_tsv = shared + "/data/reference/cases.tsv";
  const std::string conformance_tsv = shared + "/conformance/cases.tsv";
  if (!exists(data_tsv) && !exists(conformance_tsv)) {
    std::printf(
        "famc bench rd: skipped: no reference cases under '%s' (give --shared DIR or set "
        "FAMC_SHARED)\n",
        shared.c_str());
    return 0;
  }
  std::map<std::string, TsvRow> data_cases, conformance_cases;
  std::vector<Model> models;
  if (exists(data_tsv)) {
    auto rows = read_cases(data_tsv);
    if (!rows.ok()) return report(rows.status(), data_tsv);
    data_cases = std::move(*rows);
    for (const char* name : {"chicken", "horse"}) {
      Model m;
      m.name = name;
      m.input = shared + "/data/" + name + ".pc2";
      m.streams = shared + "/data/reference";
      m.stream_mesh = shared + "/data/reference/" + name + ".static.wrl";
      m.cases = &data_cases;
      m.target_transform_coding = 0.6;
      m.auto_row = true;
      models.push_back(m);
    }
  } else {
    std::printf("famc bench rd: %s missing: chicken and horse skipped\n", data_tsv.c_str());
  }
  if (exists(conformance_tsv)) {
    auto rows = read_cases(conformance_tsv);
    if (!rows.ok()) return report(rows.status(), conformance_tsv);
    conformance_cases = std::move(*rows);
    for (const char* name : {"dance", "dog", "handstand", "eagle"}) {
      Model m;
      m.name = name;
      m.input = shared + "/conformance/inputs/" + name + ".wrl";
      m.streams = shared + "/conformance/streams";
      m.cases = &conformance_cases;
      m.target_transform_coding = 0.85;
      models.push_back(m);
    }
  } else {
    std::printf("famc bench rd: %s missing: dance, dog, handstand and eagle skipped\n",
                conformance_tsv.c_str());
  }

  struct ModeCase {
    const char* suffix;
    int transform;
  };
  static const ModeCase kModes[] = {{"_t1_q10", 1}, {"_t0_q10", 0}, {"_t2_L1_p1", 2}};
  constexpr double kTargetLd = 0.85, kTargetAuto = 0.5;

  print_rd_header();
  std::fflush(stdout);
  std::vector<std::string> json_rows;
  size_t failed = 0, run = 0;
  auto finish_row = [&](RdRow& r) {
    if (r.ours) {
      r.ratio = double(r.ours->bytes) / double(r.ref_bytes);
      r.pass = r.ratio <= r.target && r.ours->max_abs <= r.allowed;
    }
    if (r.target > 0) {
      if (!r.pass) ++failed;
      ++run;
    }
    print_rd_row(r);
    std::fflush(stdout);
    json_rows.push_back(rd_row_json(r));
  };

  for (const Model& model : models) {
    // The reference figures of every mode first: the auto row compares with the smallest.
    struct Reference {
      std::string name;
      int transform;
      size_t bytes;
      double max_abs, kg;
    };
    std::vector<Reference> refs;
    std::vector<std::string> errors;
    for (const ModeCase& mc : kModes) {
      const std::string name = model.name + mc.suffix;
      auto it = model.cases->find(name);
      if (it == model.cases->end()) {
        errors.push_back(name + ": not in the reference cases");
        continue;
      }
      auto bytes = number(it->second, "stream_bytes", name);
      auto max_abs = number(it->second, "max_abs_err_vs_input", name);
      if (!bytes.ok() || !max_abs.ok()) {
        errors.push_back((bytes.ok() ? max_abs.status() : bytes.status()).message());
        continue;
      }
      double kg = NAN;
      if (it->second.count("kg")) {
        auto k = number(it->second, "kg", name);
        if (k.ok()) kg = *k;
      }
      refs.push_back({name, mc.transform, static_cast<size_t>(*bytes), *max_abs, kg});
    }
    auto selected = [&](const std::string& name) {
      return common.filter.empty() || name.find(common.filter) != std::string::npos;
    };
    bool any = false;
    for (const Reference& ref : refs) any = any || selected(ref.name);
    for (const char* row : {"_auto", "_draco", "_meshopt"})
      any = any || (model.auto_row && selected(model.name + row));
    for (const std::string& e : errors)
      if (selected(e.substr(0, e.find(':')))) any = true;
    if (!any) continue;

    std::optional<Animation> input;
    std::string input_error;
    {
      auto r = read_animation(model.input, model.input_mesh);
      if (r.ok())
        input = std::move(*r);
      else
        input_error = model.input + ": " + r.status().message();
    }
    for (const std::string& e : errors) {
      if (!selected(e.substr(0, e.find(':')))) continue;
      RdRow r;
      r.name = e.substr(0, e.find(':'));
      r.model = model.name;
      r.mode = "?";
      r.error = e;
      finish_row(r);
    }
    for (const Reference& ref : refs) {
      if (!selected(ref.name)) continue;
      RdRow r;
      r.name = ref.name;
      r.model = model.name;
      r.mode = mode_name(ref.transform);
      r.transform = ref.transform;
      r.allowed = ref.max_abs;
      r.ref_bytes = ref.bytes;
      r.ref_max_abs = ref.max_abs;
      r.ref_kg = ref.kg;
      r.target = ref.transform == 2 ? kTargetLd : model.target_transform_coding;
      r.published = published_seconds(model.name, ref.transform);
      if (!input) {
        r.error = input_error;
        finish_row(r);
        continue;
      }
      if (!std::isfinite(r.ref_kg)) {
        // No KG in the table: the reference stream decoded by our (bit-exact) decoder.
        const std::string stream = model.streams + "/" + ref.name + ".famc";
        const std::string mesh_path = model.stream_mesh.empty()
                                          ? model.streams + "/" + ref.name + ".static.wrl"
                                          : model.stream_mesh;
        auto bytes = read_file(stream);
        auto mesh = bytes.ok() ? read_static_mesh(mesh_path) : StatusOr<StaticMesh>(bytes.status());
        if (mesh.ok()) {
          auto decoded =
              metrics::decode_animation(bytes->data(), bytes->size(), *mesh, common.threads);
          if (decoded.ok()) {
            auto e = metrics::coordinate_errors(*input, *decoded);
            if (e.ok()) r.ref_kg = e->kg;
          }
        }
      }
      encoder::EncodeOptions o;
      o.transform = ref.transform;
      o.max_error = ref.max_abs;
      o.threads = common.threads;
      auto m = encode_and_measure(*input, o);
      if (m.ok())
        r.ours = *m;
      else
        r.error = m.status().message();
      finish_row(r);
    }
    if (model.auto_row && selected(model.name + "_auto")) {
      RdRow r;
      r.name = model.name + "_auto";
      r.model = model.name;
      r.mode = "auto";
      r.transform = -1;
      r.target = kTargetAuto;
      const Reference* dct = nullptr;
      for (const Reference& ref : refs)
        if (ref.transform == 1) dct = &ref;
      const Reference* smallest = nullptr;
      if (dct)
        for (const Reference& ref : refs)
          if (ref.max_abs <= dct->max_abs && (!smallest || ref.bytes < smallest->bytes))
            smallest = &ref;
      if (!input || !smallest) {
        r.error = !input ? input_error : model.name + ": no DCT reference case";
        finish_row(r);
      } else {
        r.allowed = dct->max_abs;
        r.ref_bytes = smallest->bytes;
        r.ref_max_abs = smallest->max_abs;
        r.ref_kg = smallest->kg;
        r.ref_mode = mode_name(smallest->transform);
        encoder::EncodeOptions o;
        o.transform = -1;
        o.max_error = dct->max_abs;
        o.threads = common.threads;
        auto m = encode_and_measure(*input, o);
        if (m.ok())
          r.ours = *m;
        else
          r.error = m.status().message();
        finish_row(r);
      }
    }
    // The practical baselines at the DCT reference's error, against its bytes (no target).
    for (const char* baseline : {"draco", "meshopt"}) {
      RdRow b;
      b.name = model.name + "_" + baseline;
      if (!model.auto_row || !selected(b.name)) continue;
      b.model = model.name;
      b.mode = baseline;
      b.transform = -2;
      b.ref_mode = "dct";
      const Reference* dct = nullptr;
      for (const Reference& ref : refs)
        if (ref.transform == 1) dct = &ref;
      if (!input || !dct) {
        b.error = !input ? input_error : model.name + ": no DCT reference case";
        finish_row(b);
        continue;
      }
      b.allowed = b.ref_max_abs = dct->max_abs;
      b.ref_bytes = dct->bytes;
      b.ref_kg = dct->kg;
      auto m = b.mode == "draco" ? draco_within(*input, dct->max_abs)
                                 : meshopt_within(*input, dct->max_abs);
      if (m.ok())
        b.ours = *m;
      else
        b.error = m.status().message();
      finish_row(b);
    }
  }
  // Animations without articulated motion, which have no reference stream: the reference is
  // `famc encode --ref-args` with the reference's usual numbers (within 0.2 % of its sizes),
  // decoded and measured like ours; ours at its max error.
  struct Synthetic {
    const char* shape;
    size_t vertices, frames;
  };
  static const Synthetic kSynthetic[] = {
      {"cloth", 2000, 64}, {"cloth", 500, 128}, {"waves", 2000, 64}, {"waves", 500, 128},
      {"jelly", 2000, 64}, {"jelly", 500, 128}, {"noise", 2000, 64}, {"noise", 500, 128}};
  constexpr double kTargetSynthetic = 0.8;
  for (const Synthetic& sc : kSynthetic) {
    const std::string model = std::string(sc.shape) + "_v" + std::to_string(sc.vertices) + "_f" +
                              std::to_string(sc.frames);
    std::optional<StatusOr<Animation>> input;
    for (int t : {1, 0, 2}) {
      RdRow r;
      r.name = model + (t == 1 ? "_t1_q10" : t == 0 ? "_t0_q10" : "_t2_L1_p1");
      if (!common.selected(r.name)) continue;
      r.model = sc.shape;
      r.mode = mode_name(t);
      r.transform = t;
      r.target = t == 2 ? kTargetLd : kTargetSynthetic;
      if (!input) {
        SyntheticOptions so;
        so.vertices = sc.vertices;
        so.frames = sc.frames;
        input = synthetic_animation(sc.shape, so);
      }
      if (!input->ok()) {
        r.error = input->status().message();
        finish_row(r);
        continue;
      }
      encoder::EncodeOptions ro;
      const char* args = t == 1 ? bench::kArgsDct : t == 0 ? bench::kArgsLift : bench::kArgsLd;
      if (Status st = encoder::apply_reference_args(args, ro); !st.ok()) {
        r.error = st.message();
        finish_row(r);
        continue;
      }
      ro.threads = common.threads;
      auto ref = encode_and_measure(**input, ro);
      if (!ref.ok()) {
        r.error = "--ref-args: " + ref.status().message();
        finish_row(r);
        continue;
      }
      r.ref_bytes = ref->bytes;
      r.ref_max_abs = r.allowed = ref->max_abs;
      r.ref_kg = ref->kg;
      encoder::EncodeOptions o;
      o.transform = t;
      o.max_error = ref->max_abs;
      o.threads = common.threads;
      auto m = encode_and_measure(**input, o);
      if (m.ok())
        r.ours = *m;
      else
        r.error = m.status().message();
      finish_row(r);
    }
  }
  std::printf("%zu of %zu targets met%s\n", run - failed, run,
              failed ? "" : (run ? "" : " (no case selected)"));
  if (!common.json.empty()) {
    if (Status st = bench::write_json(common.json, "rd", shared, json_rows, failed); !st.ok())
      return report(st, common.json);
  }
  return failed ? 1 : 0;
}

}  // namespace

int cmd_bench(const Command& c, int argc, char** argv) {
  if (argc >= 1) {
    const std::string sub = argv[0];
    if (sub == "rd") return bench_rd(c, argc - 1, argv + 1);
    if (sub == "speed") return bench::bench_speed(c, argc - 1, argv + 1);
    if (sub == "decode") return bench::bench_decode(c, argc - 1, argv + 1);
    if (sub == "-h" || sub == "--help") {
      print_command_help(c, stdout);
      return 0;
    }
  }
  return usage_error(c, "give a subcommand: rd, speed or decode");
}

}  // namespace famc::cli
