#include "codec/validate/validator.h"

#include <fmt/format.h>

#include <cstdlib>
#include <set>

#include "codec/decoder/decoded_output.h"
#include "codec/decoder/decoder.h"
#include "codec/famc_stream.h"
#include "codec/trace/famc_trace.h"

namespace famc {

namespace {

bool contains(const std::string& s, const char* what) {
  return s.find(what) != std::string::npos;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      out += fmt::format("\\u{:04x}", c);
      continue;
    }
    out += c;
  }
  return out + "\"";
}

}  // namespace

StreamViolation classify_error(const Status& st) {
  StreamViolation v;
  v.message = st.message();
  const std::string& m = v.message;
  // "ELEMENT at byte N[ bit B]: what"
  const size_t at = m.find(" at byte ");
  if (at != std::string::npos && m.find(':', at) != std::string::npos) {
    v.element = m.substr(0, at);
    v.byte_offset = std::strtoull(m.c_str() + at + 9, nullptr, 10);
  }
  const size_t rule = m.find("[rule ");
  if (rule != std::string::npos) {
    v.rule = m.substr(rule + 6, m.find(']', rule) - rule - 6);
  } else if (st.code() == StatusCode::kTruncated) {
    v.rule = "stream.truncated";
  } else if (contains(m, "is out of range")) {
    v.rule = "syntax.range";
  } else if (contains(m, "startCode") && contains(m, " is not 0x")) {
    v.rule = v.byte_offset > 0 ? "stream.trailing-bytes" : "syntax.start-code";
  } else if (contains(m, " is not 0x")) {
    v.rule = "syntax.fixed";
  } else if (v.element == "animationSegmentSize" ||
             contains(m, "the end that animationSegmentSize declares")) {
    v.rule = "segment.size";
  } else if (contains(m, "CABAC stream ends after") || contains(m, "Vx3 blocks end after") ||
             contains(m, "simplification modes end after")) {
    v.rule = "cabac.consumption";
  } else if (contains(m, "needs more than its") || contains(m, "runs past")) {
    v.rule = "cabac.overrun";
  } else if (contains(m, "terminate bin")) {
    v.rule = "cabac.terminate";
  } else if (st.code() == StatusCode::kUnsupported && contains(m, "above the limit of")) {
    v.rule = "decode.limit";  // a cap of DecodeLimits, not a rule of the stream
  } else if (contains(m, "static mesh")) {
    v.rule = "mesh.consistency";
  } else {
    v.rule = std::string("decode.") + status_code_name(st.code());
    for (char& c : v.rule)
      if (c == ' ') c = '-';
  }
  return v;
}

ValidationReport validate_stream(const uint8_t* data, size_t size, const StaticMesh* mesh) {
  return validate_stream(data, size, mesh, decoder::DecodeLimits());
}

ValidationReport validate_stream(const uint8_t* data, size_t size, const StaticMesh* mesh,
                                 const decoder::DecodeLimits& limits) {
  ValidationReport r;
  r.bytes = size;
  // Where the current segment's mask is, from the reader (not from a layout of our own).
  class MaskOffset : public syntax_rt::TraceSink {
   public:
    void element(size_t at, std::string_view name, std::string_view, std::string_view) override {
      if (name == "mask") offset = at;
    }
    void mark(std::string_view) override {}
    size_t offset = 0;
  } mask;
  // 1. Syntax. Past a syntax error nothing is defined.
  Status syntax = parse_stream(
      data, size,
      [&](AnimationSegment& seg, size_t, size_t) {
        ++r.segments;
        if (!mesh) return Status();
        // 2. What the segment says of the static mesh.
        const char* missing = seg.isNormalAnimated && mesh->num_normals() == 0 ? "normals"
                              : seg.isColorAnimated && mesh->num_colors() == 0 ? "colours"
                                                                               : nullptr;
        if (missing)
          r.violations.push_back({"mesh.consistency", "mask", mask.offset,
                                  "mask at byte " + std::to_string(mask.offset) +
                                      ": the segment animates " + missing +
                                      ", but the static mesh has none"});
        return Status();
      },
      &mask);
  if (!syntax.ok()) {
    r.violations.push_back(classify_error(syntax));
    return r;
  }
  if (!mesh || !r.violations.empty()) return r;
  // 3. Every CABAC block decoded, each consuming exactly its bytes.
  TraceResult t = trace_stream(data, size, mesh, TraceLevel::kSymbols, limits);
  if (!t.status.ok()) {
    r.violations.push_back(classify_error(t.status));
    return r;
  }
  // 4. The decoding process, going on past each violation where decoding stays defined.
  r.mesh_checked = true;
  decoder::DecodeOptions opt;
  opt.lenient = true;
  opt.limits = limits;
  decoder::NullSink sink;
  auto d = decoder::decode_stream(data, size, *mesh, opt, sink);
  if (!d.ok()) {
    r.violations.push_back(classify_error(d.status()));
    return r;
  }
  for (const decoder::Violation& v : d->violations) {
    StreamViolation sv;
    sv.rule = "decode.rule";
    sv.element = v.element;
    sv.byte_offset = v.byte_offset;
    sv.message = decoder::describe(v);
    r.violations.push_back(sv);
  }
  return r;
}

std::string validation_json(const std::string& stream, const ValidationReport& r) {
  std::string out = "{\n  \"stream\": " + json_string(stream) + ",\n";
  out += fmt::format("  \"bytes\": {},\n  \"segments\": {},\n  \"decoding_checked\": {},\n",
                     r.bytes, r.segments, r.mesh_checked ? "true" : "false");
  out += fmt::format("  \"conforms\": {},\n  \"violations\": [", r.conforms() ? "true" : "false");
  for (size_t i = 0; i < r.violations.size(); ++i) {
    const StreamViolation& v = r.violations[i];
    out += fmt::format(
        "{}\n    {{\"rule\": {}, \"element\": {}, \"byte_offset\": {}, \"message\": {}}}",
        i ? "," : "", json_string(v.rule), json_string(v.element), v.byte_offset,
        json_string(v.message));
  }
  out += r.violations.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return out;
}

}  // namespace famc
