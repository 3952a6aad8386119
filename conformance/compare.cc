#include "conformance/compare.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace famc::conformance {

namespace {

std::string fmt_g(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

std::string line_text(const TraceLine& l) {
  return std::string(l.offset) + " " + std::string(l.element) + " " + std::string(l.value);
}

}  // namespace

std::vector<TraceLine> trace_lines(std::string_view text) {
  std::vector<TraceLine> out;
  size_t pos = 0, number = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty() || line[0] == '#') continue;
    TraceLine t;
    t.source_line = number;
    std::string_view* cols[3] = {&t.offset, &t.element, &t.value};
    size_t start = 0;
    for (int c = 0; c < 3; ++c) {
      const size_t tab = line.find('\t', start);
      *cols[c] =
          line.substr(start, tab == std::string_view::npos ? std::string_view::npos : tab - start);
      if (tab == std::string_view::npos) break;
      start = tab + 1;
    }
    out.push_back(t);
  }
  return out;
}

std::optional<Divergence> compare_traces(std::string_view actual, std::string_view expected) {
  const std::vector<TraceLine> a = trace_lines(actual), e = trace_lines(expected);
  const size_t n = std::min(a.size(), e.size());
  for (size_t i = 0; i <= n; ++i) {
    if (i == n && a.size() == e.size()) return std::nullopt;
    Divergence d;
    d.check = "trace";
    d.line = i + 1;
    if (i == n) {
      if (a.size() < e.size()) {
        const TraceLine& r = e[i];
        d.offset = std::string(r.offset);
        d.element = std::string(r.element);
        d.expected = std::string(r.value);
        d.text = "trace line " + std::to_string(i + 1) + " (reference line " +
                 std::to_string(r.source_line) + "): " + std::string(r.element) + " at byte " +
                 std::string(r.offset) + ": the decoder's trace ends after " +
                 std::to_string(a.size()) + " lines (reference '" + line_text(r) + "')";
      } else {
        const TraceLine& o = a[i];
        d.offset = std::string(o.offset);
        d.element = std::string(o.element);
        d.actual = std::string(o.value);
        d.text = "trace line " + std::to_string(i + 1) + ": " + std::string(o.element) +
                 " at byte " + std::string(o.offset) + ": the reference trace ends after " +
                 std::to_string(e.size()) + " lines (decoder '" + line_text(o) + "')";
      }
      return d;
    }
    const TraceLine &o = a[i], &r = e[i];
    if (o.offset == r.offset && o.element == r.element && o.value == r.value) continue;
    d.offset = std::string(r.offset);
    d.element = std::string(r.element);
    d.expected = std::string(r.value);
    d.actual = std::string(o.value);
    std::string what;
    if (o.element != r.element)
      what = "element '" + std::string(o.element) + "', expected '" + std::string(r.element) + "'";
    else if (o.offset != r.offset)
      what = "offset " + std::string(o.offset) + ", expected " + std::string(r.offset);
    else
      what = "value '" + std::string(o.value) + "', expected '" + std::string(r.value) + "'";
    d.text = "trace line " + std::to_string(i + 1) + " (reference line " +
             std::to_string(r.source_line) + "): " + std::string(r.element) + " at byte " +
             std::string(r.offset) + ": " + what + " (decoder '" + line_text(o) + "', reference '" +
             line_text(r) + "')";
    if (o.element != r.element || o.offset != r.offset) {
      d.actual = line_text(o);
      d.expected = line_text(r);
    }
    return d;
  }
  return std::nullopt;
}

// ------------------------------------------------------------------------------- geometry

