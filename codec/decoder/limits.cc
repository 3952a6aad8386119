#include "codec/decoder/limits.h"

#include <algorithm>
#include <limits>

namespace famc::decoder {

namespace {

// Saturating, so that a hostile product cannot wrap to a small estimate.
size_t mul(size_t a, size_t b) {
  if (a != 0 && b > std::numeric_limits<size_t>::max() / a)
    return std::numeric_limits<size_t>::max();
  return a * b;
}
size_t add(size_t a, size_t b) {
  return b > std::numeric_limits<size_t>::max() - a ? std::numeric_limits<size_t>::max() : a + b;
}

Status over(const std::string& element, size_t at, const std::string& what, size_t cap,
            const char* option) {
  return Status(StatusCode::kUnsupported, element + " at byte " + std::to_string(at) + ": " + what +
                                              " above the limit of " + std::to_string(cap) + " (" +
                                              option + ")");
}

std::string mib(size_t bytes) {
  return std::to_string((bytes + (size_t{1} << 20) - 1) >> 20);
}

}  // namespace

Status check_stream_limits(size_t stream_bytes, const StaticMesh& mesh,
                           const DecodeLimits& limits) {
  if (stream_bytes > limits.max_payload_bytes)
    return over("stream", 0, std::to_string(stream_bytes) + " bytes are", limits.max_payload_bytes,
                "max_payload_bytes");
  const size_t counts[3] = {mesh.num_vertices(), mesh.num_normals(), mesh.num_colors()};
  const char* names[3] = {"vertices", "normals", "colours"};
  for (int i = 0; i < 3; ++i)
    if (counts[i] > limits.max_vertices)
      return Status(StatusCode::kUnsupported, "the static mesh has " + std::to_string(counts[i]) +
                                                  " " + names[i] + ", above the limit of " +
                                                  std::to_string(limits.max_vertices) +
                                                  " (max_vertices)");
  return Status();
}

size_t estimated_segment_memory(const syntax::AnimationSegment& seg, const StaticMesh& mesh) {
  const size_t F = seg.numberOfFrames > 0 ? seg.numberOfFrames - 1 : 0;
  // Values per frame of the animated attributes (coordinates are output either way).
  size_t per_frame = mul(mesh.num_vertices(), 3);
  if (seg.isNormalAnimated) per_frame = add(per_frame, mul(mesh.num_normals(), 3));
  if (seg.isColorAnimated) per_frame = add(per_frame, mul(mesh.num_colors(), 3));
  // Each value: the float output, its int32 coefficient and its (double) residual sample.
  size_t bytes = mul(mul(F, per_frame), 4 + 4 + 8);
  // The DCT basis of the global motion and affine transforms: F x F floats.
  if (seg.isCoordAnimated || seg.transformType == 1 || seg.transformType == 4)
    bytes = add(bytes, mul(mul(F, F), 4));
  if (seg.isCoordAnimated && seg.partition.numberOfClusters > 0) {
    // Per cluster and frame: 4 control points (coefficients and samples) and the affine map.
    const size_t K = static_cast<size_t>(seg.partition.numberOfClusters);
    bytes = add(bytes, mul(mul(K, F), 12 * (4 + 4) + 12 * 4));
  }
  return bytes;
}

Status check_segment_limits(const syntax::AnimationSegment& seg, const StaticMesh& mesh,
                            size_t frames_before, const DecodeLimits& limits,
                            const OffsetLookup& offset_of) {
  const size_t F = seg.numberOfFrames > 0 ? seg.numberOfFrames - 1 : 0;
  // Frame and cluster counts are ints in the decoder (and 4 K the affine unit's vectors).
  const size_t max_frames =
      std::min<size_t>(limits.max_frames, static_cast<size_t>(std::numeric_limits<int>::max()));
  const size_t max_clusters = std::min<size_t>(
      limits.max_clusters, static_cast<size_t>(std::numeric_limits<int>::max() / 4));
  if (add(frames_before, F) > max_frames)
    return over("numberOfFrames", offset_of("numberOfFrames"),
                std::to_string(F) + " output frames" +
                    (frames_before ? " (" + std::to_string(frames_before + F) +
                                         " with those of the earlier segments)"
                                   : std::string()) +
                    " are",
                max_frames, "max_frames");
  if (seg.isCoordAnimated && seg.partition.numberOfClusters > 0 &&
      static_cast<size_t>(seg.partition.numberOfClusters) > max_clusters)
    return over("partition.numberOfClusters", offset_of("partition.numberOfClusters"),
                std::to_string(seg.partition.numberOfClusters) + " clusters are", max_clusters,
                "max_clusters");
  const std::pair<const char*, size_t> layers[] = {
      {"globalMotion.NMaxLayers", seg.globalMotion.NMaxLayers},
      {"affineTransforms.NMaxLayers", seg.affineTransforms.NMaxLayers},
      {"coordResiduals.NMaxLayers", seg.coordResiduals.NMaxLayers},
      {"normalResiduals.NMaxLayers", seg.normalResiduals.NMaxLayers},
      {"colorResiduals.NMaxLayers", seg.colorResiduals.NMaxLayers},
      {"LD.numberOfDecomposedLayers", seg.transformType >= 2 ? seg.LD.numberOfDecomposedLayers : 0},
      {"LD.numberOfEncodedLayers", seg.transformType >= 2 ? seg.LD.numberOfEncodedLayers : 0},
  };
  for (const auto& [element, count] : layers)
    if (count > limits.max_layers)
      return over(element, offset_of(element), std::to_string(count) + " layers are",
                  limits.max_layers, "max_layers");
  const size_t bytes = estimated_segment_memory(seg, mesh);
  if (bytes > limits.max_memory_bytes)
    return Status(StatusCode::kUnsupported,
                  "numberOfFrames at byte " + std::to_string(offset_of("numberOfFrames")) + ": " +
                      std::to_string(F) + " frames of " + std::to_string(mesh.num_vertices()) +
                      " vertices need about " + mib(bytes) + " MiB to decode, above the limit of " +
                      mib(limits.max_memory_bytes) + " MiB (max_memory_bytes)");
  return Status();
}

}  // namespace famc::decoder
