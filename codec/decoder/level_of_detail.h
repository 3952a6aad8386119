// Spatial scalability: the level of detail made of the first N spatial layers of an LD
// segment's decomposition, as a mesh of its own (its vertices in increasing index, the
// connectivity of that level), and a sink that passes on only those vertices.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "codec/decoder/decoder.h"
#include "codec/ld/layered_decomposition.h"
#include "codec/mesh/static_mesh.h"
#include "codec/status.h"

namespace famc::decoder {

struct LevelOfDetail {
  StaticMesh mesh;                // the level's vertices (frame 0), normals, colours and faces
  std::vector<int32_t> vertices;  // LOD vertex i = static mesh vertex vertices[i]
};

// `layers` in 1..L (L = the decomposition's layers).
StatusOr<LevelOfDetail> level_of_detail(const StaticMesh& mesh, const LayeredDecomposition& d,
                                        int layers);

// What `famc decode --spatial-layers N` outputs: the level of the first N layers of the
// stream's first LD segment that defines a decomposition, or nullopt (the whole mesh) when N
// covers all its layers or the stream has no LD segment.
StatusOr<std::optional<LevelOfDetail>> stream_level_of_detail(const uint8_t* data, size_t size,
                                                              const StaticMesh& mesh, int layers);

// Forwards every segment to `next` with only the level's vertices (and per-vertex normals and
// colours).
class LevelOfDetailSink : public FrameSink {
 public:
  LevelOfDetailSink(const LevelOfDetail& lod, FrameSink& next) : lod_(lod), next_(next) {}
  Status begin(const StreamLayout& layout) override;
  Status segment(const DecodedSegment& seg) override;
  Status finish() override { return next_.finish(); }
  void abort() override { next_.abort(); }

 private:
  const LevelOfDetail& lod_;
  FrameSink& next_;
};

}  // namespace famc::decoder