namespace {

class TextCursor {
 public:
  TextCursor(std::string_view text, const std::string& name) : text_(text), name_(name) {}
  bool at_end() {
    skip_space();
    return pos_ >= text_.size();
  }
  Status error(const std::string& what) const {
    return Status(StatusCode::kInvalidStream, name_ + ":" + std::to_string(line_) + ": " + what);
  }
  std::string_view word() {
    skip_space();
    const size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }
  Status expect(std::string_view w) {
    const std::string_view got = word();
    if (got != w)
      return error("expected '" + std::string(w) + "', found '" + std::string(got) + "'");
    return Status();
  }
  Status count(size_t& out) {
    const std::string_view w = word();
    const auto r = std::from_chars(w.data(), w.data() + w.size(), out);
    if (w.empty() || r.ec != std::errc() || r.ptr != w.data() + w.size())
      return error("expected a count, found '" + std::string(w) + "'");
    return Status();
  }
  Status floats(size_t n, std::vector<float>& out) {
    out.resize(n);
    for (size_t i = 0; i < n; ++i) {
      skip_space();
      const char* begin = text_.data() + pos_;
      const char* end = text_.data() + text_.size();
      float v = 0;
      const auto r = std::from_chars(begin, end, v);
      if (r.ec != std::errc() || (r.ptr < end && !is_space(*r.ptr))) {
        // from_chars rejects "inf"/"nan" spellings of some printers: try strtof on a copy.
        const std::string_view w = word();
        const std::string s(w);
        char* e = nullptr;
        v = std::strtof(s.c_str(), &e);
        if (s.empty() || *e)
          return error("expected a number (value " + std::to_string(i + 1) + " of " +
                       std::to_string(n) + "), found '" + s + "'");
      } else {
        pos_ += static_cast<size_t>(r.ptr - begin);
      }
      out[i] = v;
    }
    return Status();
  }

