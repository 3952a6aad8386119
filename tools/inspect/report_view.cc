// The page's "view" section: the decoded animation for the 3D viewer, once per layer choice the
// stream offers (quality layers of the residual units, spatial layers of the LD
// decomposition, temporal levels of the hierarchical B frames), and its error against the
// original. Frames are stored as 16-bit coordinates on each decode's bounding box (a step of
// 1/65535 of it, far below a pixel), normals as 8-bit and colours as 8-bit values, the error
// as 8-bit fractions of its largest value (the exact figures come along as numbers).

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "codec/decoder/decoder.h"
#include "codec/decoder/level_of_detail.h"
#include "codec/inspect/segment_costs.h"
#include "codec/ld/ld_segment_layers.h"
#include "codec/metrics/metrics.h"
#include "tools/inspect/report_parts.h"

namespace famc::inspect::detail {

namespace {

struct Choice {
  int quality = -1, spatial = -1, temporal = -1;  // -1: all layers
};

// One decode of the stream with a layer choice.
struct Decoded {
  Choice choice;
  std::optional<decoder::LevelOfDetail> lod;  // the spatial layers' mesh, when fewer than all
  size_t vertices = 0, frames = 0;
  std::vector<float> coords, normals, colors;  // frame-major, as AnimationCollector
  std::vector<size_t> frame_index;             // per frame, its frame in the decode of every layer
  bool static_mesh = false;  // nothing decoded: the static mesh stands in, as frame 0
  Status status;
};

// When no frame decodes, the viewer still shows the mesh.
void show_static_mesh(Decoded& d, const StaticMesh& mesh) {
  d.static_mesh = true;
  d.vertices = mesh.num_vertices();
  d.frames = 1;
  d.coords.clear();
  for (const Vec3f& p : mesh.coords) d.coords.insert(d.coords.end(), p.begin(), p.end());
  d.normals.clear();
  d.colors.clear();
  d.frame_index = {0};
}

const StaticMesh& mesh_of(const Decoded& d, const StaticMesh& full) {
  return d.lod ? d.lod->mesh : full;
}

Decoded decode(const ReportInput& in, size_t size, Choice c) {
  Decoded d;
  d.choice = c;
  const uint8_t* data = in.stream->data();
  if (c.spatial > 0) {
    auto lod = decoder::stream_level_of_detail(data, size, *in.mesh, c.spatial);
    if (!lod.ok()) {
      d.status = lod.status();
      return d;
    }
    d.lod = std::move(*lod);
  }
  const StaticMesh& mesh = mesh_of(d, *in.mesh);
  decoder::DecodeOptions opt;
  opt.snr_layers = c.quality;
  opt.spatial_layers = c.spatial;
  opt.temporal_layers = c.temporal;
  opt.limits = in.limits;
  opt.threads = in.threads;
  decoder::AnimationCollector collector;
  collector.mesh = &mesh;
  std::optional<decoder::LevelOfDetailSink> lod_sink;
  decoder::FrameSink* sink = &collector;
  if (d.lod) sink = &lod_sink.emplace(*d.lod, collector);
  // A decode that fails keeps the segments decoded before the failure.
  d.status = decoder::decode_stream(data, size, *in.mesh, opt, *sink).status();
  d.vertices = mesh.num_vertices();
  d.frames = d.vertices ? collector.coords.size() / (3 * d.vertices) : 0;
  d.coords = std::move(collector.coords);
  d.coords.resize(d.frames * d.vertices * 3);
  if (collector.normals.size() == d.coords.size()) d.normals = std::move(collector.normals);
  if (collector.colors.size() == d.coords.size()) d.colors = std::move(collector.colors);
  for (size_t f = 0; f < d.frames; ++f) d.frame_index.push_back(f);
  return d;
}

// The layer counts the stream offers a choice of (0: no choice).
struct Layers {
  int quality = 0;   // the most residual quality layers coded in a lifting or DCT segment
  int spatial = 0;   // layers of the first LD decomposition
  int temporal = 0;  // temporal levels, when every LD segment's frames are frames (type 2)
};

Layers layer_counts(const std::vector<AnimationSegment>& segments, const StaticMesh& mesh) {
  Layers n;
  bool ld_frames_are_frames = true, first_ld = true;
  int levels = 0;
  for (const AnimationSegment& s : segments) {
    if (s.transformType <= 1) {
      for (const syntax::ScalableResiduals* u :
           {&s.coordResiduals, &s.normalResiduals, &s.colorResiduals})
        if (u->nbits > 0) n.quality = std::max(n.quality, int{u->NLayers});
      continue;
    }
    if (s.transformType != 2) ld_frames_are_frames = false;
    if (first_ld && s.LD.newLayeredDecompositionNeeded) {
      first_ld = false;
      auto d = ld_segment_decomposition(s.LD, mesh, nullptr);
      if (d.ok()) n.spatial = static_cast<int>((*d)->layers.size());
    }
    auto costs = ld_frame_costs(s.LD);
    if (costs.ok())
      for (const LDFrameCost& f : *costs) levels = std::max(levels, f.temporal_level + 1);
  }
  if (n.spatial < 2) n.spatial = 0;
  n.temporal = ld_frames_are_frames && levels >= 2 ? levels : 0;
  return n;
}

// The frames of the full decode that a decode of the first `t` temporal levels outputs, as
// the decoder keeps them: every frame of a lifting or DCT segment, and in an LD segment the
// frames whose level is below t, in display order.
std::vector<size_t> temporal_frames(const std::vector<AnimationSegment>& segments, int t) {
  std::vector<size_t> out;
  size_t first = 0;
  for (const AnimationSegment& s : segments) {
    const size_t frames = s.numberOfFrames - 1;
    std::vector<char> keep(frames, 1);
    if (s.transformType == 2) {
      auto costs = ld_frame_costs(s.LD);
      if (costs.ok()) {
        std::fill(keep.begin(), keep.end(), 0);
        for (const LDFrameCost& f : *costs)
          if (f.temporal_level < t && static_cast<size_t>(f.display) < frames)
            keep[static_cast<size_t>(f.display)] = 1;
      }
    }
    for (size_t f = 0; f < frames; ++f)
      if (keep[f]) out.push_back(first + f);
    first += frames;
  }
  return out;
}

// Whether `d` holds exactly the values of `root` (a decode of all spatial and temporal layers)
// at its frames and vertices: then the page stores it as a choice of root's frames and
// vertices. The LD decoding of a layer reads only the layers below it and a frame only the
// frames it refers to, so that this holds unless a P frame refers to a B frame.
bool derives_from(const Decoded& d, const Decoded& root) {
  if (d.normals.empty() != root.normals.empty() || d.colors.empty() != root.colors.empty())
    return false;
  for (size_t f = 0; f < d.frames; ++f) {
    const size_t g = d.frame_index[f];
    if (g >= root.frames) return false;
    for (size_t v = 0; v < d.vertices; ++v) {
      const size_t w = d.lod ? static_cast<size_t>(d.lod->vertices[v]) : v;
      const size_t a = (f * d.vertices + v) * 3, b = (g * root.vertices + w) * 3;
      const std::pair<const std::vector<float>*, const std::vector<float>*> values[] = {
          {&d.coords, &root.coords}, {&d.normals, &root.normals}, {&d.colors, &root.colors}};
      for (const auto& [x, y] : values)
        if (!x->empty() && !std::equal(x->begin() + static_cast<ptrdiff_t>(a),
                                       x->begin() + static_cast<ptrdiff_t>(a + 3),
                                       y->begin() + static_cast<ptrdiff_t>(b)))
          return false;
    }
  }
  return true;
}

// At most `cap` of `count` frames, evenly spaced, the first and last included (0: all).
std::vector<size_t> shown_frames(size_t count, size_t cap) {
  std::vector<size_t> out;
  if (cap == 0 || count <= cap) {
    for (size_t f = 0; f < count; ++f) out.push_back(f);
    return out;
  }
  for (size_t i = 0; i < cap; ++i)
    out.push_back(cap == 1 ? 0 : (i * (count - 1) + (cap - 1) / 2) / (cap - 1));
  return out;
}

template <class T>
void append_le(std::vector<uint8_t>& out, T v) {
  for (size_t b = 0; b < sizeof(T); ++b) out.push_back(static_cast<uint8_t>(v >> (8 * b)));
}

// Coordinates as 16-bit steps of the bounding box of the frames shown: x = lo + q * step,
// stored as each frame's difference from the one before (modulo 2^16), high bytes, then low
// bytes: that deflates to less than half.
void write_coords(JsonWriter& j, Blobs& blobs, const Decoded& d, const std::vector<size_t>& shown) {
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  for (size_t f : shown)
    for (size_t v = 0; v < d.vertices; ++v)
      for (size_t c = 0; c < 3; ++c) {
        const double x = d.coords[(f * d.vertices + v) * 3 + c];
        lo[c] = std::min(lo[c], x);
        hi[c] = std::max(hi[c], x);
      }
  double step[3];
  for (size_t c = 0; c < 3; ++c) {
    if (!(lo[c] <= hi[c])) lo[c] = hi[c] = 0;
    step[c] = (hi[c] - lo[c]) / 65535.0;
  }
  const size_t n = d.vertices * 3, count = shown.size() * n;
  std::vector<uint8_t> planes(2 * count);
  std::vector<uint16_t> previous(n, 0);
  for (size_t k = 0; k < shown.size(); ++k)
    for (size_t i = 0; i < n; ++i) {
      const size_t c = i % 3;
      const double x = d.coords[shown[k] * n + i];
      const double s = step[c] > 0 ? std::round((x - lo[c]) / step[c]) : 0;
      const auto q = static_cast<uint16_t>(std::clamp(s, 0.0, 65535.0));
      const auto delta = static_cast<uint16_t>(q - previous[i]);
      previous[i] = q;
      planes[k * n + i] = static_cast<uint8_t>(delta >> 8);
      planes[count + k * n + i] = static_cast<uint8_t>(delta);
    }
  j.field("coords", blobs.add(planes));
  j.key("lo").begin_array().value(lo[0]).value(lo[1]).value(lo[2]).end_array();
  j.key("step").begin_array().value(step[0]).value(step[1]).value(step[2]).end_array();
}

// Per-vertex attributes of the frames shown, 8 bits per component: normals as round(127 n),
// colours as round(255 c).
int attribute_blob(Blobs& blobs, const std::vector<float>& values, const Decoded& d,
                   const std::vector<size_t>& shown, bool is_normal) {
  if (values.empty()) return -1;
  std::vector<uint8_t> q;
  q.reserve(shown.size() * d.vertices * 3);
  for (size_t f : shown)
    for (size_t i = 0; i < d.vertices * 3; ++i) {
      const double x = values[f * d.vertices * 3 + i];
      if (is_normal)
        q.push_back(static_cast<uint8_t>(
            static_cast<int8_t>(std::clamp(std::round(127.0 * x), -127.0, 127.0))));
      else
        q.push_back(static_cast<uint8_t>(std::clamp(std::round(255.0 * x), 0.0, 255.0)));
    }
  return blobs.add(q);
}

int faces_blob(Blobs& blobs, const StaticMesh& mesh, bool& wide) {
  wide = mesh.num_vertices() > 65535;
  std::vector<uint8_t> b;
  b.reserve(mesh.faces.size() * 3 * (wide ? 4 : 2));
  for (const Face& f : mesh.faces)
    for (int32_t v : f) {
      if (wide)
        append_le(b, static_cast<uint32_t>(v));
      else
        append_le(b, static_cast<uint16_t>(v));
    }
  return blobs.add(b);
}

// The original's values at the decode's frames and vertices.
std::vector<float> original_at(const Animation& original, const Decoded& d) {
  std::vector<float> out;
  out.reserve(d.frames * d.vertices * 3);
  const size_t V = original.vertices();
  for (size_t f = 0; f < d.frames; ++f)
    for (size_t v = 0; v < d.vertices; ++v) {
      const size_t ov = d.lod ? static_cast<size_t>(d.lod->vertices[v]) : v;
      const float* p = original.coords.data() + (d.frame_index[f] * V + ov) * 3;
      out.insert(out.end(), p, p + 3);
    }
  return out;
}

// The heat map's values: per vertex of each frame shown its largest coordinate error, as
// 8-bit fractions of `max`.
struct Heat {
  int blob = -1;
  double max = 0;
};

// The error against the original: the figures of codec/metrics (over every frame decoded),
// and the heat map, whose largest value over the frames is max_abs; a decode derived from a
// root (`shared`) uses the root's heat map, which holds the same values. `diagonal`: the whole
// original's, so that relative figures of a level of detail compare with the others.
StatusOr<Heat> write_error(JsonWriter& j, Blobs& blobs, const Animation& original, const Decoded& d,
                           const std::vector<size_t>& shown, double diagonal, const Heat* shared) {
  const std::vector<float> a = original_at(original, d);
  FAMC_ASSIGN_OR_RETURN(
      metrics::CoordinateErrors e,
      metrics::coordinate_errors(a.data(), d.coords.data(), d.frames, d.vertices));
  Heat heat;
  if (shared) {
    heat = *shared;
  } else {
    std::vector<uint8_t> values;
    values.reserve(shown.size() * d.vertices);
    for (size_t f : shown)
      for (size_t v = 0; v < d.vertices; ++v) {
        double err = 0;
        for (size_t c = 0; c < 3; ++c) {
          const size_t i = (f * d.vertices + v) * 3 + c;
          err = std::max(err, std::fabs(double(a[i]) - double(d.coords[i])));
        }
        values.push_back(
            static_cast<uint8_t>(e.max_abs > 0 ? std::round(255.0 * err / e.max_abs) : 0));
      }
    heat = {blobs.add(values), e.max_abs};
  }
  const size_t max_vertex =
      d.lod ? static_cast<size_t>(d.lod->vertices[e.max_vertex]) : e.max_vertex;
  j.key("error").begin_object().field("heat", heat.blob).field("heatMax", heat.max);
  j.field("heatFromBase", shared != nullptr);
  j.field("max", e.max_abs).field("maxFrame", uint64_t{d.frame_index[e.max_frame]});
  j.field("maxVertex", uint64_t{max_vertex}).field("rmse", e.rmse).field("kg", e.kg);
  j.field("diagonal", diagonal);
  j.key("frameIndex").values(d.frame_index);
  j.key("frameMax").values(e.frame_max_abs).key("frameRmse").values(e.frame_rmse);
  j.end_object();
  return heat;
}

std::string choice_label(const Choice& c, const Layers& n) {
  std::string s;
  auto add = [&](const std::string& t) { s += (s.empty() ? "" : ", ") + t; };
  if (c.quality >= 0)
    add(std::to_string(c.quality) + " of " + std::to_string(n.quality) + " quality layers");
  if (c.spatial > 0)
    add(std::to_string(c.spatial) + " of " + std::to_string(n.spatial) + " spatial layers");
  if (c.temporal > 0)
    add(std::to_string(c.temporal) + " of " + std::to_string(n.temporal) + " temporal levels");
  return s.empty() ? "all layers" : s;
}

void write_choice(JsonWriter& j, const Choice& c, const std::string& label, const Decoded& d) {
  j.field("q", c.quality).field("s", c.spatial).field("t", c.temporal).field("label", label);
  j.field("vertices", uint64_t{d.vertices}).field("decodedFrames", uint64_t{d.frames});
  j.field("ok", d.status.ok());
  if (!d.status.ok()) j.field("message", d.status.message());
}

}  // namespace

Status write_view_section(JsonWriter& j, const ReportInput& in, const StreamFacts& facts,
                          Blobs& blobs, ReportStats& stats) {
  j.key("view").begin_object();
  if (!in.mesh) {
    j.field("available", false)
        .field("reason",
               "no static mesh: give --static-mesh, or put NAME.static.wrl beside "
               "NAME.famc")
        .end_object();
    stats.notes.push_back("no 3D view: the static mesh is missing");
    return Status();
  }
  const StaticMesh& mesh = *in.mesh;
  // A stream that does not parse to the end is decoded up to its last whole segment.
  const size_t size = facts.parse_status.ok() ? in.stream->size() : facts.parsed_bytes;
  const Layers n = layer_counts(facts.segments, mesh);

  // The choices: every quality layer count the stream codes, each with every spatial layer
  // count and temporal level (only each one alone with all the other layers when there are
  // many). The first is all layers; each quality choice comes before its spatial and
  // temporal ones, which the page stores as choices of its frames and vertices.
  std::vector<int> qualities = {-1}, spatials = {-1}, temporals = {-1};
  for (int q = 1; q < n.quality; ++q) qualities.push_back(q);
  for (int s = 1; s < n.spatial; ++s) spatials.push_back(s);
  for (int t = 1; t < n.temporal; ++t) temporals.push_back(t);
  const bool all = qualities.size() * spatials.size() * temporals.size() <= 24;
  std::vector<Choice> choices;
  for (int q : qualities)
    for (int s : spatials)
      for (int t : temporals)
        if (all || (q < 0 && (s < 0 || t < 0)) || (s < 0 && t < 0)) choices.push_back({q, s, t});

  Decoded first;
  if (size > 0)
    first = decode(in, size, choices[0]);
  else
    first.status = facts.parse_status;
  if (first.frames == 0) {
    show_static_mesh(first, mesh);
    choices.resize(1);
  }
  const Decoded* full = first.static_mesh ? nullptr : &first;
  const bool nothing_decoded = first.static_mesh;

  j.field("available", true).field("vertices", uint64_t{mesh.num_vertices()});
  j.field("triangles", uint64_t{mesh.faces.size()});
  j.field("qualityLayers", n.quality).field("spatialLayers", n.spatial);
  j.field("temporalLevels", n.temporal);
  j.key("times").begin_array();
  for (const AnimationSegment& s : facts.segments)
    for (uint32_t t : s.timeFrame) j.value(uint64_t{t});
  j.end_array();
  if (!facts.parse_status.ok())
    j.field("prefixBytes", uint64_t{size});  // decoded: the segments before the failure
  if (!first.status.ok()) j.field("decodeError", first.status.message());
  j.field("staticMesh", first.static_mesh);

  // The original must be the stream's animation: the same vertices, and as many frames as a
  // complete decode gives.
  const Animation* original = in.original;
  double diagonal = 0;
  if (original) {
    if (original->vertices() != mesh.num_vertices())
      return Status(StatusCode::kInvalidArgument, in.original_name + ": " +
                                                      std::to_string(original->vertices()) +
                                                      " vertices, but the static mesh has " +
                                                      std::to_string(mesh.num_vertices()));
    const bool complete = full && full->status.ok() && facts.parse_status.ok();
    if (complete && original->frames != full->frames)
      return Status(StatusCode::kInvalidArgument,
                    in.original_name + ": " + std::to_string(original->frames) +
                        " frames, but the stream decodes to " + std::to_string(full->frames));
    if (!original->mesh.faces.empty() && original->mesh.faces != mesh.faces)
      stats.notes.push_back(in.original_name +
                            ": its triangles are not the static mesh's (is it the stream's "
                            "animation?)");
    if (!full || full->frames > original->frames) original = nullptr;
    if (original) {
      diagonal = metrics::bounding_box_diagonal(original->coords.data(), original->vertices());
      j.key("original").begin_object().field("name", in.original_name);
      j.field("frames", uint64_t{original->frames}).field("diagonal", diagonal).end_object();
      if (!complete) stats.notes.push_back("the error covers only the frames decoded");
    }
  }

  j.key("variants").begin_array();
  std::map<int, std::pair<int, bool>> faces;  // spatial choice -> faces blob, 32-bit
  size_t variants = 0;
  std::vector<size_t> root_shown;  // positions in the root of the frames it shows
  const Decoded* root = nullptr;
  Heat root_heat;
  int root_id = -1;
  std::optional<Decoded> held;  // the root of the quality choice being written
  for (size_t k = 0; k < choices.size(); ++k) {
    const Choice& c = choices[k];
    Decoded d = k == 0 ? std::move(first) : decode(in, size, c);
    if (d.frames == 0 && k > 0) continue;  // a choice that decodes nothing is not offered
    if (c.temporal > 0) {
      d.frame_index = temporal_frames(facts.segments, c.temporal);
      d.frame_index.resize(std::min(d.frame_index.size(), d.frames));
      if (d.frame_index.size() < d.frames) continue;
    }
    const bool is_root = c.spatial < 0 && c.temporal < 0;
    if (is_root) root_heat = Heat();
    const bool derived = !is_root && root && derives_from(d, *root);
    std::vector<size_t> shown, pick;  // positions in d; and in the root's frames shown
    if (derived) {
      for (size_t f = 0; f < d.frames; ++f) {
        auto at = std::lower_bound(root_shown.begin(), root_shown.end(), d.frame_index[f]);
        if (at == root_shown.end() || *at != d.frame_index[f]) continue;
        shown.push_back(f);
        pick.push_back(static_cast<size_t>(at - root_shown.begin()));
      }
    } else {
      shown = shown_frames(d.frames, in.view_frames);
    }
    j.begin_object();
    write_choice(j, c, choice_label(c, n), d);
    auto it = faces.find(c.spatial);
    if (it == faces.end()) {
      bool wide = false;
      const int id = faces_blob(blobs, mesh_of(d, mesh), wide);
      it = faces.emplace(c.spatial, std::make_pair(id, wide)).first;
    }
    j.field("faces", it->second.first).field("wideIndex", it->second.second);
    j.field("triangles", uint64_t{mesh_of(d, mesh).faces.size()});
    j.key("frames").begin_array();
    for (size_t f : shown) j.value(uint64_t{d.frame_index[f]});
    j.end_array();
    if (derived) {
      j.field("base", root_id).key("pick").values(pick);
      if (d.lod) {
        std::vector<uint8_t> map;
        for (int32_t v : d.lod->vertices) append_le(map, static_cast<uint32_t>(v));
        j.field("vertexMap", blobs.add(map));
      }
    } else {
      write_coords(j, blobs, d, shown);
      j.field("normals", attribute_blob(blobs, d.normals, d, shown, true));
      j.field("colors", attribute_blob(blobs, d.colors, d, shown, false));
    }
    if (original && !d.static_mesh) {
      auto heat = write_error(j, blobs, *original, d, shown, diagonal,
                              derived && root_heat.blob >= 0 ? &root_heat : nullptr);
      if (!heat.ok()) return heat.status();
      if (is_root) root_heat = *heat;
    }
    j.end_object();
    if (k == 0) stats.frames_shown = shown.size();
    if (is_root) {
      root_id = static_cast<int>(variants);
      root_shown.clear();
      for (size_t f : shown) root_shown.push_back(d.frame_index[f]);
      held.emplace(std::move(d));
      root = &*held;
    }
    ++variants;
  }
  j.end_array();
  j.end_object();
  stats.variants = variants;
  if (nothing_decoded) stats.notes.push_back("nothing decoded: the 3D view shows the static mesh");
  return Status();
}

}  // namespace famc::inspect::detail
