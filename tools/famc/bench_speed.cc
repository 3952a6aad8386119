// famc bench speed: the encoder's speed against the reference encoder's published timings
// (issue 15): the LD encoder with its search and with the reference's arguments, DCT and
// lifting, --transform auto against the single modes it tries, and the time per vertex-frame
// as the vertex count grows. Encoding is timed in process (the input read beforehand); the
// ratios are the reference's seconds over ours (auto: ours over the slowest single mode).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "codec/encoder/encoder.h"
#include "codec/encoder/segment_encoder.h"
#include "codec/io/file_io.h"
#include "codec/mesh/animation_io.h"
#include "codec/mesh/mesh_io.h"
#include "codec/mesh/synthetic_animation.h"
#include "codec/metrics/metrics.h"
#include "tools/famc/bench_util.h"
#include "tools/famc/json_text.h"

namespace famc::cli::bench {

namespace {

// The reference's argument sets (../shared/bench/README.md, ../shared/data/reference).
constexpr const char* kArgsDct = "64 1 0 1.0 12 10 8 8 8 0 1 1 -1 3 1 1 1 1";
constexpr const char* kArgsLift = "64 0 0 1.0 12 10 8 8 8 0 1 1 -1 3 1 1 1 1";
constexpr const char* kArgsLd = "64 2 0 1.0 12 10 8 8 8 0 1 1 -1 3 1 1 1 1";
constexpr const char* kArgsLdL3 = "64 2 0 1.0 12 10 8 8 8 0 3 3 -1 3 2 1 1 1";

enum class Group { kLd, kResidual, kAuto, kScaling };

struct Case {
  std::string name, input;
  Group group;
  int transform;           // -1: auto
  const char* ref_args;    // the reference's numbers, or null: the encoder's own search
  double max_error;        // > 0: given (the reference stream's error, cases.tsv)
  std::string error_of;    // else the max error the named row reached
  double target;           // speed ratio to reach (auto: at most this times the slowest)
  std::string ref_stream;  // the reference's stream, for its size (under the shared folder)
};

// Search rows at the reference's error where its stream is given, else at the error its
// arguments reach here. Scaling rows: at 2^-11 of the bounding-box diagonal.
std::vector<Case> speed_cases() {
  std::vector<Case> out;
  // With the reference's arguments (when given), then the encoder's own search.
  auto both = [&](const std::string& input, Group g, int t, const char* args, double error,
                  const std::string& stream) {
    const std::string name = input + "_" + mode_name(t), ref = name + "_ref-args";
    const double target = g == Group::kLd ? 5 : 20;
    if (args) out.push_back({ref, input, g, t, args, 0, "", target, stream});
    out.push_back({name, input, g, t, nullptr, error, error > 0 ? "" : ref,
                   g == Group::kLd ? 1 : target, stream});
  };
  both("bigarm", Group::kLd, 2, kArgsLdL3, 0, "bench/bigarm_t2_L3.famc");
  both("chicken", Group::kLd, 2, kArgsLd, 0.00124074, "data/reference/chicken_t2_L1_p1.famc");
  both("horse", Group::kLd, 2, kArgsLd, 0.00124276, "data/reference/horse_t2_L1_p1.famc");
  both("tube10k-175", Group::kLd, 2, kArgsLd, 0, "");
  both("bigarm", Group::kResidual, 1, kArgsDct, 0, "bench/bigarm_t1.famc");
  struct Data {
    const char* model;
    double dct_error, lift_error;
  };
  const Data data[] = {{"chicken", 0.00715211, 0.00109096}, {"horse", 0.00362514, 0.000682044}};
  for (const Data& d : data) {
    const std::string refs = std::string("data/reference/") + d.model;
    both(d.model, Group::kResidual, 1, kArgsDct, d.dct_error, refs + "_t1_q10.famc");
    both(d.model, Group::kResidual, 0, kArgsLift, d.lift_error, refs + "_t0_q10.famc");
  }
  // --transform auto at the DCT reference's error, after every mode it tries at that error.
  for (const Data& d : data) {
    for (int t = 0; t <= 4; ++t)
      out.push_back({std::string(d.model) + "_auto:" + mode_name(t), d.model, Group::kAuto, t,
                     nullptr, d.dct_error, "", 0, ""});
    out.push_back({std::string(d.model) + "_auto", d.model, Group::kAuto, -1, nullptr, d.dct_error,
                   "", 1.5, ""});
  }
  for (const char* input : {"tube3k", "tube10k", "tube50k"})
    out.push_back({std::string("scaling_") + input + "_ld", input, Group::kScaling, 2, nullptr, 0,
                   "", 0, ""});
  return out;
}

// The inputs, read or made once. Synthetic: the tube of `famc synth tube --vertices N
// --frames F`.
class Inputs {
 public:
  Inputs(std::string shared, int threads) : shared_(std::move(shared)), threads_(threads) {}

