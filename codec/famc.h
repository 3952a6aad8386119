// The famc library's public API: decode, trace and encode FAMC (MPEG-4 AFX Frame-based
// Animated Mesh Compression) streams, and read and write animated meshes. Thin wrappers over
// the codec's own interfaces, which this header also brings in for finer control:
//   codec/mesh/animation_io.h   read_animation / write_animation (.wrl .pc2 .mdd .txt, mesh
//                               frame patterns, .gltf/.glb output)
//   codec/mesh/mesh_io.h        read_static_mesh / write_static_mesh (.wrl .off .obj .ply .drc)
//   codec/encoder/encoder.h     encoder::EncodeOptions, every encoder parameter
//   codec/decoder/decoder.h     decode_stream with a FrameSink, one segment at a time
//
// Errors are famc::Status / famc::StatusOr (codec/status.h); nothing throws.
//
//   #include "codec/famc.h"
//   auto a = famc::read_animation("dance.wrl");                   // StatusOr<Animation>
//   famc::EncodeSettings s;  s.transform = famc::Transform::kDct;  s.max_error = 0.001;
//   auto stream = famc::encode(*a, s);                            // StatusOr<vector<uint8_t>>
//   auto frames = famc::decode(*stream, a->mesh);                 // StatusOr<Animation>
//   auto trace  = famc::trace(*stream, &a->mesh);                 // StatusOr<std::string>
//
// Installed with `cmake --install`, found with find_package(famc) as the target famc::famc.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "codec/decoder/decoder.h"
#include "codec/encoder/encoder.h"
#include "codec/mesh/animation.h"
#include "codec/mesh/animation_io.h"
#include "codec/mesh/mesh_io.h"
#include "codec/mesh/static_mesh.h"
#include "codec/status.h"
#include "codec/trace/block_trace.h"

namespace famc {

// The library's version, "MAJOR.MINOR.PATCH".
const char* version();

// The five transform modes of FAMC (the stream's transformType).
enum class Transform { kLifting = 0, kDct = 1, kLd = 2, kLiftingLd = 3, kDctLd = 4, kAuto = -1 };

struct DecodeSettings {
  int snr_layers = -1;       // residual quality layers to decode; -1 = all
  int temporal_layers = -1;  // LD streams: temporal levels to output; -1 = all
  bool lenient = false;      // go on after a rule violation where decoding is still defined
  int threads = 0;           // 0 = one per hardware thread; the output does not depend on it
};

// Decodes a whole stream against its static mesh (frame 0: connectivity and the first frame's
// attributes). The result holds the mesh, every decoded frame (F x V x 3 coordinates, and the
// normals and colours when the stream animates them), uniform keys and a duration of F s.
StatusOr<Animation> decode(const std::vector<uint8_t>& stream, const StaticMesh& mesh,
                           const DecodeSettings& settings = DecodeSettings());

// The same from files; an empty `static_mesh_path` means NAME.static.wrl beside NAME.famc.
StatusOr<Animation> decode_file(const std::string& stream_path,
                                const std::string& static_mesh_path = "");

// The canonical syntax trace (offset, element, value per line, as the reference decoder's
// trace.tsv). `mesh` may be null at TraceLevel::kSyntax (LD frame buffers then stay opaque);
// the deeper levels need it.
StatusOr<std::string> trace(const std::vector<uint8_t>& stream, const StaticMesh* mesh,
                            TraceLevel level = TraceLevel::kSyntax);

struct EncodeSettings {
  Transform transform = Transform::kDct;
  // Rate control: the largest coordinate error allowed (absolute), or the rate in bits per
  // vertex per frame; both 0: the default quantisation.
  double max_error = 0;
  double target_bpvf = 0;
  int segment_size = 0;  // keys per segment; 0: 64, or up to 128 in one when that codes smaller
  int threads = 0;
};

// Encodes an animation to a stream; decode(stream, a.mesh) gives its frames back within the
// error asked for. For every encoder parameter use encoder::encode_animation.
StatusOr<std::vector<uint8_t>> encode(const Animation& a,
                                      const EncodeSettings& settings = EncodeSettings());

}  // namespace famc
