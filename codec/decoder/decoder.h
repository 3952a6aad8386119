// The FAMC decoder, for library users: decodes a whole stream against its static mesh and
// hands the decoded frames to a FrameSink one segment at a time, so that a caller that
// writes them out never holds more than one segment's geometry.
//
//   famc::decoder::DecodeOptions opt;            // all quality layers, strict
//   famc::decoder::AnimationCollector frames;    // or a sink of decoded_output.h
//   auto report = famc::decoder::decode_stream(bytes.data(), bytes.size(), mesh, opt, frames);
//
// Errors name the element and its byte offset ("weights at byte 323: ..."). transformType
// 2..4 (layered decomposition) gives kUnsupported.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "codec/decoder/diagnostics.h"
#include "codec/decoder/segment_decoder.h"
#include "codec/mesh/animation.h"
#include "codec/mesh/static_mesh.h"
#include "codec/status.h"

namespace famc::decoder {

// What the whole stream decodes to, known before the first frame.
struct StreamLayout {
  size_t segments = 0;
  size_t frames = 0;  // output frames: frames 1..F of every segment
  size_t vertices = 0, normals = 0, colors = 0;
  bool normals_animated = false;  // in some segment
  bool colors_animated = false;
};

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual Status begin(const StreamLayout& /*layout*/) { return Status(); }
  // The segments in stream order; `seg` is only valid during the call.
  virtual Status segment(const DecodedSegment& seg) = 0;
  // The same for a segment the decoder has no further use for: a sink may take its frames
  // rather than copy them.
  virtual Status take_segment(DecodedSegment&& seg) { return segment(seg); }
  // After the last segment: make the output final (e.g. rename temporary files).
  virtual Status finish() { return Status(); }
  // Decoding failed after begin(): discard whatever was written.
  virtual void abort() {}
};

struct DecodeReport {
  size_t segments = 0;
  size_t frames = 0;
  std::vector<Violation> violations;  // lenient mode only
};

// Parses and decodes `data` (strictly, unless options.lenient), calling sink.begin, then
// sink.segment for every segment, then sink.finish; on any failure sink.abort.
StatusOr<DecodeReport> decode_stream(const uint8_t* data, size_t size, const StaticMesh& mesh,
                                     const DecodeOptions& options, FrameSink& sink);

// Keeps every frame in memory (frame-major), e.g. for tests and small animations.
class AnimationCollector : public FrameSink {
 public:
  Status begin(const StreamLayout& layout) override;
  Status segment(const DecodedSegment& seg) override;
  // The frames of a stream of one segment are taken, not copied.
  Status take_segment(DecodedSegment&& seg) override;

  StreamLayout layout;
  const StaticMesh* mesh = nullptr;  // set it to fill frames without animated normals
  std::vector<float> coords;         // frames x V x 3
  std::vector<float> normals;        // frames x N x 3 when layout.normals_animated
  std::vector<float> colors;         // frames x C x 3 when layout.colors_animated

  // What was collected as an animation of `mesh` (uniform keys, a second a frame); moves the
  // frames out.
  Animation take_animation(const StaticMesh& mesh);
};

}  // namespace famc::decoder
