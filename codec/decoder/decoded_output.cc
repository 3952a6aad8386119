#include "codec/decoder/decoded_output.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

#include "codec/decoder/md5.h"
#include "codec/decoder/parallel.h"
#include "codec/io/file_io.h"
#include "codec/io/float_text.h"
#include "codec/mesh/formats/mesh_frames.h"

namespace famc::decoder {

namespace {

Status write_all(FILE* f, const std::string& text, const std::string& path) {
  if (!text.empty() && std::fwrite(text.data(), 1, text.size(), f) != text.size())
    return io_error(path, "cannot write");
  return Status();
}

}  // namespace

// ---- canonical text ----

CanonicalTextSink::CanonicalTextSink(std::string path, const StaticMesh& mesh, int threads)
    : path_(std::move(path)), mesh_(mesh), threads_(thread_count(threads)) {}

Status CanonicalTextSink::write_vectors(FILE* f, const float* values, size_t count) {
  // Rounds of one chunk per thread, formatted in parallel into reused buffers; while a round
  // is written out (in order), the next one is formatted. Formatting is most of the cost.
  constexpr size_t kChunk = 8192;  // vectors, about 300 KB of text
  const size_t per_round = static_cast<size_t>(threads_);
  bufs_.resize(2 * per_round);
  lengths_.resize(bufs_.size());
  for (auto& b : bufs_) b.resize(vectors_text_capacity(kChunk));  // once: no refilling
  if (!writer_) writer_ = std::make_unique<SerialWorker>();
  int set = 0;
  for (size_t start = 0; start < count; start += kChunk * per_round, set ^= 1) {
    const size_t chunks = std::min(per_round, (count - start + kChunk - 1) / kChunk);
    const size_t base = static_cast<size_t>(set) * per_round;
    parallel_for(chunks, threads_, 1, [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) {
        const size_t first = start + i * kChunk;
        lengths_[base + i] = format_vectors_text(
            values + 3 * first, std::min(kChunk, count - first), bufs_[base + i].data());
      }
    });
    if (!writer_->wait()) return io_error(path_, "cannot write");
    writer_->submit([this, f, base, chunks] {
      for (size_t i = base; i < base + chunks; ++i)
        if (lengths_[i] && std::fwrite(bufs_[i].data(), 1, lengths_[i], f) != lengths_[i])
          return false;
      return true;
    });
  }
  if (!writer_->wait()) return io_error(path_, "cannot write");
  return Status();
}

CanonicalTextSink::~CanonicalTextSink() {
  abort();
}

Status CanonicalTextSink::begin(const StreamLayout& layout) {
  layout_ = layout;
  if (is_special_file(path_)) {
    out_ = std::fopen(path_.c_str(), "wb");
    if (!out_) return io_error(path_, "cannot open");
  } else {
    FAMC_ASSIGN_OR_RETURN(tmp_, TemporaryFile::create_beside(path_));
    // About 12 bytes a value (%.9g and a separator): its blocks reserved up front.
    const uint64_t values =
        3 * (uint64_t{layout.frames} * layout.vertices +
             (layout.normals_animated ? uint64_t{layout.frames} * layout.normals : 0));
    preallocated_ = preallocate(tmp_.fd(), 64 + 12 * values);
    const int fd = tmp_.release_fd();
    out_ = ::fdopen(fd, "wb");
    if (!out_) {
      ::close(fd);
      return io_error(path_, "cannot write");
    }
  }
  if (layout.normals_animated) {
    normals_ = std::tmpfile();
    if (!normals_) return io_error(path_, "cannot create a temporary file for the normals");
  }
  return write_all(out_,
                   "frames " + std::to_string(layout.frames) + " vertices " +
                       std::to_string(layout.vertices) + "\n",
                   path_);
}

Status CanonicalTextSink::segment(const DecodedSegment& seg) {
  FAMC_TRY(write_vectors(out_, seg.coords.data(), seg.coords.size() / 3));
  if (!normals_) return Status();
  if (!seg.normal_values.empty())
    return write_vectors(normals_, seg.normal_values.data(), seg.normal_values.size() / 3);
  for (int f = 0; f < seg.frames; ++f)
    FAMC_TRY(write_vectors(normals_, mesh_.normals.data()->data(), mesh_.normals.size()));
  return Status();
}

