#include "conformance/coverage_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <map>
#include <set>
#include <thread>

#include "codec/coverage/stream_coverage.h"
#include "codec/io/file_io.h"
#include "codec/io/json_text.h"
#include "codec/mesh/mesh_io.h"
#include "codec/validate/rules.h"
#include "codec/validate/validator.h"

namespace famc::conformance {

std::vector<CoverageStream> coverage_streams(const Suite& suite) {
  std::vector<CoverageStream> out;
  std::set<std::string> seen;
  for (const Case& c : suite.cases) {
    if (c.type == CaseType::kInvalid || c.stream.empty()) continue;
    if (!seen.insert(c.stream).second) continue;
    out.push_back({c.name, c.stream, c.mesh});
  }
  return out;
}

namespace {

struct Measured {
  std::vector<uint8_t> reached;
  std::string error;
};

Measured measure(const CoverageStream& s) {
  Measured m;
  auto bytes = read_file(s.stream);
  if (!bytes.ok()) {
    m.error = bytes.status().message();
    return m;
  }
  StatusOr<StaticMesh> mesh = StaticMesh();
  if (!s.mesh.empty()) {
    mesh = read_static_mesh(s.mesh);
    if (!mesh.ok()) {
      m.error = mesh.status().message();
      return m;
    }
  }
  decoder::DecodeOptions options;
  options.threads = 1;  // the streams run side by side
  const coverage::StreamCoverage c = coverage::measure_stream(
      bytes->data(), bytes->size(), s.mesh.empty() ? nullptr : &*mesh, options);
  m.reached = c.reached;
  if (!c.status.ok()) m.error = c.status.message();
  return m;
}

double percent(size_t a, size_t b) {
  return b ? 100.0 * static_cast<double>(a) / static_cast<double>(b) : 100.0;
}

}  // namespace

CoverageRun run_coverage(const std::vector<CoverageStream>& streams, int jobs) {
  std::vector<Measured> measured(streams.size());
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t i; (i = next.fetch_add(1)) < streams.size();) measured[i] = measure(streams[i]);
  };
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const size_t n = std::min<size_t>(jobs > 0 ? static_cast<size_t>(jobs) : hw,
                                    std::max<size_t>(1, streams.size()));
  std::vector<std::thread> pool;
  for (size_t t = 1; t < n; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();

  CoverageRun run;
  run.streams = streams;
  const size_t points = coverage::points().size();
  run.first.assign(points, -1);
  run.count.assign(points, 0);
  for (size_t s = 0; s < measured.size(); ++s) {
    run.errors.push_back(measured[s].error);
    for (size_t p = 0; p < measured[s].reached.size() && p < points; ++p) {
      if (!measured[s].reached[p]) continue;
      ++run.count[p];
      if (run.first[p] < 0) run.first[p] = static_cast<int>(s);
    }
  }
  return run;
}

CoverageTotals coverage_totals(const CoverageRun& run, coverage::Category category) {
  CoverageTotals t;
  const auto& points = coverage::points();
  for (size_t p = 0; p < points.size(); ++p) {
    if (points[p].category != category) continue;
    ++t.total;
    if (coverage::unreachable_reason(points[p].id))
      ++t.unreachable;
    else if (run.first[p] >= 0)
      ++t.hit;
  }
  return t;
}

bool coverage_complete(const CoverageRun& run) {
  for (coverage::Category c : coverage::kCategories) {
    const CoverageTotals t = coverage_totals(run, c);
    if (t.hit != t.reachable()) return false;
  }
  return true;
}

namespace {

std::string stream_name(const CoverageRun& run, int s) {
  return s < 0 ? "" : run.streams[static_cast<size_t>(s)].name;
}

// Unreachable points that a stream reached: the list is wrong about them.
std::vector<size_t> contradicted(const CoverageRun& run) {
  std::vector<size_t> out;
  const auto& points = coverage::points();
  for (size_t p = 0; p < points.size(); ++p)
    if (run.first[p] >= 0 && coverage::unreachable_reason(points[p].id)) out.push_back(p);
  return out;
}

}  // namespace