 private:
  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
  void skip_space() {
    while (pos_ < text_.size() && is_space(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }
  std::string_view text_;
  std::string name_;
  size_t pos_ = 0, line_ = 1;
};

}  // namespace

StatusOr<Geometry> parse_decoded_text(std::string_view text, const std::string& name) {
  TextCursor c(text, name);
  Geometry g;
  FAMC_TRY(c.expect("frames"));
  FAMC_TRY(c.count(g.frames));
  FAMC_TRY(c.expect("vertices"));
  FAMC_TRY(c.count(g.vertices));
  if (g.frames > (size_t(1) << 24) || g.vertices > (size_t(1) << 26) ||
      g.frames * g.vertices * 3 > text.size())
    return c.error("frames x vertices is larger than the file");
  FAMC_TRY(c.floats(g.frames * g.vertices * 3, g.coords));
  while (!c.at_end()) {
    const std::string_view w = c.word();
    size_t frames = 0, n = 0;
    const bool normals = w == "normals";
    if (!normals && w != "colors")
      return c.error("expected 'normals' or 'colors', found '" + std::string(w) + "'");
    if ((normals && g.has_normals) || (!normals && g.has_colors))
      return c.error(std::string(w) + " given twice");
    FAMC_TRY(c.count(frames));
    FAMC_TRY(c.expect("count"));
    FAMC_TRY(c.count(n));
    if (frames != g.frames)
      return c.error(std::string(w) + " for " + std::to_string(frames) +
                     " frames, coordinates for " + std::to_string(g.frames));
    if (n > (size_t(1) << 26) || frames * n * 3 > text.size())
      return c.error("frames x count is larger than the file");
    if (normals) {
      g.has_normals = true;
      g.normals = n;
      FAMC_TRY(c.floats(frames * n * 3, g.normal_values));
    } else {
      g.has_colors = true;
      g.colors = n;
      FAMC_TRY(c.floats(frames * n * 3, g.color_values));
    }
  }
  return g;
}

double bbox_diagonal(const Geometry& g) {
  if (g.frames == 0 || g.vertices == 0) return 0;
  double lo[3], hi[3];
  for (int k = 0; k < 3; ++k) lo[k] = hi[k] = g.coords[k];
  for (size_t v = 0; v < g.vertices; ++v)
    for (int k = 0; k < 3; ++k) {
      const double x = g.coords[v * 3 + k];
      lo[k] = std::min(lo[k], x);
      hi[k] = std::max(hi[k], x);
    }
  double s = 0;
  for (int k = 0; k < 3; ++k) s += (hi[k] - lo[k]) * (hi[k] - lo[k]);
  return std::sqrt(s);
}

namespace {

// Compares one attribute; fills `first` with the first vector over tolerance.
void compare_vectors(const char* check, const char* noun, const std::vector<float>& actual,
                     const std::vector<float>& expected, size_t per_frame, double tolerance,
                     GeometryStats& stats, double& max_error, std::optional<Divergence>& first) {
  const size_t n = expected.size() / 3;
  for (size_t i = 0; i < n; ++i) {
    double worst = 0;
    bool nan_mismatch = false;
    for (int k = 0; k < 3; ++k) {
      const float a = actual[i * 3 + k], e = expected[i * 3 + k];
      ++stats.values;
      if (std::memcmp(&a, &e, sizeof a) == 0 || (std::isnan(a) && std::isnan(e))) {
        ++stats.exact;
        continue;
      }
      const double err = std::fabs(double(a) - double(e));
      if (std::isnan(err)) nan_mismatch = true;
      worst = std::max(worst, err);
    }
    max_error = std::max(max_error, worst);
    if (worst <= tolerance && !nan_mismatch) continue;
    ++stats.over_tolerance;
    if (first) continue;
    Divergence d;
    d.check = check;
    d.frame = static_cast<int64_t>(i / per_frame);
    d.index = static_cast<int64_t>(i % per_frame);
    for (int k = 0; k < 3; ++k) {
      d.expected_xyz[k] = expected[i * 3 + k];
      d.actual_xyz[k] = actual[i * 3 + k];
    }
    d.error = nan_mismatch ? NAN : worst;
    d.tolerance = tolerance;
    d.text = std::string(check) + ": frame " + std::to_string(d.frame) + " " + noun + " " +
             std::to_string(d.index) + ": decoder (" + fmt_g(d.actual_xyz[0]) + " " +
             fmt_g(d.actual_xyz[1]) + " " + fmt_g(d.actual_xyz[2]) + "), reference (" +
             fmt_g(d.expected_xyz[0]) + " " + fmt_g(d.expected_xyz[1]) + " " +
             fmt_g(d.expected_xyz[2]) + "): error " + fmt_g(d.error) + " > tolerance " +
             fmt_g(tolerance);
    first = d;
  }
}

}  // namespace

std::optional<Divergence> compare_geometry(const Geometry& actual, const Geometry& expected,
                                           double coord_tolerance, double normal_tolerance,
                                           double color_tolerance, GeometryStats* stats_out) {
  GeometryStats local;
  GeometryStats& stats = stats_out ? *stats_out : local;
  auto layout = [&](const std::string& what) {
    Divergence d;
    d.check = "layout";
    d.text = "layout: " + what;
    return d;
  };
  if (actual.frames != expected.frames || actual.vertices != expected.vertices)
    return layout("decoder 'frames " + std::to_string(actual.frames) + " vertices " +
                  std::to_string(actual.vertices) + "', reference 'frames " +
                  std::to_string(expected.frames) + " vertices " +
                  std::to_string(expected.vertices) + "'");
  if (actual.has_normals != expected.has_normals ||
      (expected.has_normals && actual.normals != expected.normals))
    return layout("decoder " +
                  (actual.has_normals ? std::to_string(actual.normals) + " normals"
                                      : std::string("no animated normals")) +
                  ", reference " +
                  (expected.has_normals ? std::to_string(expected.normals) + " normals"
                                        : std::string("no animated normals")));
  if (expected.has_colors && (!actual.has_colors || actual.colors != expected.colors))
    return layout("decoder " + std::to_string(actual.colors) + " colours, reference " +
                  std::to_string(expected.colors));
  std::optional<Divergence> first;
  compare_vectors("coords", "vertex", actual.coords, expected.coords,
                  std::max<size_t>(expected.vertices, 1), coord_tolerance, stats,
                  stats.max_coord_error, first);
  if (expected.has_normals)
    compare_vectors("normals", "normal", actual.normal_values, expected.normal_values,
                    std::max<size_t>(expected.normals, 1), normal_tolerance, stats,
                    stats.max_normal_error, first);
  if (expected.has_colors)
    compare_vectors("colors", "colour", actual.color_values, expected.color_values,
                    std::max<size_t>(expected.colors, 1), color_tolerance, stats,
                    stats.max_color_error, first);
  return first;
}

std::optional<Divergence> compare_bytes(const uint8_t* actual, size_t actual_size,
                                        const uint8_t* expected, size_t expected_size,
                                        const std::string& check) {
  const size_t n = std::min(actual_size, expected_size);
  size_t i = 0;
  while (i < n && actual[i] == expected[i]) ++i;
  if (i == n && actual_size == expected_size) return std::nullopt;
  Divergence d;
  d.check = check;
  d.byte = static_cast<int64_t>(i);
  char buf[160];
  if (i < n) {
    std::snprintf(buf, sizeof buf, "first differing byte %zu: 0x%02X, expected 0x%02X", i,
                  actual[i], expected[i]);
    d.actual = std::to_string(actual[i]);
    d.expected = std::to_string(expected[i]);
  } else {
    std::snprintf(buf, sizeof buf, "%zu bytes, expected %zu (the first %zu agree)", actual_size,
                  expected_size, n);
  }
  d.text = check + ": " + buf;
  return d;
}

}  // namespace famc::conformance