Status CanonicalTextSink::finish() {
  if (normals_) {
    FAMC_TRY(write_all(out_,
                       "normals " + std::to_string(layout_.frames) + " count " +
                           std::to_string(layout_.normals) + "\n",
                       path_));
    std::rewind(normals_);
    char chunk[1 << 16];
    size_t n;
    while ((n = std::fread(chunk, 1, sizeof chunk, normals_)) > 0)
      if (std::fwrite(chunk, 1, n, out_) != n) return io_error(path_, "cannot write");
    std::fclose(normals_);
    normals_ = nullptr;
  }
  FILE* f = out_;
  out_ = nullptr;
  // The reservation cut to what was written (more or less than the estimate).
  if (preallocated_ && (std::fflush(f) != 0 || ::ftruncate(fileno(f), ::ftello(f)) != 0)) {
    std::fclose(f);
    return io_error(path_, "cannot write");
  }
  if (std::fclose(f) != 0) return io_error(path_, "cannot write");
  if (!tmp_.exists()) return Status();  // written in place
  return tmp_.commit(path_);
}

void CanonicalTextSink::abort() {
  if (out_) std::fclose(out_);
  if (normals_) std::fclose(normals_);
  out_ = normals_ = nullptr;
  tmp_.remove();
}

// ---- one mesh a frame ----

MeshFramesSink::MeshFramesSink(std::string pattern, const StaticMesh& mesh)
    : pattern_(std::move(pattern)), mesh_(mesh) {}

MeshFramesSink::~MeshFramesSink() {
  abort();
}

std::string MeshFramesSink::check_pattern(const std::string& pattern) {
  const auto type = formats::pattern_conversion(pattern);
  return type.ok() ? "" : type.status().message();
}

std::string MeshFramesSink::frame_path(size_t frame) const {
  return formats::pattern_path(pattern_, type_, frame);
}

Status MeshFramesSink::begin(const StreamLayout&) {
  FAMC_ASSIGN_OR_RETURN(type_, formats::pattern_conversion(pattern_));
  FAMC_ASSIGN_OR_RETURN(format_, mesh_format_from_path(pattern_));
  frame_.faces = mesh_.faces;
  frame_.normals = mesh_.normals;
  frame_.colors = mesh_.colors;
  return Status();
}

Status MeshFramesSink::segment(const DecodedSegment& seg) {
  for (int f = 0; f < seg.frames; ++f) {
    frame_.coords.assign(reinterpret_cast<const Vec3f*>(seg.frame_coords(f)),
                         reinterpret_cast<const Vec3f*>(seg.frame_coords(f)) + seg.vertices);
    if (!seg.normal_values.empty())
      frame_.normals.assign(reinterpret_cast<const Vec3f*>(seg.frame_normals(f)),
                            reinterpret_cast<const Vec3f*>(seg.frame_normals(f)) + seg.normals);
    else
      frame_.normals = mesh_.normals;
    if (!seg.color_values.empty())
      frame_.colors.assign(reinterpret_cast<const Vec3f*>(seg.frame_colors(f)),
                           reinterpret_cast<const Vec3f*>(seg.frame_colors(f)) + seg.colors);
    else
      frame_.colors = mesh_.colors;
    FAMC_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, encode_static_mesh(format_, frame_));
    const std::string path = frame_path(seg.first_frame + static_cast<size_t>(f));
    FAMC_TRY(pending_.add(path, bytes));
  }
  return Status();
}

Status MeshFramesSink::finish() {
  return pending_.commit();
}

void MeshFramesSink::abort() {
  pending_.discard();
}

// ---- hashes ----

GltfSink::GltfSink(std::string path, const StaticMesh& mesh, int threads)
    : path_(std::move(path)), mesh_(mesh), threads_(threads) {
  frames_.mesh = &mesh;
}

GltfSink::~GltfSink() = default;

Status GltfSink::begin(const StreamLayout& layout) {
  if (layout.vertices != mesh_.num_vertices())
    return Status(StatusCode::kInvalidArgument,
                  path_ + ": the stream has " + std::to_string(layout.vertices) +
                      " vertices, the mesh " + std::to_string(mesh_.num_vertices()));
  // Animated normals and colours go to the morph targets too, from the whole animation; a
  // pipe or device takes the file in order (written through by write_gltf), not in place.
  if (lower_extension(path_) != "glb" || layout.normals_animated || layout.colors_animated ||
      is_special_file(path_))
    return frames_.begin(layout);
  FAMC_ASSIGN_OR_RETURN(
      glb_,
      GlbWriter::open(path_, mesh_, layout.frames, uniform_keys(layout.frames),
                      static_cast<double>(layout.frames), GltfInterpolation::kLinear, threads_));
  return Status();
}