std::string coverage_text(const CoverageRun& run, bool list_points) {
  const auto& points = coverage::points();
  size_t decoded = 0;
  for (const CoverageStream& s : run.streams) decoded += !s.mesh.empty();
  std::string o = fmt::format("coverage of {} stream(s), {} decoded with their static mesh\n",
                              run.streams.size(), decoded);
  for (size_t s = 0; s < run.streams.size(); ++s)
    if (!run.errors[s].empty())
      o += fmt::format("  {}: stopped: {}\n", run.streams[s].name, run.errors[s]);
  o += fmt::format("  {:<9} {:>9} {:>10} {:>7} {:>12}\n", "category", "reached", "reachable", "",
                   "unreachable");
  for (coverage::Category c : coverage::kCategories) {
    const CoverageTotals t = coverage_totals(run, c);
    o += fmt::format("  {:<9} {:>9} {:>10} {:>6.1f}% {:>12}\n", coverage::category_name(c), t.hit,
                     t.reachable(), percent(t.hit, t.reachable()), t.unreachable);
  }
  if (list_points) {
    o += "points (first stream reaching each):\n";
    for (size_t p = 0; p < points.size(); ++p) {
      const char* why = coverage::unreachable_reason(points[p].id);
      o += fmt::format("  {:<60} {}\n", points[p].id,
                       why                ? std::string("unreachable: ") + why
                       : run.first[p] < 0 ? std::string("NEVER REACHED")
                                          : stream_name(run, run.first[p]));
    }
  }
  std::string missed;
  size_t n = 0;
  for (size_t p = 0; p < points.size(); ++p) {
    if (run.first[p] >= 0 || coverage::unreachable_reason(points[p].id)) continue;
    ++n;
    missed +=
        fmt::format("  {:<60} {} [{}]\n", points[p].id, points[p].description, points[p].place);
  }
  o += n ? fmt::format("never reached ({}):\n", n) + missed : "every reachable point reached\n";
  for (size_t p : contradicted(run))
    o += fmt::format("listed unreachable but reached by {}: {}\n", stream_name(run, run.first[p]),
                     points[p].id);
  return o;
}

std::string coverage_markdown(const CoverageRun& run) {
  const auto& points = coverage::points();
  std::string o = "# Coverage\n\n";
  o += fmt::format("{} stream(s).\n\n", run.streams.size());
  o += "| category | reached | reachable | % | unreachable | points |\n|---|---|---|---|---|---|\n";
  for (coverage::Category c : coverage::kCategories) {
    const CoverageTotals t = coverage_totals(run, c);
    o += fmt::format("| {} | {} | {} | {:.1f} | {} | {} |\n", coverage::category_name(c), t.hit,
                     t.reachable(), percent(t.hit, t.reachable()), t.unreachable, t.total);
  }
  o += "\n## Streams\n\n| stream | mesh | points reached | stopped |\n|---|---|---|---|\n";
  for (size_t s = 0; s < run.streams.size(); ++s) {
    size_t reached = 0;
    for (size_t p = 0; p < points.size(); ++p) reached += run.first[p] == static_cast<int>(s);
    o += fmt::format("| {} | {} | {} first | {} |\n", run.streams[s].name,
                     run.streams[s].mesh.empty() ? "no (syntax only)" : "yes", reached,
                     run.errors[s]);
  }
  o += "\n## Never reached\n\n";
  size_t n = 0;
  for (size_t p = 0; p < points.size(); ++p) {
    if (run.first[p] >= 0 || coverage::unreachable_reason(points[p].id)) continue;
    o += fmt::format("- `{}`: {} ({})\n", points[p].id, points[p].description, points[p].place);
    ++n;
  }
  if (!n) o += "Every reachable point is reached.\n";
  for (size_t p : contradicted(run))
    o += fmt::format("- listed unreachable, but reached by {}: `{}`\n",
                     stream_name(run, run.first[p]), points[p].id);
  o += "\n## Unreachable\n\n| point | why |\n|---|---|\n";
  for (const coverage::Point& pt : points)
    if (const char* why = coverage::unreachable_reason(pt.id))
      o += fmt::format("| `{}` | {} |\n", pt.id, why);
  o += "\n## Points\n\n| point | what | where | first stream | streams |\n|---|---|---|---|---|\n";
  for (size_t p = 0; p < points.size(); ++p) {
    const char* why = coverage::unreachable_reason(points[p].id);
    o += fmt::format("| `{}` | {} | {} | {} | {} |\n", points[p].id, points[p].description,
                     points[p].place,
                     why                ? "unreachable"
                     : run.first[p] < 0 ? "**never**"
                                        : stream_name(run, run.first[p]),
                     run.count[p]);
  }
  return o;
}

