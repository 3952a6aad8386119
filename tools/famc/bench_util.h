// What the famc bench subcommands share: their common options, the shared material's
// location, repeated timings (min, median, max) and the JSON report.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "codec/status.h"
#include "tools/famc/commands.h"

namespace famc::cli::bench {

int bench_speed(const Command& c, int argc, char** argv);   // bench_speed.cc
int bench_decode(const Command& c, int argc, char** argv);  // bench_decode.cc

bool exists(const std::string& path);
const char* mode_name(int transform);  // lift, dct, ld, lift+ld, dct+ld; else auto

// "12.3k", "4.56M".
std::string si(double v);

// The reference encoder's timings (one run each) and where they were measured: bigarm in
// ../shared/bench/README.md, chicken and horse in ../shared/data/README.md, and samba's
// (../shared/bench/README.md) for the synthetic tube of about its size ("tube10k-175").
struct EncoderTiming {
  const char* input;
  int transform;
  double seconds;
  const char* source;
};
const EncoderTiming* encoder_timing(const std::string& input, int transform);

struct Common {
  std::string shared, filter, json;
  int threads = 0;
  int runs = 1;  // speed and decode: timings repeated, min / median / max printed
  bool selected(const std::string& name) const {
    return filter.empty() || name.find(filter) != std::string::npos;
  }
};

// --shared, --case, --json, --threads, --runs and the `extra` value options; false when the
// command must stop with `rc`.
bool parse_common(const Command& c, int argc, char** argv, const std::vector<std::string>& extra,
                  Args& a, Common& out, int& rc);

// parse_common, then whether `<shared>/bench` is there: when it is not, prints "famc bench
// NAME: skipped" and returns false with rc 0.
bool parse_with_bench(const Command& c, int argc, char** argv, const char* name, Args& a,
                      Common& out, int& rc);

// Seconds of CPU (user + system) this process has used, all threads.
double process_cpu_seconds();

// Repeated timings of one row.
struct Runs {
  std::vector<double> wall, cpu;
  void add(double w, double c) {
    wall.push_back(w);
    cpu.push_back(c);
  }
  double min() const;
  double median() const;
  double max() const;
  double cpu_median() const;
};

Status write_json(const std::string& path, const std::string& command, const std::string& shared,
                  const std::vector<std::string>& rows, size_t failed);

// `"wall_seconds": {"min": .., "median": .., "max": ..}, "cpu_seconds_median": ..`
std::string runs_json(const Runs& runs);

// The last line of a speed bench ("N rows failed, M goals missed"), the JSON report when
// asked for; the exit code (1 when a row failed: missed goals are the figures, not errors).
int finish_bench(const Common& common, const char* command, const std::vector<std::string>& rows,
                 size_t failed, size_t missed);

}  // namespace famc::cli::bench
