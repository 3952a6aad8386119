// famc rd: a rate-distortion sweep of the encoder (every transform mode at a geometric range
// of max errors), with two practical baselines, Draco per frame and meshoptimizer's morph
// targets (gltfpack's EXT_meshopt_compression), and the reference encoder's streams of the
// same input; DIR/rd.csv and a hand-written SVG plot DIR/rd.svg (bpvf against KG error).

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "codec/encoder/encoder.h"
#include "codec/io/file_io.h"
#include "codec/mesh/animation_io.h"
#include "codec/mesh/draco_frames.h"
#include "codec/mesh/mesh_io.h"
#include "codec/mesh/meshopt_frames.h"
#include "codec/metrics/metrics.h"
#include "tools/famc/commands.h"

namespace famc::cli {

namespace {

const char* const kModes[] = {"lift", "dct", "ld", "lift+ld", "dct+ld"};
const char* const kColors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd"};
constexpr const char* kDracoColor = "#555555";
constexpr const char* kMeshoptColor = "#8c564b";

// The baselines' dash patterns.
const char* dashes(const std::string& series) {
  if (series == "draco") return " stroke-dasharray=\"6 4\"";
  if (series == "meshopt") return " stroke-dasharray=\"2 3\"";
  return "";
}

struct Point {
  std::string series;     // lift .. dct+ld, draco, meshopt, ref lift .. ref dct+ld
  std::string parameter;  // max error / diagonal (famc, meshopt), Draco bits, or the reference case
  size_t bytes = 0;
  double bpvf = 0, max_error = 0, rmse = 0, kg = 0;
};

StatusOr<Point> measure(const std::string& series, const std::string& parameter,
                        const Animation& original, const std::vector<float>& decoded,
                        size_t bytes) {
  FAMC_ASSIGN_OR_RETURN(const metrics::CoordinateErrors e,
                        metrics::coordinate_errors(original.coords.data(), decoded.data(),
                                                   original.frames, original.vertices()));
  Point p;
  p.series = series;
  p.parameter = parameter;
  p.bytes = bytes;
  p.bpvf = metrics::bits_per_vertex_frame(bytes, original.vertices(), original.frames);
  p.max_error = e.max_abs;
  p.rmse = e.rmse;
  p.kg = e.kg;
  return p;
}

std::string file_stem(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  std::string s = path.substr(slash == std::string::npos ? 0 : slash + 1);
  return s.substr(0, s.find('.'));
}

// cases.tsv rows as column -> value.
std::vector<std::map<std::string, std::string>> read_tsv(const std::string& path) {
  std::vector<std::map<std::string, std::string>> rows;
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> header;
  auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string cell;
    while (std::getline(ss, cell, '\t')) out.push_back(cell);
    return out;
  };
  if (!std::getline(in, line)) return rows;
  header = split(line);
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line);
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
    rows.push_back(std::move(row));
  }
  return rows;
}

// --- The plot --------------------------------------------------------------------------------

struct LogAxis {
  double lo, hi;  // decades
  double at(double value, double from, double to) const {
    return from + (std::log10(value) - lo) / (hi - lo) * (to - from);
  }
};

LogAxis log_axis(double lo, double hi) {
  double a = std::floor(std::log10(lo)), b = std::ceil(std::log10(hi));
  if (b <= a) b = a + 1;
  return {a, b};
}