std::string coverage_json(const CoverageRun& run) {
  const auto& points = coverage::points();
  std::string o = "{\n  \"streams\": [";
  for (size_t s = 0; s < run.streams.size(); ++s)
    o += fmt::format("{}\n    {{\"name\": {}, \"stream\": {}, \"mesh\": {}, \"stopped\": {}}}",
                     s ? "," : "", json_string(run.streams[s].name),
                     json_string(run.streams[s].stream), json_string(run.streams[s].mesh),
                     run.errors[s].empty() ? "null" : json_string(run.errors[s]));
  o += "\n  ],\n  \"categories\": {";
  bool first = true;
  for (coverage::Category c : coverage::kCategories) {
    const CoverageTotals t = coverage_totals(run, c);
    o += fmt::format(
        "{}\n    {}: {{\"total\": {}, \"unreachable\": {}, \"reachable\": {}, \"reached\": {}}}",
        first ? "" : ",", json_string(coverage::category_name(c)), t.total, t.unreachable,
        t.reachable(), t.hit);
    first = false;
  }
  o += fmt::format("\n  }},\n  \"complete\": {},\n  \"points\": [",
                   coverage_complete(run) ? "true" : "false");
  for (size_t p = 0; p < points.size(); ++p) {
    const char* why = coverage::unreachable_reason(points[p].id);
    o += fmt::format(
        "{}\n    {{\"id\": {}, \"category\": {}, \"description\": {}, \"place\": {}, "
        "\"unreachable\": {}, \"first_stream\": {}, \"streams\": {}}}",
        p ? "," : "", json_string(points[p].id),
        json_string(coverage::category_name(points[p].category)),
        json_string(points[p].description), json_string(points[p].place),
        why ? json_string(why) : "null",
        run.first[p] < 0 ? "null" : json_string(stream_name(run, run.first[p])), run.count[p]);
  }
  return o + "\n  ]\n}\n";
}

std::vector<CoverageStream> invalid_streams(const Suite& suite) {
  std::vector<CoverageStream> out;
  for (const Case& c : suite.cases)
    if (c.type == CaseType::kInvalid) out.push_back({c.name, c.stream, c.mesh});
  return out;
}

namespace {

const char* rule_kind_name(RuleKind k) {
  switch (k) {
    case RuleKind::kSyntax: return "syntax";
    case RuleKind::kTable: return "table";
    case RuleKind::kDecoding: return "decoding";
    case RuleKind::kLimit: return "limit";
  }
  return "?";
}

}  // namespace

RuleRun run_rule_coverage(const std::vector<CoverageStream>& streams) {
  RuleRun run;
  run.streams = streams;
  const auto& rules = validation_rules();
  run.first.assign(rules.size(), -1);
  for (size_t s = 0; s < streams.size(); ++s) {
    std::vector<std::string> ids;
    auto bytes = read_file(streams[s].stream);
    if (!bytes.ok()) {
      ids.push_back("unreadable: " + bytes.status().message());
      run.broken.push_back(ids);
      continue;
    }
    StatusOr<StaticMesh> mesh = StaticMesh();
    if (!streams[s].mesh.empty()) mesh = read_static_mesh(streams[s].mesh);
    if (!mesh.ok()) {
      ids.push_back("unreadable: " + mesh.status().message());
      run.broken.push_back(ids);
      continue;
    }
    const ValidationReport r =
        validate_stream(bytes->data(), bytes->size(), streams[s].mesh.empty() ? nullptr : &*mesh);
    for (const StreamViolation& v : r.violations) {
      if (std::find(ids.begin(), ids.end(), v.rule) != ids.end()) continue;
      ids.push_back(v.rule);
      const RuleInfo* info = find_validation_rule(v.rule);
      if (!info) {
        run.unknown.push_back(v.rule + " (" + streams[s].name + ")");
        continue;
      }
      const size_t i = static_cast<size_t>(info - rules.data());
      if (run.first[i] < 0) run.first[i] = static_cast<int>(s);
    }
    run.broken.push_back(ids);
  }
  return run;
}