Status GltfSink::segment(const DecodedSegment& seg) {
  if (!glb_) return frames_.segment(seg);
  return glb_->write_frames(seg.first_frame, static_cast<size_t>(seg.frames), seg.coords.data());
}

Status GltfSink::take_segment(DecodedSegment&& seg) {
  if (!glb_) return frames_.take_segment(std::move(seg));
  // The segment is ours: its morph targets are made in its frames.
  return glb_->write_frames_in_place(seg.first_frame, static_cast<size_t>(seg.frames),
                                     seg.coords.data());
}

Status GltfSink::finish() {
  if (glb_) {
    const Status st = glb_->finish();
    glb_.reset();
    return st;
  }
  return write_gltf(path_, frames_.take_animation(mesh_));
}

void GltfSink::abort() {
  glb_.reset();  // its temporary file goes with it
  frames_ = AnimationCollector();
  frames_.mesh = &mesh_;
}

FrameHashSink::FrameHashSink(FILE* out, int threads) : out_(out), threads_(thread_count(threads)) {}

Status FrameHashSink::segment(const DecodedSegment& seg) {
  const size_t frames = static_cast<size_t>(seg.frames);
  std::vector<std::string> lines(frames);
  // The digests of frames [begin, end) of an attribute (`values(f)` its `count` vectors at
  // frame f), side by side, each frame's text made a piece at a time: it stays in the cache,
  // and no frame's text is whole in memory.
  auto hashes = [](size_t begin, size_t end, size_t count, auto values) {
    constexpr size_t kPiece = 1024;  // values a piece
    std::vector<size_t> done(end - begin, 0);
    return md5_hex_pieces(end - begin, values_lines_capacity(kPiece),
                          [&](size_t k, char* out) -> size_t {
                            const size_t n = std::min(kPiece, 3 * count - done[k]);
                            const float* v = values(begin + k) + done[k];
                            done[k] += n;
                            return n ? format_values_lines(v, n, out) : 0;
                          });
  };
  // Split in whole groups of sixteen frames, as many as hash side by side (with AVX-512).
  parallel_for((frames + 15) / 16, threads_, 1, [&](size_t first_group, size_t end_group) {
    const size_t begin = 16 * first_group, end = std::min(frames, 16 * end_group);
    const std::vector<std::string> coords = hashes(
        begin, end, seg.vertices, [&](size_t f) { return seg.frame_coords(static_cast<int>(f)); });
    std::vector<std::string> normals;
    if (!seg.normal_values.empty())
      normals = hashes(begin, end, seg.normals,
                       [&](size_t f) { return seg.frame_normals(static_cast<int>(f)); });
    for (size_t f = begin; f < end; ++f) {
      std::string& l = lines[f];
      l = "frame " + std::to_string(seg.first_frame + f) + " coords " + coords[f - begin];
      if (!normals.empty()) l += " normals " + normals[f - begin];
      l += '\n';
    }
  });
  for (const std::string& line : lines)
    if (std::fwrite(line.data(), 1, line.size(), out_) != line.size())
      return Status(StatusCode::kIoError, "cannot write the frame hashes");
  return Status();
}

// ---- tee ----

Status TeeSink::begin(const StreamLayout& layout) {
  for (FrameSink* s : sinks_) FAMC_TRY(s->begin(layout));
  return Status();
}
Status TeeSink::segment(const DecodedSegment& seg) {
  for (FrameSink* s : sinks_) FAMC_TRY(s->segment(seg));
  return Status();
}
Status TeeSink::take_segment(DecodedSegment&& seg) {
  for (size_t i = 0; i + 1 < sinks_.size(); ++i) FAMC_TRY(sinks_[i]->segment(seg));
  return sinks_.empty() ? Status() : sinks_.back()->take_segment(std::move(seg));
}
Status TeeSink::finish() {
  for (FrameSink* s : sinks_) FAMC_TRY(s->finish());
  return Status();
}
void TeeSink::abort() {
  for (FrameSink* s : sinks_) s->abort();
}

}  // namespace famc::decoder