  StatusOr<const Animation*> get(const std::string& name) {
    auto it = cache_.find(name);
    if (it != cache_.end()) return &it->second;
    FAMC_ASSIGN_OR_RETURN(Animation a, load(name));
    return &cache_.emplace(name, std::move(a)).first->second;
  }

 private:
  StatusOr<Animation> load(const std::string& name) {
    if (name == "bigarm") {
      // The bench animation, as the reference DCT stream decodes (the original is not
      // shipped).
      const std::string dir = shared_ + "/bench";
      FAMC_ASSIGN_OR_RETURN(StaticMesh mesh, read_static_mesh(dir + "/bigarm.static.wrl"));
      FAMC_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, read_file(dir + "/bigarm_t1.famc"));
      return metrics::decode_animation(bytes.data(), bytes.size(), mesh, threads_);
    }
    if (name == "chicken" || name == "horse")
      return read_animation(shared_ + "/data/" + name + ".pc2",
                            shared_ + "/data/" + name + ".static.obj");
    SyntheticOptions o;
    o.frames = 64;
    if (name == "tube10k-175") {
      o.vertices = 10000;
      o.frames = 175;
    } else if (name == "tube3k") {
      o.vertices = 3000;
    } else if (name == "tube10k") {
      o.vertices = 10000;
    } else if (name == "tube50k") {
      o.vertices = 50000;
    } else {
      return Status(StatusCode::kInvalidArgument, "no bench input " + name);
    }
    return synthetic_animation("tube", o);
  }

  std::string shared_;
  int threads_;
  std::map<std::string, Animation> cache_;
};

struct Result {
  Runs runs;
  size_t bytes = 0, ref_bytes = 0;
  double max_error = 0, max_error_allowed = 0;
  int transform = 0, clusters = 0;
  bool matches_decoder = true;
  double vertex_frames = 0;
  std::string error;
};

// Encodes `runs` times (the same stream each time: checked), then decodes the stream once and
// measures it.
Result run_case(const Case& c, const Animation& input, double max_error, const Common& common) {
  Result r;
  r.vertex_frames = double(input.vertices()) * double(input.frames);
  encoder::EncodeOptions o;
  if (c.ref_args) {
    if (Status st = encoder::apply_reference_args(c.ref_args, o); !st.ok()) {
      r.error = st.message();
      return r;
    }
  } else {
    o.transform = c.transform;
    o.max_error = max_error;
  }
  o.threads = common.threads;
  r.max_error_allowed = o.max_error;
  std::vector<uint8_t> first;
  std::vector<float> reconstruction;
  for (int run = 0; run < common.runs; ++run) {
    const double cpu0 = process_cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    StatusOr<encoder::EncodeResult> e = encoder::encode_animation(input, o);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = process_cpu_seconds() - cpu0;
    if (!e.ok()) {
      r.error = e.status().message();
      return r;
    }
    r.runs.add(wall, cpu);
    if (run == 0) {
      first = std::move(e->stream);
      reconstruction = std::move(e->coords);
      r.transform = e->transform;
      r.clusters = e->clusters;
    } else if (e->stream != first) {
      r.error = "run " + std::to_string(run + 1) + " gave another stream";
      return r;
    }
  }
  r.bytes = first.size();
  auto decoded = metrics::decode_animation(first.data(), first.size(), input.mesh, common.threads);
  if (!decoded.ok()) {
    r.error = "decoding the stream: " + decoded.status().message();
    return r;
  }
  auto errors = metrics::coordinate_errors(input, *decoded);
  if (!errors.ok()) {
    r.error = errors.status().message();
    return r;
  }
  r.max_error = errors->max_abs;
  r.matches_decoder = reconstruction == decoded->coords;
  return r;
}

void print_header() {
  std::printf("%-24s %-7s %9s %9s %11s %3s %8s %8s %8s %8s %7s %7s %15s %6s  %s\n", "case", "mode",
              "bytes", "ref_bytes", "maxerr", "K", "wall_min", "wall_med", "wall_max", "cpu_med",
              "vf/s", "ref_s", "ratio(range)", "target", "result");
}

}  // namespace

