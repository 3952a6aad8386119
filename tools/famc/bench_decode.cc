// famc bench decode: the decoder end to end, as a user runs it (`famc decode STREAM -o X.txt`,
// this very binary in a child process: reading, decoding, writing), on the bench streams and
// on chicken's DCT and LD reference streams, against the reference decoder's published
// timings (issue 15); `-o X.glb` and `--frame-hashes` against the text output; the peak
// memory against the reference decoder's and against this decoder's before issue 15.

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <string>
#include <vector>

#include "tools/famc/bench_util.h"
#include "tools/famc/json_text.h"

extern char** environ;

namespace famc::cli::bench {

namespace {

struct Stream {
  const char* name;
  const char* path;  // under the shared folder
  const char* mesh;
  double ref_seconds;      // the reference decoder, whole process, writing the decoded text
  const char* ref_source;  // where that was measured
  double ref_peak_mib;     // the reference decoder's peak memory (0: not published)
  double before_peak_mib;  // this decoder's with -o X.txt before issue 15 (d5a8662)
};

constexpr const char* kBench =
    "../shared/bench/README.md: median of 5 runs, g++ 12 -O3 (re-measured 2026-12-17: 1.38 s "
    "DCT, 3.17 s LD)";
constexpr const char* kData = "../shared/data/README.md: median of 3 runs, g++ 12 -O3, 2026-12-17";
// The peaks before issue 15: famc at d5a8662, `-o X.txt`, on this machine kind (2026-12-17).
const Stream kStreams[] = {
    {"bigarm_t1", "bench/bigarm_t1.famc", "bench/bigarm.static.wrl", 1.04, kBench, 64, 27.0},
    {"bigarm_t2_L3", "bench/bigarm_t2_L3.famc", "bench/bigarm.static.wrl", 1.58, kBench, 50, 45.4},
    {"chicken_t1_q10", "data/reference/chicken_t1_q10.famc", "data/reference/chicken.static.wrl",
     2.32, kData, 0, 20.4},
    {"chicken_t2_L1_p1", "data/reference/chicken_t2_L1_p1.famc",
     "data/reference/chicken.static.wrl", 2.47, kData, 0, 22.8},
};

constexpr double kTargetText = 15;  // times the reference decoder

struct Child {
  double wall = 0, cpu = 0, peak_mib = 0;
  std::string error;
};

// This binary with `args`, stdout discarded, stderr kept for the error message.
Child run_self(const std::vector<std::string>& args, const std::string& err_path) {
  Child out;
  std::vector<std::string> words{"famc"};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = posix_spawn(&pid, "/proc/self/exe", &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    out.error = std::string("cannot start /proc/self/exe: ") + std::strerror(rc);
    return out;
  }
  int status = 0;
  struct rusage u {};
  while (::wait4(pid, &status, 0, &u) < 0) {
    if (errno != EINTR) {
      out.error = std::string("wait4: ") + std::strerror(errno);
      return out;
    }
  }
  out.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  auto seconds = [](const timeval& t) { return double(t.tv_sec) + 1e-6 * double(t.tv_usec); };
  out.cpu = seconds(u.ru_utime) + seconds(u.ru_stime);
  out.peak_mib = double(u.ru_maxrss) / 1024.0;  // kilobytes on Linux
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string message;
    if (FILE* f = std::fopen(err_path.c_str(), "r")) {
      char buf[512];
      const size_t n = std::fread(buf, 1, sizeof buf - 1, f);
      std::fclose(f);
      message.assign(buf, n);
      while (!message.empty() && message.back() == '\n') message.pop_back();
    }
    out.error = "famc " + args[0] + " failed" + (message.empty() ? "" : ": " + message);
  }
  return out;
}

}  // namespace

