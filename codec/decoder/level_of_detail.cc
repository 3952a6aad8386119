#include "codec/decoder/level_of_detail.h"

#include <string>

#include "codec/famc_stream.h"
#include "codec/ld/ld_segment_layers.h"

namespace famc::decoder {

StatusOr<std::optional<LevelOfDetail>> stream_level_of_detail(const uint8_t* data, size_t size,
                                                              const StaticMesh& mesh, int layers) {
  FAMC_ASSIGN_OR_RETURN(Stream parsed, read_stream(data, size));
  for (const AnimationSegment& seg : parsed.segments) {
    if (seg.transformType < 2 || !seg.LD.newLayeredDecompositionNeeded) continue;
    FAMC_ASSIGN_OR_RETURN(SharedDecomposition d, ld_segment_decomposition(seg.LD, mesh, nullptr));
    if (layers >= static_cast<int>(d->layers.size())) break;
    FAMC_ASSIGN_OR_RETURN(LevelOfDetail lod, level_of_detail(mesh, *d, layers));
    return std::optional<LevelOfDetail>(std::move(lod));
  }
  return std::optional<LevelOfDetail>();
}

StatusOr<LevelOfDetail> level_of_detail(const StaticMesh& mesh, const LayeredDecomposition& d,
                                        int layers) {
  if (layers < 1 || static_cast<size_t>(layers) > d.layers.size())
    return Status(StatusCode::kInvalidArgument, "--spatial-layers " + std::to_string(layers) +
                                                    ": the decomposition has " +
                                                    std::to_string(d.layers.size()) + " layers");
  LevelOfDetail lod;
  std::vector<int32_t> index(mesh.num_vertices(), -1);
  for (size_t v = 0; v < d.vertexLayer.size() && v < index.size(); ++v)
    if (d.vertexLayer[v] >= 0 && d.vertexLayer[v] < layers) {
      index[v] = static_cast<int32_t>(lod.vertices.size());
      lod.vertices.push_back(static_cast<int32_t>(v));
    }
  for (int32_t v : lod.vertices) {
    lod.mesh.coords.push_back(mesh.coords[static_cast<size_t>(v)]);
    if (mesh.num_normals() == mesh.num_vertices())
      lod.mesh.normals.push_back(mesh.normals[static_cast<size_t>(v)]);
    if (mesh.num_colors() == mesh.num_vertices())
      lod.mesh.colors.push_back(mesh.colors[static_cast<size_t>(v)]);
  }
  for (const Face& f : d.layers[static_cast<size_t>(layers - 1)].faces) {
    Face g;
    for (int k = 0; k < 3; ++k) {
      const int32_t v = f[static_cast<size_t>(k)];
      if (v < 0 || static_cast<size_t>(v) >= index.size() || index[static_cast<size_t>(v)] < 0)
        return Status(StatusCode::kInvalidArgument, "the level of detail's faces use vertex " +
                                                        std::to_string(v) +
                                                        ", which is not in its layers");
      g[static_cast<size_t>(k)] = index[static_cast<size_t>(v)];
    }
    lod.mesh.faces.push_back(g);
  }
  return lod;
}

// Normals and colours that are not one per vertex have no place in the level (its mesh has
// none of them): they are dropped.
Status LevelOfDetailSink::begin(const StreamLayout& layout) {
  StreamLayout l = layout;
  l.vertices = lod_.vertices.size();
  l.normals = layout.normals == layout.vertices ? l.vertices : 0;
  l.colors = layout.colors == layout.vertices ? l.vertices : 0;
  l.normals_animated = layout.normals_animated && l.normals > 0;
  l.colors_animated = layout.colors_animated && l.colors > 0;
  return next_.begin(l);
}

Status LevelOfDetailSink::segment(const DecodedSegment& seg) {
  DecodedSegment out = seg;
  const size_t n = lod_.vertices.size();
  auto pick = [&](const std::vector<float>& values, size_t count, std::vector<float>& dst) {
    dst.clear();
    if (values.empty() || count != seg.vertices) return false;
    for (int f = 0; f < seg.frames; ++f)
      for (int32_t v : lod_.vertices)
        for (int c = 0; c < 3; ++c)
          dst.push_back(values[(static_cast<size_t>(f) * count + static_cast<size_t>(v)) * 3 + c]);
    return true;
  };
  pick(seg.coords, seg.vertices, out.coords);
  out.vertices = n;
  // Also in a segment that does not animate them: the next sink fills them from the level.
  out.normals = seg.normals == seg.vertices ? n : 0;
  out.colors = seg.colors == seg.vertices ? n : 0;
  out.normals_animated = pick(seg.normal_values, seg.normals, out.normal_values);
  out.colors_animated = pick(seg.color_values, seg.colors, out.color_values);
  return next_.segment(out);
}

}  // namespace famc::decoder
