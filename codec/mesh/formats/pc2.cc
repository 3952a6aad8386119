#include "codec/mesh/formats/pc2.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "codec/mesh/formats/format_util.h"
#include "codec/mesh/formats/point_cache.h"

namespace famc::formats {

namespace {

constexpr char kPc2Magic[12] = {'P', 'O', 'I', 'N', 'T', 'C', 'A', 'C', 'H', 'E', '2', '\0'};
constexpr size_t kPc2Header = 32;

}  // namespace

StatusOr<Animation> parse_pc2(const uint8_t* d, size_t size, const std::string& name,
                              const StaticMesh& mesh, const std::string& mesh_name) {
  if (size > 0 && std::memcmp(d, kPc2Magic, std::min<size_t>(size, 12)) != 0)
    return byte_error(name, 0, StatusCode::kInvalidStream,
                      "not a PC2 point cache: the file does not start with \"POINTCACHE2\\0\"");
  static constexpr Field kFields[] = {{0, 12, "the signature"}, {12, 4, "version"},
                                      {16, 4, "numPoints"},     {20, 4, "startFrame"},
                                      {24, 4, "sampleRate"},    {28, 4, "numSamples"}};
  FAMC_TRY(truncated_header(name, size, kFields, 6, kPc2Header));
  const int32_t version = load<int32_t>(d + 12, false);
  if (version != 1)
    return byte_error(name, 12, StatusCode::kUnsupported,
                      fmt::format("PC2 version {} is not supported (1 is)", version));
  const int32_t points = load<int32_t>(d + 16, false);
  FAMC_TRY(check_positive(name, 16, points, "numPoints"));
  const float sample_rate = load<float>(d + 24, false);
  const int32_t samples = load<int32_t>(d + 28, false);
  FAMC_TRY(check_positive(name, 28, samples, "numSamples"));
  FAMC_TRY(check_points(name, 16, points, mesh, mesh_name));
  Animation a;
  FAMC_ASSIGN_OR_RETURN(a.coords, load_frames(d, size, kPc2Header, static_cast<size_t>(samples),
                                              static_cast<size_t>(points), false, name, "sample"));
  a.mesh = mesh;
  a.frames = static_cast<size_t>(samples);
  a.keys = uniform_keys(a.frames);
  // sampleRate is the frame step between samples; one frame a second without a usable one.
  const bool rate_ok = std::isfinite(sample_rate) && sample_rate > 0;
  a.duration = static_cast<double>(a.frames) * (rate_ok ? static_cast<double>(sample_rate) : 1.0);
  return a;
}

std::vector<uint8_t> format_pc2(const Animation& a) {
  std::vector<uint8_t> out(kPc2Header + a.coords.size() * 4);
  std::memcpy(out.data(), kPc2Magic, 12);
  store<uint32_t>(&out[12], 1, false);
  store<uint32_t>(&out[16], static_cast<uint32_t>(a.vertices()), false);
  store<float>(&out[20], 0.0f, false);
  store<float>(&out[24], static_cast<float>(a.duration / static_cast<double>(a.frames)), false);
  store<uint32_t>(&out[28], static_cast<uint32_t>(a.frames), false);
  store_floats(&out[kPc2Header], a.coords.data(), a.coords.size(), false);
  return out;
}

}  // namespace famc::formats
