// The pieces of famc inspect's page data, written by report_stream.cc (summary, trace,
// validation) and report_view.cc (the decoded frames and their error).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "codec/famc_stream.h"
#include "tools/inspect/json_writer.h"
#include "tools/inspect/report.h"

namespace famc::inspect::detail {

// The page's binary arrays, each one base64 in a script element of its own, decoded by the
// page only when it needs it. Those of more than a few kilobytes are deflated (zlib format,
// which the page inflates with the standard DecompressionStream): the page's size, not its
// scripts, is most of its loading time.
class Blobs {
 public:
  struct Blob {
    std::string base64;
    bool deflated = false;
  };
  int add(const std::vector<uint8_t>& bytes);  // the blob's id
  const std::vector<Blob>& encoded() const { return encoded_; }

 private:
  std::vector<Blob> encoded_;
};

// What the stream pass learnt, for the view pass.
struct StreamFacts {
  std::vector<AnimationSegment> segments;  // the segments that parsed, in stream order
  size_t parsed_bytes = 0;                 // the bytes those segments take
  Status parse_status;                     // the first syntax error, if any
};

// "stream", "segments", "trace" and "validation"; the symbols of the CABAC blocks go to
// `symbols_json` (its own script element, parsed by the page on demand).
void write_stream_sections(JsonWriter& j, const ReportInput& in, StreamFacts& facts,
                           std::string& symbols_json, ReportStats& stats);

// "view": the decodes the 3D view offers (all layers, and each quality, spatial and temporal
// layer choice the stream has), quantised into blobs, with the error against the original.
Status write_view_section(JsonWriter& j, const ReportInput& in, const StreamFacts& facts,
                          Blobs& blobs, ReportStats& stats);

}  // namespace famc::inspect::detail
