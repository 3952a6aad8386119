#include "tools/famc/bench_util.h"

#include <sys/resource.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "codec/io/file_io.h"
#include "tools/famc/json_text.h"

namespace famc::cli::bench {

namespace {

// --shared, else $FAMC_SHARED, else ../shared from the current directory.
std::string shared_dir(const Args& a) {
  if (!a.option("--shared").empty()) return a.option("--shared");
  if (const char* env = std::getenv("FAMC_SHARED"); env && *env) return env;
  return "../shared";
}

bool count_option(const Command& c, const Args& a, const char* name, long lo, long hi, int& out,
                  int& rc) {
  const std::string v = a.option(name);
  if (v.empty()) return true;
  char* end = nullptr;
  const long n = std::strtol(v.c_str(), &end, 10);
  if (*end || n < lo || n > hi) {
    rc = usage_error(
        c, std::string(name) + " takes a count " + std::to_string(lo) + ".." + std::to_string(hi));
    return false;
  }
  out = static_cast<int>(n);
  return true;
}

double sorted_at(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(at), hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (v[hi] - v[lo]) * (at - static_cast<double>(lo));
}

}  // namespace

const EncoderTiming* encoder_timing(const std::string& input, int transform) {
  static const char* const kBench =
      "../shared/bench/README.md (reference encoder, x86-64, g++ 12 -O3, whole process, one run)";
  static const char* const kData = "../shared/data/README.md (reference encoder, one run)";
  static const char* const kSamba =
      "../shared/bench/README.md: samba, 9971 vertices x 175 frames, standing for the synthetic "
      "tube of 9935 x 175";
  static const EncoderTiming kTimings[] = {
      {"bigarm", 1, 68.8, kBench}, {"bigarm", 2, 2.3, kBench}, {"chicken", 1, 262, kData},
      {"chicken", 0, 366, kData},  {"chicken", 2, 3.6, kData}, {"horse", 1, 97, kData},
      {"horse", 0, 133, kData},    {"horse", 2, 1.6, kData},   {"tube10k-175", 2, 16.7, kSamba},
  };
  for (const EncoderTiming& t : kTimings)
    if (input == t.input && transform == t.transform) return &t;
  return nullptr;
}

bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

const char* mode_name(int transform) {
  static const char* const names[] = {"lift", "dct", "ld", "lift+ld", "dct+ld"};
  return transform >= 0 && transform < 5 ? names[transform] : "auto";
}

std::string si(double v) {
  char buf[32];
  if (v >= 1e6)
    std::snprintf(buf, sizeof buf, "%.3gM", v / 1e6);
  else if (v >= 1e3)
    std::snprintf(buf, sizeof buf, "%.3gk", v / 1e3);
  else
    std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

bool parse_common(const Command& c, int argc, char** argv, const std::vector<std::string>& extra,
                  Args& a, Common& out, int& rc) {
  std::vector<std::string> options = {"--shared", "--case", "--json", "--threads", "--runs"};
  options.insert(options.end(), extra.begin(), extra.end());
  if (!parse_args(c, argc, argv, options, a, rc)) return false;
  if (!a.positional.empty()) {
    rc = usage_error(c, "unexpected argument '" + a.positional[0] + "'");
    return false;
  }
  out.shared = shared_dir(a);
  out.filter = a.option("--case");
  out.json = a.option("--json");
  return count_option(c, a, "--threads", 0, 256, out.threads, rc) &&
         count_option(c, a, "--runs", 1, 100, out.runs, rc);
}

bool parse_with_bench(const Command& c, int argc, char** argv, const char* name, Args& a,
                      Common& out, int& rc) {
  if (!parse_common(c, argc, argv, {}, a, out, rc)) return false;
  if (exists(out.shared + "/bench/bigarm_t1.famc")) return true;
  std::printf("famc bench %s: skipped: no %s/bench (give --shared DIR or set FAMC_SHARED)\n", name,
              out.shared.c_str());
  rc = 0;
  return false;
}

double process_cpu_seconds() {
  struct rusage u {};
  ::getrusage(RUSAGE_SELF, &u);
  auto seconds = [](const timeval& t) { return double(t.tv_sec) + 1e-6 * double(t.tv_usec); };
  return seconds(u.ru_utime) + seconds(u.ru_stime);
}

double Runs::min() const {
  return wall.empty() ? 0 : *std::min_element(wall.begin(), wall.end());
}
double Runs::max() const {
  return wall.empty() ? 0 : *std::max_element(wall.begin(), wall.end());
}
double Runs::median() const {
  return sorted_at(wall, 0.5);
}
double Runs::cpu_median() const {
  return sorted_at(cpu, 0.5);
}

Status write_json(const std::string& path, const std::string& command, const std::string& shared,
                  const std::vector<std::string>& rows, size_t failed) {
  std::string out = "{\n  \"command\": " + json_string(command) +
                    ",\n  \"shared\": " + json_string(shared) + ",\n  \"rows\": [\n";
  for (size_t i = 0; i < rows.size(); ++i) out += rows[i] + (i + 1 < rows.size() ? ",\n" : "\n");
  out += "  ],\n  \"failed\": " + std::to_string(failed) + "\n}\n";
  return write_file_atomic(path, out);
}

std::string runs_json(const Runs& runs) {
  return "\"wall_seconds\": {\"min\": " + json_number(runs.min()) +
         ", \"median\": " + json_number(runs.median()) + ", \"max\": " + json_number(runs.max()) +
         "}, \"cpu_seconds_median\": " + json_number(runs.cpu_median());
}

int finish_bench(const Common& common, const char* command, const std::vector<std::string>& rows,
                 size_t failed, size_t missed) {
  std::printf("%zu row%s failed, %zu goal%s missed\n", failed, failed == 1 ? "" : "s", missed,
              missed == 1 ? "" : "s");
  if (!common.json.empty()) {
    if (Status st = write_json(common.json, command, common.shared, rows, failed); !st.ok())
      return report(st, common.json);
  }
  return failed ? 1 : 0;
}

}  // namespace famc::cli::bench