int bench_decode(const Command& c, int argc, char** argv) {
  Args a;
  Common common;
  int rc = 0;
  // The reference's timings and inputs are in the shared material.
  if (!parse_with_bench(c, argc, argv, "decode", a, common, rc)) return rc;
  namespace fs = std::filesystem;
  std::string dir = (fs::temp_directory_path() / "famc-bench-decode-XXXXXX").string();
  if (!::mkdtemp(dir.data()))
    return report(Status(StatusCode::kIoError, std::string("mkdtemp: ") + std::strerror(errno)),
                  "bench decode");
  struct Cleanup {
    std::string dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{dir};

  std::printf(
      "famc bench decode: `famc decode STREAM -o X.txt` (this binary, whole process) %d "
      "run%s a row; wall seconds min / median / max, CPU (user + system) median\n",
      common.runs, common.runs == 1 ? "" : "s");
  std::printf("reference timings: bigarm %s; chicken %s\n", kBench, kData);
  std::printf("%-18s %-13s %8s %8s %8s %8s %8s %16s %7s  %s\n", "stream", "output", "wall_min",
              "wall_med", "wall_max", "cpu_med", "ref", "ratio(range)", "target", "result");
  std::vector<std::string> json_rows;
  size_t failed = 0, missed = 0;
  for (const Stream& s : kStreams) {
    if (!common.selected(s.name)) continue;
    const std::string stream = common.shared + "/" + s.path, mesh = common.shared + "/" + s.mesh;
    struct Output {
      const char* name;
      std::vector<std::string> args;
    };
    const Output outputs[] = {{"-o X.txt", {"-o", dir + "/x.txt"}},
                              {"-o X.glb", {"-o", dir + "/x.glb"}},
                              {"--frame-hashes", {"--frame-hashes"}}};
    // The outputs in turn, run after run, so that the machine's drift (its speed swings by a
    // third over minutes here) falls on all of them alike: the glTF and hash rows are ratios
    // to the text's.
    constexpr size_t kOutputs = std::size(outputs);
    Runs all_runs[kOutputs];
    double peaks[kOutputs] = {};
    std::string errors[kOutputs];
    for (int run = 0; run < common.runs; ++run)
      for (size_t k = 0; k < kOutputs; ++k) {
        if (!errors[k].empty()) continue;
        std::vector<std::string> args{"decode", stream, "--static-mesh", mesh};
        args.insert(args.end(), outputs[k].args.begin(), outputs[k].args.end());
        const Child ch = run_self(args, dir + "/stderr");
        if (!ch.error.empty()) errors[k] = ch.error;
        all_runs[k].add(ch.wall, ch.cpu);
        peaks[k] = std::max(peaks[k], ch.peak_mib);
      }
    Runs text;
    double text_peak = 0;
    for (size_t k = 0; k < kOutputs; ++k) {
      const Output& o = outputs[k];
      const Runs& runs = all_runs[k];
      const double peak = peaks[k];
      const std::string& error = errors[k];
      std::string row = "    {\"stream\": " + json_string(s.name) +
                        ", \"output\": " + json_string(o.name) +
                        ", \"runs\": " + std::to_string(common.runs);
      if (!error.empty()) {
        ++failed;
        std::printf("%-18s %-13s FAIL: %s\n", s.name, o.name, error.c_str());
        json_rows.push_back(row + ", \"error\": " + json_string(error) + "}");
        continue;
      }
      // The text output against the reference decoder; the others against the text output.
      const bool is_text = text.wall.empty();
      if (is_text) {
        text = runs;
        text_peak = peak;
      }
      const double base = is_text ? s.ref_seconds : text.median();
      const double ratio = base / runs.median();
      const double target = is_text ? kTargetText : 1.0;
      const bool met = ratio >= target;
      if (!met) ++missed;
      char ref[16], range[40];
      std::snprintf(ref, sizeof ref, is_text ? "%.2f" : "txt %.2f", base);
      std::snprintf(range, sizeof range, "%.2f(%.2f-%.2f)", ratio, base / runs.max(),
                    base / runs.min());
      std::printf("%-18s %-13s %8.3f %8.3f %8.3f %8.3f %8s %16s %7s  %s\n", s.name, o.name,
                  runs.min(), runs.median(), runs.max(), runs.cpu_median(), ref, range,
                  is_text ? ">=15" : ">=1", met ? "met" : "MISSED");
      json_rows.push_back(
          row + ", " + runs_json(runs) + ", \"peak_mib\": " + json_number(peak) +
          ", \"compared_with\": " + json_string(is_text ? "reference" : "-o X.txt") +
          ", \"compared_seconds\": " + json_number(base) + ", \"ratio\": " + json_number(ratio) +
          ", \"target\": " + json_number(target) + ", \"met\": " + (met ? "true" : "false") + "}");
    }
    if (text.wall.empty()) continue;
    // Peak memory of the text output: no higher than before issue 15.
    const bool met = text_peak <= s.before_peak_mib * 1.02;  // page-granular noise
    if (!met) ++missed;
    char ref[48] = "";
    if (s.ref_peak_mib > 0)
      std::snprintf(ref, sizeof ref, ", the reference decoder %.0f MiB", s.ref_peak_mib);
    std::printf("%-18s %-13s %8.1f MiB (before issue 15: %.1f MiB%s) %s\n", s.name, "peak memory",
                text_peak, s.before_peak_mib, ref, met ? "met" : "MISSED");
    json_rows.push_back("    {\"stream\": " + json_string(s.name) +
                        ", \"output\": \"peak memory\", \"peak_mib\": " + json_number(text_peak) +
                        ", \"before_mib\": " + json_number(s.before_peak_mib) +
                        ", \"ref_peak_mib\": " + json_number(s.ref_peak_mib) +
                        ", \"met\": " + (met ? "true" : "false") + "}");
    std::fflush(stdout);
  }
  return finish_bench(common, "decode", json_rows, failed, missed);
}

}  // namespace famc::cli::bench
