// Reading and writing animated meshes (famc::Animation), chosen by the form of the path:
//   .wrl        VRML 2.0: the first IndexedFaceSet is the static mesh; a CoordinateInterpolator
//               (F keys, F x V points), optionally a NormalInterpolator (F x N) and a
//               ColorInterpolator (F x C), all with the same keys; the first TimeSensor's
//               cycleInterval is the duration (default 1). Written in the reference's layout.
//   .pc2        point cache (3ds Max / Blender), little endian: "POINTCACHE2\0", version 1,
//               numPoints, startFrame, sampleRate, numSamples, then the samples.
//   .mdd        point cache, big endian: numFrames, numPoints, numFrames times, the frames.
//   .txt        the canonical decoded text (../shared/conformance/README.md): "frames F vertices
//               V", F x V lines "x y z", then optionally "normals F count N" (also read: "normals
//               F N") and F x N lines; this project adds "colors F count C" and F x C lines.
//   a folder    of mesh files (.off .obj .ply .drc .wrl, all of one kind), in byte order of name
//   a pattern   with one integer conversion ("frames/f%04d.off"): read from index 0 (or 1 when 0
//               is missing) up to the first missing index; written from index 0.
// Point caches, the text and mesh frames hold no connectivity: reading them needs the static
// mesh, given or found beside the input as STEM.static.{wrl,obj,off,ply,drc}. They hold no
// keys either: they read as uniform keys f/(F-1) and a duration of F seconds (one frame a
// second, the convention of the reference conversions: dance.wrl, 11 frames, cycleInterval 11;
// the chicken streams, 400 frames, 400 s), except that
//   .pc2  duration = F * sampleRate (the frame step; F when sampleRate is not > 0), and is
//         written with startFrame 0, sampleRate = duration / F;
//   .mdd  keys = (t_f - t_0) / (t_last - t_0) and duration = (t_last - t_0) * F / (F - 1) when
//         the times increase (evenly spaced times give the keys f/(F-1) exactly), else uniform
//         keys and duration F; written with t_f = f * duration / F for uniform keys (Blender's
//         f / fps), else t_f = key_f * duration * (F - 1) / F.
// A mesh frame file is the static mesh when none is given; every file is also a key. Normals
// and colours of mesh frames are animated when the frames carry them and some frame's differ
// from the static mesh's; they are ignored when the static mesh has none.
// Point caches hold coordinates only: writing animated normals or colours to them is an error
// (clear Animation::normals / colors to drop them). Text is written with %.9g, so every float
// reads back exactly. Read errors name the file and the line (text) or byte offset (binary).
// Each format has its reader and writer in codec/mesh/formats/; this is the dispatch above
// them. validate_animation and uniform_keys are declared with Animation (animation.h).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "codec/mesh/animation.h"
#include "codec/status.h"

namespace famc {

enum class AnimationFormat { kVrml, kPointCache2, kMdd, kCanonicalText, kMeshFolder, kMeshPattern };

const char* animation_format_name(AnimationFormat format);

// From the form of `path`: an existing directory is kMeshFolder; a path holding a '%'
// conversion is kMeshPattern (kInvalidArgument unless it has exactly one %d, %i or %u and a
// mesh extension); else the extension (case-insensitive). kUnsupported for anything else.
StatusOr<AnimationFormat> animation_format_from_path(const std::string& path);

// `static_mesh` (a mesh file) gives the connectivity and the frame-0 attributes; it replaces
// the IndexedFaceSet of a .wrl and the first frame of mesh frames.
StatusOr<Animation> read_animation(const std::string& input, const std::string& static_mesh = "");
// The same, except that a format without connectivity (point cache, text) with no `static_mesh`
// given and none beside it takes `*fallback` (named `fallback_name` in errors) as its static
// mesh, e.g. the original's when `input` is a decoded copy of it. A null `fallback` is none.
StatusOr<Animation> read_animation(const std::string& input, const std::string& static_mesh,
                                   const StaticMesh* fallback, const std::string& fallback_name);

// Writes all of it or nothing (temporary files, renamed at the end). The static mesh of a point
// cache or text is not written: write it with write_static_mesh. Also writes (never reads)
// NAME.gltf and NAME.glb: glTF 2.0 morph targets with a weights animation (gltf_writer.h).
Status write_animation(const std::string& path, const Animation& a);

// The single-file formats (.wrl .pc2 .mdd .txt) in memory; `name` prefixes error messages.
// `static_mesh` may be null for .wrl only.
StatusOr<Animation> parse_animation(AnimationFormat format, const uint8_t* data, size_t size,
                                    const std::string& name, const StaticMesh* static_mesh);
StatusOr<std::vector<uint8_t>> encode_animation(AnimationFormat format, const Animation& a);

}  // namespace famc
