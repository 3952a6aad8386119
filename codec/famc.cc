#include "codec/famc.h"

#include "codec/io/file_io.h"
#include "codec/trace/famc_trace.h"

namespace famc {

const char* version() {
  return FAMC_VERSION_STRING;
}

StatusOr<Animation> decode(const std::vector<uint8_t>& stream, const StaticMesh& mesh,
                           const DecodeSettings& settings) {
  decoder::DecodeOptions o;
  o.snr_layers = settings.snr_layers;
  o.temporal_layers = settings.temporal_layers;
  o.lenient = settings.lenient;
  o.threads = settings.threads;
  decoder::AnimationCollector frames;
  frames.mesh = &mesh;  // fills the normals of segments that do not animate them
  FAMC_TRY(decoder::decode_stream(stream.data(), stream.size(), mesh, o, frames).status());
  return frames.take_animation(mesh);
}

StatusOr<Animation> decode_file(const std::string& stream_path,
                                const std::string& static_mesh_path) {
  std::string mesh_path = static_mesh_path;
  if (mesh_path.empty()) {
    mesh_path = stream_path;
    if (mesh_path.size() > 5 && mesh_path.compare(mesh_path.size() - 5, 5, ".famc") == 0)
      mesh_path.resize(mesh_path.size() - 5);
    mesh_path += ".static.wrl";
  }
  FAMC_ASSIGN_OR_RETURN(const StaticMesh mesh, read_static_mesh(mesh_path));
  FAMC_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, read_file(stream_path));
  auto a = decode(bytes, mesh);
  if (!a.ok()) return Status(a.status().code(), stream_path + ": " + a.status().message());
  return a;
}

StatusOr<std::string> trace(const std::vector<uint8_t>& stream, const StaticMesh* mesh,
                            TraceLevel level) {
  TraceResult t = trace_stream(stream.data(), stream.size(), mesh, level);
  if (!t.status.ok()) return t.status;
  return std::move(t.text);
}

StatusOr<std::vector<uint8_t>> encode(const Animation& a, const EncodeSettings& settings) {
  encoder::EncodeOptions o;
  o.transform = static_cast<int>(settings.transform);
  o.max_error = settings.max_error;
  o.target_bpvf = settings.target_bpvf;
  o.segment_size = settings.segment_size;
  o.threads = settings.threads;
  FAMC_ASSIGN_OR_RETURN(encoder::EncodeResult r, encoder::encode_animation(a, o));
  return std::move(r.stream);
}

}  // namespace famc