int bench_speed(const Command& c, int argc, char** argv) {
  Args a;
  Common common;
  int rc = 0;
  // The reference's timings and inputs are in the shared material.
  if (!parse_with_bench(c, argc, argv, "speed", a, common, rc)) return rc;
  std::printf(
      "famc bench speed: %d run%s a case; wall seconds min / median / max, CPU (user + "
      "system, all threads) median; ratio = reference seconds / median wall (range: over "
      "max .. min)\n",
      common.runs, common.runs == 1 ? "" : "s");
  std::printf("reference timings: bigarm %s; chicken, horse %s; tube10k-175 %s\n",
              encoder_timing("bigarm", 2)->source, encoder_timing("horse", 2)->source,
              encoder_timing("tube10k-175", 2)->source);
  print_header();
  std::fflush(stdout);

  Inputs inputs(common.shared, common.threads);
  std::map<std::string, Result> done;
  std::vector<std::string> json_rows;
  size_t failed = 0, missed = 0;
  const std::vector<Case> cases = speed_cases();
  for (const Case& k : cases) {
    if (!common.selected(k.name)) continue;
    auto input = inputs.get(k.input);
    Result r;
    double max_error = k.max_error;
    if (!input.ok()) {
      r.error = input.status().message();
    } else if (k.group == Group::kScaling) {
      max_error = std::ldexp(encoder::bounding_box_diagonal((*input)->mesh.coords), -11);
    } else if (!k.ref_args && max_error <= 0 && !k.error_of.empty()) {
      // The error the named row reached (run here if it was not selected).
      auto it = done.find(k.error_of);
      if (it == done.end()) {
        const Case* from = nullptr;
        for (const Case& f : cases)
          if (f.name == k.error_of) from = &f;
        Common once = common;
        once.runs = 1;
        it = done.emplace(k.error_of, run_case(*from, **input, 0, once)).first;
      }
      max_error = it->second.error.empty() ? it->second.max_error : 0;
      if (!(max_error > 0)) r.error = k.error_of + " reached no error to aim at";
    }
    if (r.error.empty()) r = run_case(k, **input, max_error, common);
    if (!k.ref_stream.empty()) {
      auto bytes = read_file(common.shared + "/" + k.ref_stream);
      if (bytes.ok()) r.ref_bytes = bytes->size();
    }
    done[k.name] = r;
    const std::string mode = mode_name(k.transform);
    std::string row = "    {\"case\": " + json_string(k.name) +
                      ", \"input\": " + json_string(k.input) + ", \"mode\": " + json_string(mode) +
                      ", \"setup\": " + json_string(k.ref_args ? "ref-args" : "search") +
                      ", \"runs\": " + std::to_string(common.runs);
    if (!r.error.empty()) {
      ++failed;
      std::printf("%-24s %-7s FAIL: %s\n", k.name.c_str(), mode.c_str(), r.error.c_str());
      json_rows.push_back(row + ", \"error\": " + json_string(r.error) + "}");
      std::fflush(stdout);
      continue;
    }
    // The ratio, its range over the runs and the goal.
    double ratio = NAN, lo = NAN, hi = NAN, ref_seconds = NAN;
    bool met = true;
    std::string note;
    const double med = r.runs.median();
    if (k.group == Group::kAuto && k.transform < 0) {
      // Ours over the slowest single mode tried (their medians).
      double slowest = 0;
      std::string which;
      for (const Case& s : cases) {
        if (s.group != Group::kAuto || s.transform < 0 || s.input != k.input) continue;
        auto it = done.find(s.name);
        if (it == done.end() || !it->second.error.empty()) continue;
        if (it->second.runs.median() > slowest) {
          slowest = it->second.runs.median();
          which = s.name;
        }
      }
      if (slowest > 0) {
        ratio = med / slowest;
        lo = r.runs.min() / slowest;
        hi = r.runs.max() / slowest;
        met = ratio <= k.target;
        note = "x the slowest single mode (" + which + ")";
      } else {
        met = false;
        note = "no single mode timed (select them too)";
      }
    } else if (k.group == Group::kScaling) {
      const Result* smallest = nullptr;
      for (const Case& s : cases)
        if (s.group == Group::kScaling && done.count(s.name) && done[s.name].error.empty()) {
          smallest = &done[s.name];
          break;
        }
      const double per_vf = med / r.vertex_frames;
      char buf[96];
      std::snprintf(buf, sizeof buf, "%.3f us per vertex-frame", 1e6 * per_vf);
      note = buf;
      if (smallest && smallest != &done[k.name]) {
        ratio = per_vf / (smallest->runs.median() / smallest->vertex_frames);
        met = ratio <= 1.1;  // linear or better, with room for timing noise
        std::snprintf(buf, sizeof buf, ", %.2fx the smallest's", ratio);
        note += buf;
      }
    } else if (const EncoderTiming* ref = encoder_timing(k.input, k.transform)) {
      ref_seconds = ref->seconds;
      ratio = ref_seconds / med;
      lo = ref_seconds / r.runs.max();
      hi = ref_seconds / r.runs.min();
      met = ratio >= k.target;
    }
    if (!r.matches_decoder) note += " [reconstruction != decoder]";
    if (r.max_error_allowed > 0 && r.max_error > r.max_error_allowed) note += " [max error]";
    const bool ok =
        met && r.matches_decoder && !(r.max_error_allowed > 0 && r.max_error > r.max_error_allowed);
    const bool judged = k.target > 0 || k.group == Group::kScaling;
    if (judged && !ok) ++missed;
    char range[40] = "-", target[16] = "-", ref_s[16] = "-";
    if (std::isfinite(ratio))
      std::snprintf(range, sizeof range, "%.2f(%.2f-%.2f)", ratio, std::isfinite(lo) ? lo : ratio,
                    std::isfinite(hi) ? hi : ratio);
    if (k.target > 0)
      std::snprintf(target, sizeof target, k.group == Group::kAuto ? "<=%.1f" : ">=%.0f", k.target);
    if (std::isfinite(ref_seconds)) std::snprintf(ref_s, sizeof ref_s, "%.1f", ref_seconds);
    char ref_bytes[24] = "-";
    if (r.ref_bytes) std::snprintf(ref_bytes, sizeof ref_bytes, "%zu", r.ref_bytes);
    const std::string used = k.transform < 0 ? "auto=" + std::string(mode_name(r.transform)) : mode;
    std::printf("%-24s %-7s %9zu %9s %11.6g %3d %8.2f %8.2f %8.2f %8.2f %7s %7s %15s %6s  %s%s%s\n",
                k.name.c_str(), used.c_str(), r.bytes, ref_bytes, r.max_error, r.clusters,
                r.runs.min(), med, r.runs.max(), r.runs.cpu_median(),
                si(r.vertex_frames / med).c_str(), ref_s, range, target,
                judged ? (ok ? "met" : "MISSED") : "", note.empty() ? "" : " ", note.c_str());
    std::fflush(stdout);
    row += ", \"transform_used\": " + std::to_string(r.transform) +
           ", \"bytes\": " + std::to_string(r.bytes) +
           ", \"ref_bytes\": " + std::to_string(r.ref_bytes) +
           ", \"max_error_allowed\": " + json_number(r.max_error_allowed) +
           ", \"max_abs_err\": " + json_number(r.max_error) +
           ", \"clusters\": " + std::to_string(r.clusters) +
           ", \"vertex_frames\": " + json_number(r.vertex_frames) + ", " + runs_json(r.runs) +
           ", \"ref_seconds\": " + json_number(ref_seconds) + ", \"ratio\": " + json_number(ratio) +
           ", \"target\": " + json_number(k.target) +
           ", \"met\": " + (judged ? (ok ? "true" : "false") : "null") +
           ", \"reconstruction_matches_decoder\": " + (r.matches_decoder ? "true" : "false") +
           ", \"note\": " + json_string(note) + "}";
    json_rows.push_back(row);
  }
  return finish_bench(common, "speed", json_rows, failed, missed);
}

}  // namespace famc::cli::bench
