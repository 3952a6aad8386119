#include "codec/validate/validator.h"

#include <fmt/format.h>

#include <cstdlib>
#include <set>

#include "codec/decoder/decoded_output.h"
#include "codec/decoder/decoder.h"
#include "codec/famc_stream.h"
#include "codec/io/json_text.h"
#include "codec/trace/famc_trace.h"
#include "codec/validate/rules.h"

namespace famc {

namespace {

bool contains(const std::string& s, const char* what) {
  return s.find(what) != std::string::npos;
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
  // The decoding process and the table's checks tag their errors; the generated reader's own
  // rules (ranges, the start code, sizes) are told by their wording (codec/syntax/visitors.cc).
  v.rule = tagged_rule(m);
  if (!v.rule.empty()) return v;
  if (st.code() == StatusCode::kTruncated) {
    v.rule = rule::kStreamTruncated;
  } else if (st.code() == StatusCode::kUnsupported && contains(m, "above the limit of")) {
    v.rule = rule::kDecodeLimit;  // a cap of DecodeLimits, not a rule of the stream
  } else if (st.code() != StatusCode::kInvalidStream) {
    // Not the stream's fault: the static mesh, a file, an option ("decode.invalid-argument").
    v.rule = std::string("decode.") + status_code_name(st.code());
    for (char& c : v.rule)
      if (c == ' ') c = '-';
  } else if (contains(m, "is out of range")) {
    v.rule = rule::kSyntaxRange;
  } else if (v.element == "startCode" && contains(m, " is not 0x")) {
    // Past the first segment, bytes that do not start a segment are trailing bytes.
    v.rule = v.byte_offset > 0 ? rule::kStreamTrailingBytes : rule::kSyntaxStartCode;
  } else if (v.element == "animationSegmentSize" ||
             contains(m, "the end that animationSegmentSize declares") ||
             contains(m, " bits each do not fit in the ")) {
    v.rule = rule::kSegmentSize;  // elements past the declared end (a count too), or short of it
  } else {
    // The reader's structural checks that the table never lets a stream reach (alignment,
    // Exp-Golomb fields, negative sizes): an untagged error is a bug of famc, not a rule.
    v.rule = "unclassified";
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
          r.violations.push_back({rule::kMeshConsistency, "mask", mask.offset,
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
    sv.rule = v.id;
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
