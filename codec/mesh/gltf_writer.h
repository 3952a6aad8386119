// glTF 2.0 output of an animation as morph targets, so that it plays in any glTF viewer.
//
// One node, one mesh, one triangle primitive: the static mesh is the base (POSITION, NORMAL
// when the mesh has one normal per vertex, COLOR_0 when it has one colour per vertex, and the
// faces as UNSIGNED_INT indices; a mesh without faces is written as POINTS). Each of the F
// keys is one morph target holding POSITION deltas (key f - base) and, when the normals are
// animated, NORMAL deltas, and when the colours are, COLOR_0 deltas (float VEC3, as the base
// COLOR_0). glTF 2.0 (2.0.1, 3.7.2.2 Morph Targets) allows COLOR_n in targets, with float
// VEC3/VEC4 accessors, but makes their support optional for viewers ("client implementations
// MAY optionally support morphed TEXCOORD_n and/or COLOR_n"): one that ignores them shows the
// static mesh's colours. One animation drives the node's `weights`: keyframe f at time
// key_f * duration seconds with weight 1 on target f and 0 on the others, so that the mesh
// shows key f exactly at its time and, with LINEAR interpolation, blends two neighbouring
// keys in between (as a VRML CoordinateInterpolator does). Repeated keys are pushed to the
// next float time, since glTF needs strictly increasing times.
//
// The deltas are chosen so that base + delta == key in float (the sum a viewer makes at
// weight 1) whenever such a float exists: it does unless a key's coordinate is much smaller
// in magnitude than the base's (the nearest delta is written then). Normals are written unit
// length (glTF requires it; a zero normal becomes +z); colours, base and keys, are clamped to
// [0, 1] (COLOR_0 floats must lie there).
//
// .gltf embeds the buffer as a base64 data: URI; .glb is the binary container.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "codec/mesh/animation.h"
#include "codec/status.h"

namespace famc {

enum class GltfInterpolation { kLinear, kStep };

struct GltfOptions {
  bool binary = false;  // .glb rather than .gltf
  GltfInterpolation interpolation = GltfInterpolation::kLinear;
  std::string name = "famc";  // of the node, mesh and animation
  int threads = 0;            // for the morph targets (0: one a hardware thread); same bytes
};

// True for a path ending in .gltf or .glb (case-insensitive).
bool is_gltf_path(const std::string& path);

// The file's bytes. kInvalidArgument for an animation validate_animation rejects, or one too
// large for glTF's 32-bit sizes.
StatusOr<std::vector<uint8_t>> encode_gltf(const Animation& a, const GltfOptions& options);

// Chooses .gltf or .glb from the extension; writes all of the file or nothing.
Status write_gltf(const std::string& path, const Animation& a,
                  GltfInterpolation interpolation = GltfInterpolation::kLinear);
// The same bytes; a GLB of animated coordinates alone makes its morph targets in the
// animation's frames (which it leaves as the targets' deltas): no second buffer of their size.
Status write_gltf(const std::string& path, Animation&& a,
                  GltfInterpolation interpolation = GltfInterpolation::kLinear);

// A GLB of animated coordinates written as its frames come, with the bytes write_gltf gives
// the whole animation: its layout is fixed before the first frame (a GLB's JSON chunk always
// has the room its bounds could take at most, padded with spaces), each frame's morph target
// goes where it belongs as it comes, and the JSON once every frame's bounds are known. The
// file is made beside `path` and renamed onto it by finish(): all of it or nothing.
class GlbWriter {
 public:
  // `keys` and `duration` as an Animation's (validate_animation's rules).
  static StatusOr<std::unique_ptr<GlbWriter>> open(
      const std::string& path, const StaticMesh& mesh, size_t frames, std::vector<float> keys,
      double duration, GltfInterpolation interpolation = GltfInterpolation::kLinear,
      int threads = 0);
  ~GlbWriter();
  GlbWriter(const GlbWriter&) = delete;
  GlbWriter& operator=(const GlbWriter&) = delete;

  // Frames [first, first + count), frame-major (count x vertices x 3 floats), each once.
  Status write_frames(size_t first, size_t count, const float* coords);
  // The same, the morph targets made in `coords` (which they overwrite): no buffer of their
  // size faulted in.
  Status write_frames_in_place(size_t first, size_t count, float* coords);
  // Once every frame is written: the JSON, then the rename.
  Status finish();

 private:
  struct State;
  explicit GlbWriter(std::unique_ptr<State> state);
  Status write(size_t first, size_t count, const float* coords, float* in_place);
  std::unique_ptr<State> state_;
};

}  // namespace famc