std::string tick_label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string svg_plot(const std::vector<Point>& points, const std::string& title) {
  const double W = 820, H = 560, left = 80, right = 210, top = 50, bottom = 70;
  const double x0 = left, x1 = W - right, y0 = H - bottom, y1 = top;
  double bmin = INFINITY, bmax = 0, kmin = INFINITY, kmax = 0;
  for (const Point& p : points) {
    if (!(p.bpvf > 0 && p.kg > 0 && std::isfinite(p.kg))) continue;
    bmin = std::min(bmin, p.bpvf), bmax = std::max(bmax, p.bpvf);
    kmin = std::min(kmin, p.kg), kmax = std::max(kmax, p.kg);
  }
  if (!(bmax > 0)) bmin = 0.1, bmax = 10, kmin = 0.1, kmax = 10;
  const LogAxis ax = log_axis(bmin, bmax), ay = log_axis(kmin, kmax);
  auto X = [&](double v) { return ax.at(v, x0, x1); };
  auto Y = [&](double v) { return ay.at(v, y0, y1); };

  std::string s;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%g\" height=\"%g\" "
                "viewBox=\"0 0 %g %g\" font-family=\"sans-serif\" font-size=\"12\">\n"
                "<rect width=\"%g\" height=\"%g\" fill=\"white\"/>\n",
                W, H, W, H, W, H);
  s += buf;
  auto esc = [](const std::string& t) {
    std::string o;
    for (char c : t) {
      if (c == '<')
        o += "&lt;";
      else if (c == '>')
        o += "&gt;";
      else if (c == '&')
        o += "&amp;";
      else
        o += c;
    }
    return o;
  };
  std::snprintf(buf, sizeof buf,
                "<text x=\"%g\" y=\"28\" text-anchor=\"middle\" font-size=\"15\">%s</text>\n",
                (x0 + x1) / 2, esc(title).c_str());
  s += buf;

  // Grid and ticks: every decade labelled, 2 and 5 in between as light lines.
  s += "<g stroke=\"#dddddd\" stroke-width=\"1\">\n";
  for (double d = ax.lo; d <= ax.hi; ++d)
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = m * std::pow(10.0, d);
      if (std::log10(v) > ax.hi + 1e-9) continue;
      std::snprintf(buf, sizeof buf, "<line x1=\"%.2f\" y1=\"%g\" x2=\"%.2f\" y2=\"%g\"/>\n", X(v),
                    y0, X(v), y1);
      s += buf;
    }
  for (double d = ay.lo; d <= ay.hi; ++d)
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = m * std::pow(10.0, d);
      if (std::log10(v) > ay.hi + 1e-9) continue;
      std::snprintf(buf, sizeof buf, "<line x1=\"%g\" y1=\"%.2f\" x2=\"%g\" y2=\"%.2f\"/>\n", x0,
                    Y(v), x1, Y(v));
      s += buf;
    }
  s += "</g>\n<g fill=\"black\">\n";
  for (double d = ax.lo; d <= ax.hi; ++d)
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = m * std::pow(10.0, d);
      if (std::log10(v) > ax.hi + 1e-9) continue;
      std::snprintf(buf, sizeof buf,
                    "<line x1=\"%.2f\" y1=\"%g\" x2=\"%.2f\" y2=\"%g\" stroke=\"black\"/>"
                    "<text x=\"%.2f\" y=\"%g\" text-anchor=\"middle\">%s</text>\n",
                    X(v), y0, X(v), y0 + (m == 1 ? 6 : 3), X(v), y0 + 20, tick_label(v).c_str());
      s += buf;
    }
  for (double d = ay.lo; d <= ay.hi; ++d)
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = m * std::pow(10.0, d);
      if (std::log10(v) > ay.hi + 1e-9) continue;
      std::snprintf(buf, sizeof buf,
                    "<line x1=\"%g\" y1=\"%.2f\" x2=\"%g\" y2=\"%.2f\" stroke=\"black\"/>"
                    "<text x=\"%g\" y=\"%.2f\" text-anchor=\"end\">%s</text>\n",
                    x0 - (m == 1 ? 6 : 3), Y(v), x0, Y(v), x0 - 9, Y(v) + 4, tick_label(v).c_str());
      s += buf;
    }
  std::snprintf(buf, sizeof buf,
                "</g>\n<rect x=\"%g\" y=\"%g\" width=\"%g\" height=\"%g\" fill=\"none\" "
                "stroke=\"black\"/>\n"
                "<text x=\"%g\" y=\"%g\" text-anchor=\"middle\">rate: bits per vertex per frame "
                "(log)</text>\n"
                "<text x=\"%g\" y=\"%g\" text-anchor=\"middle\" transform=\"rotate(-90 %g %g)\">"
                "KG error, %% (log)</text>\n",
                x0, y1, x1 - x0, y0 - y1, (x0 + x1) / 2, H - 22, 24.0, (y0 + y1) / 2, 24.0,
                (y0 + y1) / 2);
  s += buf;

  // Curves (one path each, points in rate order) with their markers; reference points alone.
  std::vector<std::pair<std::string, std::string>> legend;  // series, colour
  auto color_of = [](const std::string& series) -> std::string {
    for (size_t m = 0; m < 5; ++m)
      if (series == kModes[m] || series == std::string("ref ") + kModes[m]) return kColors[m];
    return series == "meshopt" ? kMeshoptColor : kDracoColor;
  };
  std::vector<std::string> order(std::begin(kModes), std::end(kModes));
  order.push_back("draco");
  order.push_back("meshopt");
  for (const char* m : kModes) order.push_back(std::string("ref ") + m);
  for (const std::string& series : order) {
    std::vector<const Point*> pts;
    for (const Point& p : points)
      if (p.series == series && p.bpvf > 0 && p.kg > 0 && std::isfinite(p.kg)) pts.push_back(&p);
    if (pts.empty()) continue;
    std::sort(pts.begin(), pts.end(),
              [](const Point* a, const Point* b) { return a->bpvf < b->bpvf; });
    const std::string color = color_of(series);
    legend.emplace_back(series, color);
    const bool reference = series.compare(0, 4, "ref ") == 0;
    if (!reference) {
      std::string d;
      for (const Point* p : pts) {
        std::snprintf(buf, sizeof buf, "%s%.2f %.2f", d.empty() ? "M" : " L", X(p->bpvf), Y(p->kg));
        d += buf;
      }
      std::snprintf(buf, sizeof buf,
                    "<path class=\"curve\" data-series=\"%s\" d=\"%s\" fill=\"none\" "
                    "stroke=\"%s\" stroke-width=\"2\"%s/>\n",
                    esc(series).c_str(), d.c_str(), color.c_str(), dashes(series));
      s += buf;
    }
    for (const Point* p : pts) {
      if (reference)
        std::snprintf(buf, sizeof buf,
                      "<rect x=\"%.2f\" y=\"%.2f\" width=\"9\" height=\"9\" fill=\"white\" "
                      "stroke=\"%s\" stroke-width=\"2\"><title>%s %s</title></rect>\n",
                      X(p->bpvf) - 4.5, Y(p->kg) - 4.5, color.c_str(), esc(series).c_str(),
                      esc(p->parameter).c_str());
      else
        std::snprintf(buf, sizeof buf,
                      "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"3\" fill=\"%s\"><title>%s %s</title>"
                      "</circle>\n",
                      X(p->bpvf), Y(p->kg), color.c_str(), esc(series).c_str(),
                      esc(p->parameter).c_str());
      s += buf;
    }
  }

  // Legend, right of the plot.
  double ly = y1 + 10;
  for (const auto& [series, color] : legend) {
    const bool reference = series.compare(0, 4, "ref ") == 0;
    if (reference)
      std::snprintf(buf, sizeof buf,
                    "<rect x=\"%g\" y=\"%g\" width=\"9\" height=\"9\" fill=\"white\" stroke=\"%s\" "
                    "stroke-width=\"2\"/>",
                    x1 + 25.5, ly - 4.5, color.c_str());
    else
      std::snprintf(buf, sizeof buf,
                    "<line x1=\"%g\" y1=\"%g\" x2=\"%g\" y2=\"%g\" stroke=\"%s\" "
                    "stroke-width=\"2\"%s/>",
                    x1 + 15, ly, x1 + 45, ly, color.c_str(), dashes(series));
    s += buf;
    const std::string label = series == "draco"     ? "Draco per frame"
                              : series == "meshopt" ? "meshopt morph targets"
                              : reference           ? "reference " + series.substr(4)
                                                    : "famc " + series;
    std::snprintf(buf, sizeof buf, "<text x=\"%g\" y=\"%g\">%s</text>\n", x1 + 52, ly + 4,
                  esc(label).c_str());
    s += buf;
    ly += 20;
  }
  s += "</svg>\n";
  return s;
}

}  // namespace

