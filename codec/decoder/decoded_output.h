// Where decoded frames go: the canonical text of ../shared/conformance/README.md
// ("frames F vertices V", F x V lines "x y z" with %.9g, then "normals F count N" and the
// normals when they are animated), one mesh file a frame, or one hash line a frame.
// Files are written completely or not at all: temporary files, renamed by finish(), removed
// by abort().
#pragma once

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "codec/decoder/decoder.h"
#include "codec/decoder/parallel.h"
#include "codec/io/file_io.h"
#include "codec/io/text_buffer.h"
#include "codec/mesh/gltf_writer.h"
#include "codec/mesh/mesh_io.h"
#include "codec/mesh/static_mesh.h"

namespace famc::decoder {

class CanonicalTextSink : public FrameSink {
 public:
  // Formats on up to `threads` threads (0 = one per hardware thread).
  CanonicalTextSink(std::string path, const StaticMesh& mesh, int threads = 0);
  ~CanonicalTextSink() override;
  Status begin(const StreamLayout& layout) override;
  Status segment(const DecodedSegment& seg) override;
  Status finish() override;
  void abort() override;

 private:
  std::string path_;
  TemporaryFile tmp_;          // none when path_ is a device or pipe, written in place
  bool preallocated_ = false;  // its blocks reserved: truncated to the text by finish()
  const StaticMesh& mesh_;
  StreamLayout layout_;
  FILE* out_ = nullptr;
  FILE* normals_ = nullptr;  // the normal lines, appended after the coordinates
  int threads_;
  std::vector<TextBuffer> bufs_;  // two per thread, reused
  std::vector<size_t> lengths_;
  // One thread for the sink's life that writes a round of chunks while the next is formatted
  // (a thread a round cost a thread start each: chicken started 76).
  std::unique_ptr<SerialWorker> writer_;

  Status write_vectors(FILE* f, const float* values, size_t count);
};

// One mesh file a frame. `pattern` is a frame pattern as read_animation reads them (one %d,
// %i or %u, e.g. "out/f%04d.ply": codec/mesh/formats/mesh_frames.h) that receives the global
// frame index; the format follows the extension (.off .obj .ply .drc .wrl). Faces, and normals
// or colours when they are not animated, come from the mesh.
class MeshFramesSink : public FrameSink {
 public:
  MeshFramesSink(std::string pattern, const StaticMesh& mesh);
  ~MeshFramesSink() override;
  Status begin(const StreamLayout& layout) override;
  Status segment(const DecodedSegment& seg) override;
  Status finish() override;
  void abort() override;

  // "" when `pattern` is a frame pattern, else why not.
  static std::string check_pattern(const std::string& pattern);
  std::string frame_path(size_t frame) const;

 private:
  std::string pattern_;
  const StaticMesh& mesh_;
  MeshFormat format_ = MeshFormat::kPly;
  char type_ = 'd';  // the pattern's conversion
  StaticMesh frame_;
  PendingFiles pending_;  // the frames written so far, renamed onto theirs by finish()
};

// A glTF file (.glb or .gltf, gltf_writer.h): a GLB of animated coordinates is written as the
// segments come (GlbWriter), the others collected and written by finish(). Uniform keys, a
// second a frame (as AnimationCollector::take_animation).
class GltfSink : public FrameSink {
 public:
  GltfSink(std::string path, const StaticMesh& mesh, int threads = 0);
  ~GltfSink() override;
  Status begin(const StreamLayout& layout) override;
  Status segment(const DecodedSegment& seg) override;
  Status take_segment(DecodedSegment&& seg) override;
  Status finish() override;
  void abort() override;

 private:
  std::string path_;
  const StaticMesh& mesh_;
  int threads_;
  std::unique_ptr<GlbWriter> glb_;  // when streamed
  AnimationCollector frames_;       // otherwise
};

// "frame F coords MD5 [normals MD5]" per frame; the MD5s are those of the reference dumps'
// frame[F].coords / frame[F].normals lines (values one a line, %.9g).
// Hashes on up to `threads` threads (0 = one per hardware thread), a frame each.
class FrameHashSink : public FrameSink {
 public:
  explicit FrameHashSink(FILE* out, int threads = 0);
  Status segment(const DecodedSegment& seg) override;

 private:
  FILE* out_;
  int threads_;
};

// Hands every call to each sink in turn.
class TeeSink : public FrameSink {
 public:
  void add(FrameSink* s) { sinks_.push_back(s); }
  Status begin(const StreamLayout& layout) override;
  Status segment(const DecodedSegment& seg) override;
  Status take_segment(DecodedSegment&& seg) override;  // the last sink may take it
  Status finish() override;
  void abort() override;

 private:
  std::vector<FrameSink*> sinks_;
};

// Discards the frames (for timing the decoder alone).
class NullSink : public FrameSink {
 public:
  Status segment(const DecodedSegment&) override { return Status(); }
};

}  // namespace famc::decoder