bool rule_coverage_complete(const RuleRun& run) {
  const auto& rules = validation_rules();
  for (size_t i = 0; i < rules.size(); ++i)
    if (run.first[i] < 0 && rules[i].kind != RuleKind::kLimit) return false;
  return run.unknown.empty();
}

std::string rule_coverage_text(const RuleRun& run) {
  const auto& rules = validation_rules();
  size_t broken = 0, rules_count = 0;
  for (size_t i = 0; i < rules.size(); ++i) {
    if (rules[i].kind == RuleKind::kLimit) continue;
    ++rules_count;
    broken += run.first[i] >= 0;
  }
  std::string o = fmt::format("rules of famc validate broken by {} stream(s): {} of {}\n",
                              run.streams.size(), broken, rules_count);
  for (size_t i = 0; i < rules.size(); ++i) {
    const std::string by = run.first[i] >= 0 ? run.streams[static_cast<size_t>(run.first[i])].name
                           : rules[i].kind == RuleKind::kLimit
                               ? "(a cap of the decoder, not a rule)"
                               : "NEVER BROKEN";
    o += fmt::format("  {:<34} {:<9} {}\n", rules[i].id, rule_kind_name(rules[i].kind), by);
  }
  for (const std::string& u : run.unknown) o += "  reported, not in the registry: " + u + "\n";
  for (size_t s = 0; s < run.streams.size(); ++s)
    if (run.broken[s].empty()) o += "  conforms, breaks no rule: " + run.streams[s].name + "\n";
  return o;
}

std::string rule_coverage_markdown(const RuleRun& run) {
  const auto& rules = validation_rules();
  std::string o =
      "# Rules of famc validate\n\n| rule | kind | first stream | what |\n|---|---|---|---|\n";
  for (size_t i = 0; i < rules.size(); ++i)
    o += fmt::format("| `{}` | {} | {} | {} |\n", rules[i].id, rule_kind_name(rules[i].kind),
                     run.first[i] >= 0 ? run.streams[static_cast<size_t>(run.first[i])].name
                     : rules[i].kind == RuleKind::kLimit ? "(a cap)"
                                                         : "**never**",
                     rules[i].description);
  for (const std::string& u : run.unknown) o += "\nReported, not in the registry: " + u + "\n";
  return o;
}

std::string rule_coverage_json(const RuleRun& run) {
  const auto& rules = validation_rules();
  std::string o = fmt::format("{{\n  \"complete\": {},\n  \"rules\": [",
                              rule_coverage_complete(run) ? "true" : "false");
  for (size_t i = 0; i < rules.size(); ++i)
    o += fmt::format(
        "{}\n    {{\"id\": {}, \"kind\": {}, \"place\": {}, \"description\": {}, "
        "\"first_stream\": {}}}",
        i ? "," : "", json_string(rules[i].id), json_string(rule_kind_name(rules[i].kind)),
        json_string(rules[i].place), json_string(rules[i].description),
        run.first[i] < 0 ? "null"
                         : json_string(run.streams[static_cast<size_t>(run.first[i])].name));
  o += "\n  ],\n  \"streams\": [";
  for (size_t s = 0; s < run.streams.size(); ++s) {
    std::string ids;
    for (size_t k = 0; k < run.broken[s].size(); ++k)
      ids += (k ? ", " : "") + json_string(run.broken[s][k]);
    o += fmt::format("{}\n    {{\"name\": {}, \"stream\": {}, \"rules\": [{}]}}", s ? "," : "",
                     json_string(run.streams[s].name), json_string(run.streams[s].stream), ids);
  }
  o += "\n  ],\n  \"unknown\": [";
  for (size_t k = 0; k < run.unknown.size(); ++k)
    o += (k ? ", " : "") + json_string(run.unknown[k]);
  return o + "]\n}\n";
}

}  // namespace famc::conformance