int cmd_rd(const Command& c, int argc, char** argv) {
  bool draco = true, meshopt = true;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::string(argv[i]) == "--no-draco")
      draco = false;
    else if (std::string(argv[i]) == "--no-meshopt")
      meshopt = false;
    else
      rest.push_back(argv[i]);
  }
  Args a;
  int rc = 0;
  if (!parse_args(
          c, static_cast<int>(rest.size()), rest.data(),
          {"-o", "--static-mesh", "--points", "--modes", "--draco-bits", "--shared", "--threads"},
          a, rc))
    return rc;
  if (a.positional.size() != 1) return usage_error(c, "expects one INPUT animation");
  const std::string dir = a.option("-o");
  if (dir.empty()) return usage_error(c, "give -o DIR");
  int points = 7, threads = 0, bits_lo = 8, bits_hi = 14;
  if (const std::string p = a.option("--points"); !p.empty()) {
    char* end = nullptr;
    const long n = std::strtol(p.c_str(), &end, 10);
    if (*end || n < 1 || n > 64) return usage_error(c, "--points takes a count 1..64");
    points = int(n);
  }
  if (const std::string t = a.option("--threads"); !t.empty()) {
    char* end = nullptr;
    const long n = std::strtol(t.c_str(), &end, 10);
    if (*end || n < 0 || n > 1024) return usage_error(c, "--threads takes a count 0..1024");
    threads = int(n);
  }
  if (const std::string b = a.option("--draco-bits"); !b.empty()) {
    if (std::sscanf(b.c_str(), "%d-%d", &bits_lo, &bits_hi) != 2 || bits_lo < 1 || bits_hi > 30 ||
        bits_lo > bits_hi)
      return usage_error(c, "--draco-bits takes LO-HI within 1..30");
  }
  std::vector<int> modes;
  {
    std::stringstream ss(a.option("--modes", "lift,dct,ld,lift+ld,dct+ld"));
    std::string m;
    while (std::getline(ss, m, ',')) {
      int found = -1;
      for (int k = 0; k < 5; ++k)
        if (m == kModes[k]) found = k;
      if (found < 0) return usage_error(c, "--modes: unknown mode '" + m + "'");
      modes.push_back(found);
    }
  }

  auto anim = read_animation(a.positional[0], a.option("--static-mesh"));
  if (!anim.ok()) return report(anim.status(), "rd");
  ::mkdir(dir.c_str(), 0777);
  const size_t v = anim->vertices(), frames = anim->frames;
  const double diagonal = metrics::bounding_box_diagonal(anim->coords.data(), v);
  std::vector<Point> rows;
  auto add = [&](StatusOr<Point> p) {
    if (!p.ok()) {
      std::fprintf(stderr, "famc rd: %s\n", p.status().message().c_str());
      return;
    }
    std::printf("%-12s %-18s %9zu bytes %8.3f bpvf  max %-10.4g rmse %-10.4g KG %.4g\n",
                p->series.c_str(), p->parameter.c_str(), p->bytes, p->bpvf, p->max_error, p->rmse,
                p->kg);
    std::fflush(stdout);
    rows.push_back(std::move(*p));
  };

  // The encoder and meshopt: max error from 0.005% to 2% of the diagonal, geometric (the low
  // end reaches the reference streams' errors).
  auto fraction_at = [&](int i) {
    return points == 1 ? 2e-3 : 5e-5 * std::pow(400.0, double(i) / double(points - 1));
  };
  for (int m : modes) {
    for (int i = 0; i < points; ++i) {
      const double fraction = fraction_at(i);
      encoder::EncodeOptions o;
      o.transform = m;
      o.max_error = fraction * diagonal;
      o.threads = threads;
      char param[32];
      std::snprintf(param, sizeof param, "%.4g", fraction);
      auto r = encoder::encode_animation(*anim, o);
      if (!r.ok()) {
        std::fprintf(stderr, "famc rd: %s at %s: %s\n", kModes[m], param,
                     r.status().message().c_str());
        continue;
      }
      auto decoded =
          metrics::decode_animation(r->stream.data(), r->stream.size(), anim->mesh, threads);
      if (!decoded.ok()) {
        std::fprintf(stderr, "famc rd: %s at %s: our decoder: %s\n", kModes[m], param,
                     decoded.status().message().c_str());
        continue;
      }
      add(measure(kModes[m], param, *anim, decoded->coords, r->stream.size()));
    }
  }

  // Draco, every frame on its own.
  if (draco && !anim->mesh.faces.empty())
    for (int bits = bits_lo; bits <= bits_hi; ++bits) {
      auto d = draco_frames(*anim, bits);
      if (!d.ok()) {
        std::fprintf(stderr, "famc rd: draco %d bits: %s\n", bits, d.status().message().c_str());
        continue;
      }
      add(measure("draco", std::to_string(bits), *anim, d->coords, d->bytes));
    }

  // meshopt: the frames as morph targets on a grid that keeps each within the max error.
  if (meshopt && !anim->mesh.faces.empty())
    for (int i = 0; i < points; ++i) {
      char param[32];
      std::snprintf(param, sizeof param, "%.4g", fraction_at(i));
      auto d = meshopt_frames(*anim, fraction_at(i) * diagonal);
      if (!d.ok()) {
        std::fprintf(stderr, "famc rd: meshopt at %s: %s\n", param, d.status().message().c_str());
        continue;
      }
      add(measure("meshopt", param, *anim, d->coords, d->bytes));
    }

  // The reference encoder's streams of this input (conformance/cases.tsv), decoded here.
  std::string shared = a.option("--shared");
  if (shared.empty())
    shared = std::getenv("FAMC_SHARED") ? std::getenv("FAMC_SHARED") : "../shared";
  const std::string model = file_stem(a.positional[0]);
  for (const auto& row : read_tsv(shared + "/conformance/cases.tsv")) {
    auto get = [&](const char* k) {
      auto it = row.find(k);
      return it == row.end() ? std::string() : it->second;
    };
    if (get("model") != model) continue;
    const std::string name = get("case");
    const int t = std::atoi(get("transform").c_str());
    if (t < 0 || t > 4) continue;
    const std::string base = shared + "/conformance/streams/" + name;
    auto bytes = read_file(base + ".famc");
    auto mesh = read_static_mesh(base + ".static.wrl");
    if (!bytes.ok() || !mesh.ok()) continue;
    if (mesh->num_vertices() != v) continue;
    auto decoded = metrics::decode_animation(bytes->data(), bytes->size(), *mesh, threads);
    if (!decoded.ok() || decoded->frames != frames) {
      std::fprintf(stderr, "famc rd: %s: not comparable with %s\n", name.c_str(),
                   a.positional[0].c_str());
      continue;
    }
    add(measure(std::string("ref ") + kModes[t], name, *anim, decoded->coords, bytes->size()));
  }

  std::string csv = "mode,parameter,bytes,bpvf,max_error,rmse,kg\n";
  for (const Point& p : rows) {
    char line[256];
    std::snprintf(line, sizeof line, "%s,%s,%zu,%.6g,%.9g,%.9g,%.9g\n", p.series.c_str(),
                  p.parameter.c_str(), p.bytes, p.bpvf, p.max_error, p.rmse, p.kg);
    csv += line;
  }
  const std::string title =
      model + ": " + std::to_string(v) + " vertices, " + std::to_string(frames) + " frames";
  if (Status st = write_file_atomic(dir + "/rd.csv", csv); !st.ok()) return report(st, "rd");
  if (Status st = write_file_atomic(dir + "/rd.svg", svg_plot(rows, title)); !st.ok())
    return report(st, "rd");
  std::printf("%s/rd.csv, %s/rd.svg: %zu points\n", dir.c_str(), dir.c_str(), rows.size());
  return 0;
}

}  // namespace famc::cli
