// The glTF writer: the file re-parsed (a small JSON reader of its own), its structure checked
// against the glTF 2.0 rules it must meet (counts, accessor sizes and bounds, alignment,
// strictly increasing times), and base + delta of target f equal to key f in float.

#include "codec/mesh/gltf_writer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <sys/stat.h>

#include "codec/decoder/decoded_output.h"
#include "codec/mesh/animation_io.h"
#include "codec/mesh/mesh_io.h"
#include "codec/mesh/synthetic_animation.h"
#include "tests/test_util.h"

namespace famc {
namespace {

// Just enough JSON for the writer's output: objects, arrays, strings without escapes other
// than \" \\ and \u00XX, numbers, true/false/null.
struct Json {
  enum Kind { kNull, kBool, kNumber, kString, kArray, kObject } kind = kNull;
  double number = 0;
  std::string text;
  std::vector<Json> items;
  std::map<std::string, Json> fields;

  const Json& operator[](const std::string& k) const {
    static const Json kMissing;
    auto it = fields.find(k);
    return it == fields.end() ? kMissing : it->second;
  }
  const Json& operator[](size_t i) const { return items.at(i); }
  bool has(const std::string& k) const { return fields.count(k) > 0; }
  size_t size() const { return kind == kArray ? items.size() : fields.size(); }
  size_t index() const { return static_cast<size_t>(number); }
};

class JsonReader {
 public:
  explicit JsonReader(const std::string& s) : s_(s) {}
  bool parse(Json& out) {
    if (!value(out)) return false;
    space();
    return p_ == s_.size();
  }

 private:
  void space() {
    while (p_ < s_.size() && (s_[p_] == ' ' || s_[p_] == '\n' || s_[p_] == '\t' || s_[p_] == '\r'))
      ++p_;
  }
  bool literal(const char* w) {
    const size_t n = std::strlen(w);
    if (s_.compare(p_, n, w) != 0) return false;
    p_ += n;
    return true;
  }
  bool string(std::string& out) {
    if (s_[p_] != '"') return false;
    for (++p_; p_ < s_.size() && s_[p_] != '"'; ++p_) {
      if (s_[p_] == '\\') {
        ++p_;
        if (p_ >= s_.size()) return false;
        if (s_[p_] == 'u') {
          out += static_cast<char>(std::strtol(s_.substr(p_ + 1, 4).c_str(), nullptr, 16));
          p_ += 4;
        } else {
          out += s_[p_];
        }
      } else {
        out += s_[p_];
      }
    }
    if (p_ >= s_.size()) return false;
    ++p_;
    return true;
  }
  bool value(Json& out) {
    space();
    if (p_ >= s_.size()) return false;
    const char c = s_[p_];
    if (c == '{') {
      out.kind = Json::kObject;
      ++p_;
      space();
      if (s_[p_] == '}') return ++p_, true;
      for (;;) {
        space();
        std::string key;
        if (!string(key)) return false;
        space();
        if (s_[p_++] != ':') return false;
        if (!value(out.fields[key])) return false;
        space();
        if (s_[p_] == ',') {
          ++p_;
          continue;
        }
        return s_[p_++] == '}';
      }
    }
    if (c == '[') {
      out.kind = Json::kArray;
      ++p_;
      space();
      if (s_[p_] == ']') return ++p_, true;
      for (;;) {
        out.items.emplace_back();
        if (!value(out.items.back())) return false;
        space();
        if (s_[p_] == ',') {
          ++p_;
          continue;
        }
        return s_[p_++] == ']';
      }
    }
    if (c == '"') {
      out.kind = Json::kString;
      return string(out.text);
    }
    if (literal("true")) return out.kind = Json::kBool, out.number = 1, true;
    if (literal("false")) return out.kind = Json::kBool, true;
    if (literal("null")) return true;
    char* end = nullptr;
    out.number = std::strtod(s_.c_str() + p_, &end);
    if (end == s_.c_str() + p_) return false;
    out.kind = Json::kNumber;
    p_ = static_cast<size_t>(end - s_.c_str());
    return true;
  }

  const std::string& s_;
  size_t p_ = 0;
};

std::vector<uint8_t> unbase64(const std::string& s) {
  auto digit = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    return c == '+' ? 62 : c == '/' ? 63 : -1;
  };
  std::vector<uint8_t> out;
  uint32_t acc = 0;
  int bits = 0;
  for (const char c : s) {
    const int d = digit(c);
    if (d < 0) break;
    acc = acc << 6 | uint32_t(d);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<uint8_t>(acc >> bits));
    }
  }
  return out;
}

uint32_t le32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

// A parsed file: its JSON and its binary buffer.
struct Gltf {
  Json json;
  std::vector<uint8_t> bin;

  // The floats (or uint32 as float bits) of accessor i, with the glTF rules checked on the way.
  std::vector<float> floats(size_t i) const {
    const Json& acc = json["accessors"][i];
    const Json& view = json["bufferViews"][acc["bufferView"].index()];
    EXPECT_EQ(acc["componentType"].number, 5126);
    const size_t width = acc["type"].text == "VEC3" ? 3 : 1;
    const size_t offset = view["byteOffset"].index() + acc["byteOffset"].index();
    EXPECT_EQ(offset % 4, 0u);
    EXPECT_FALSE(view.has("byteStride"));  // tightly packed, one accessor per view
    const size_t count = acc["count"].index() * width;
    EXPECT_LE(count * 4, view["byteLength"].index());
    EXPECT_LE(offset + count * 4, bin.size());
    std::vector<float> out(count);
    std::memcpy(out.data(), bin.data() + offset, count * 4);
    if (acc.has("min")) {
      for (size_t k = 0; k < width; ++k) {
        float lo = INFINITY, hi = -INFINITY;
        for (size_t j = k; j < count; j += width)
          lo = std::min(lo, out[j]), hi = std::max(hi, out[j]);
        EXPECT_EQ(acc["min"][k].number, double(lo)) << "accessor " << i;
        EXPECT_EQ(acc["max"][k].number, double(hi)) << "accessor " << i;
      }
    }
    return out;
  }
  std::vector<uint32_t> uints(size_t i) const {
    const Json& acc = json["accessors"][i];
    const Json& view = json["bufferViews"][acc["bufferView"].index()];
    EXPECT_EQ(acc["componentType"].number, 5125);
    EXPECT_EQ(view["target"].number, 34963);
    std::vector<uint32_t> out(acc["count"].index());
    std::memcpy(out.data(), bin.data() + view["byteOffset"].index(), out.size() * 4);
    return out;
  }
};

Gltf parse(const std::vector<uint8_t>& file, bool binary) {
  Gltf g;
  std::string text;
  if (binary) {
    EXPECT_GE(file.size(), 28u);
    EXPECT_EQ(le32(file.data()), 0x46546C67u);
    EXPECT_EQ(le32(file.data() + 4), 2u);
    EXPECT_EQ(le32(file.data() + 8), file.size());
    const uint32_t json_size = le32(file.data() + 12);
    EXPECT_EQ(json_size % 4, 0u);
    EXPECT_EQ(le32(file.data() + 16), 0x4E4F534Au);
    text.assign(reinterpret_cast<const char*>(file.data()) + 20, json_size);
    const size_t at = 20 + json_size;
    const uint32_t bin_size = le32(file.data() + at);
    EXPECT_EQ(bin_size % 4, 0u);
    EXPECT_EQ(le32(file.data() + at + 4), 0x004E4942u);
    g.bin.assign(file.begin() + long(at + 8), file.begin() + long(at + 8 + bin_size));
  } else {
    text.assign(file.begin(), file.end());
  }
  EXPECT_TRUE(JsonReader(text).parse(g.json)) << text.substr(0, 200);
  const Json& buffer = g.json["buffers"][0];
  if (!binary) {
    const std::string prefix = "data:application/octet-stream;base64,";
    EXPECT_EQ(buffer["uri"].text.compare(0, prefix.size(), prefix), 0);
    g.bin = unbase64(buffer["uri"].text.substr(prefix.size()));
    EXPECT_EQ(g.bin.size(), buffer["byteLength"].index());
  } else {
    EXPECT_FALSE(buffer.has("uri"));
    EXPECT_LE(buffer["byteLength"].index(), g.bin.size());
    EXPECT_GE(buffer["byteLength"].index() + 3, g.bin.size());
  }
  return g;
}

// Everything a viewer relies on, and the keys back from base + delta.
// Counts in `inexact` the coordinates base + delta does not give exactly.
void check(const Animation& a, const Gltf& g, GltfInterpolation interpolation, size_t& inexact) {
  inexact = 0;
  const Json& j = g.json;
  EXPECT_EQ(j["asset"]["version"].text, "2.0");
  ASSERT_EQ(j["meshes"].size(), 1u);
  ASSERT_EQ(j["meshes"][0]["primitives"].size(), 1u);
  const Json& prim = j["meshes"][0]["primitives"][0];
  EXPECT_EQ(prim["mode"].number, 4);
  const size_t frames = a.frames, v = a.vertices();
  ASSERT_EQ(prim["targets"].size(), frames);
  EXPECT_EQ(j["meshes"][0]["weights"].size(), frames);
  EXPECT_EQ(j["meshes"][0]["extras"]["targetNames"].size(), frames);

  const std::vector<float> base = g.floats(prim["attributes"]["POSITION"].index());
  ASSERT_EQ(base.size(), v * 3);
  EXPECT_EQ(j["accessors"][prim["attributes"]["POSITION"].index()]["count"].index(), v);
  for (size_t i = 0; i < v; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(base[i * 3 + k], a.mesh.coords[i][k]);
  const std::vector<uint32_t> idx = g.uints(prim["indices"].index());
  ASSERT_EQ(idx.size(), a.mesh.faces.size() * 3);
  for (size_t f = 0; f < a.mesh.faces.size(); ++f)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(idx[f * 3 + k], uint32_t(a.mesh.faces[f][k]));

  const bool normals = a.mesh.normals.size() == v;
  EXPECT_EQ(prim["attributes"].has("NORMAL"), normals);
  std::vector<float> base_normals;
  if (normals) base_normals = g.floats(prim["attributes"]["NORMAL"].index());
  const bool colors = a.mesh.colors.size() == v;
  EXPECT_EQ(prim["attributes"].has("COLOR_0"), colors);
  std::vector<float> base_colors;
  if (colors) {
    base_colors = g.floats(prim["attributes"]["COLOR_0"].index());
    ASSERT_EQ(base_colors.size(), v * 3);
    for (size_t i = 0; i < v * 3; ++i)
      EXPECT_EQ(base_colors[i], std::clamp(a.mesh.colors[i / 3][i % 3], 0.0f, 1.0f));
  }
  for (size_t f = 0; f < frames; ++f) {
    const Json& t = prim["targets"][f];
    const std::vector<float> d = g.floats(t["POSITION"].index());
    ASSERT_EQ(d.size(), v * 3);
    EXPECT_TRUE(j["accessors"][t["POSITION"].index()].has("min"));
    const float* key = a.frame_coords(f);
    for (size_t i = 0; i < v * 3; ++i) {
      const float sum = base[i] + d[i];  // what a viewer computes at weight 1
      if (sum == key[i]) continue;
      // No float delta gives the key exactly only when the motion is larger than half the key
      // (else key - base is exact, Sterbenz); then the sum is within float precision of it.
      ++inexact;
      ASSERT_GT(std::fabs(double(key[i]) - base[i]), std::fabs(double(key[i])) / 2)
          << "frame " << f << " value " << i;
      const float m = std::max(std::fabs(d[i]), std::fabs(key[i]));
      ASSERT_LE(std::fabs(double(sum) - key[i]), double(std::nextafter(m, INFINITY) - m))
          << "frame " << f << " value " << i;
    }
    EXPECT_EQ(t.has("NORMAL"), normals && !a.normals.empty());
    if (t.has("NORMAL")) {
      const std::vector<float> dn = g.floats(t["NORMAL"].index());
      ASSERT_EQ(dn.size(), v * 3);
      for (size_t i = 0; i < v; ++i) {
        // Unit length of the key's normal, within float rounding.
        double len = 0, dot = 0;
        for (int k = 0; k < 3; ++k) {
          const double n = double(base_normals[i * 3 + k]) + dn[i * 3 + k];
          len += n * n;
          dot += n * a.frame_normals(f)[i * 3 + k];
        }
        EXPECT_NEAR(len, 1.0, 1e-5);
        EXPECT_GT(dot, 0);
      }
    }
    // Animated colours: COLOR_0 deltas of the base COLOR_0's accessor type, giving the key's
    // colour (clamped to [0, 1], as COLOR_0 floats must be) at weight 1.
    EXPECT_EQ(t.has("COLOR_0"), colors && !a.colors.empty());
    if (t.has("COLOR_0")) {
      const Json& acc = j["accessors"][t["COLOR_0"].index()];
      const Json& base_acc = j["accessors"][prim["attributes"]["COLOR_0"].index()];
      EXPECT_EQ(acc["type"].text, base_acc["type"].text);
      EXPECT_EQ(acc["componentType"].number, base_acc["componentType"].number);
      EXPECT_EQ(acc["count"].index(), v);
      const std::vector<float> dc = g.floats(t["COLOR_0"].index());
      ASSERT_EQ(dc.size(), v * 3);
      for (size_t i = 0; i < v * 3; ++i) {
        const float key_color = std::clamp(a.frame_colors(f)[i], 0.0f, 1.0f);
        // Exact unless the key is much darker than the base (as for coordinates, above).
        EXPECT_NEAR(base_colors[i] + dc[i], key_color, 1e-7) << "frame " << f << " value " << i;
      }
    }
  }

  ASSERT_EQ(j["animations"].size(), 1u);
  const Json& anim = j["animations"][0];
  EXPECT_EQ(anim["channels"][0]["target"]["path"].text, "weights");
  EXPECT_EQ(anim["channels"][0]["target"]["node"].number, 0);
  EXPECT_EQ(j["nodes"][0]["mesh"].number, 0);
  const Json& sampler = anim["samplers"][anim["channels"][0]["sampler"].index()];
  EXPECT_EQ(sampler["interpolation"].text,
            interpolation == GltfInterpolation::kStep ? "STEP" : "LINEAR");
  EXPECT_TRUE(j["accessors"][sampler["input"].index()].has("min"));
  const std::vector<float> times = g.floats(sampler["input"].index());
  ASSERT_EQ(times.size(), frames);
  for (size_t f = 0; f < frames; ++f) {
    EXPECT_NEAR(times[f], a.keys[f] * a.duration, 1e-4 * a.duration);
    if (f) {
      EXPECT_GT(times[f], times[f - 1]);
    }
  }
  const std::vector<float> w = g.floats(sampler["output"].index());
  ASSERT_EQ(w.size(), frames * frames);
  for (size_t f = 0; f < frames; ++f)
    for (size_t t = 0; t < frames; ++t) EXPECT_EQ(w[f * frames + t], f == t ? 1.0f : 0.0f);
}

TEST(Gltf, SyntheticAnimationsInBothContainers) {
  for (const char* shape : {"flag", "tube"}) {
    SyntheticOptions so;
    so.frames = 7;
    so.normals = std::string(shape) == "tube";
    auto a = synthetic_animation(shape, so);
    ASSERT_TRUE(a.ok()) << a.status().message();
    for (bool binary : {false, true})
      for (auto interp : {GltfInterpolation::kLinear, GltfInterpolation::kStep}) {
        GltfOptions o;
        o.binary = binary;
        o.interpolation = interp;
        auto file = encode_gltf(*a, o);
        ASSERT_TRUE(file.ok()) << file.status().message();
        SCOPED_TRACE(std::string(shape) + (binary ? " glb" : " gltf"));
        size_t inexact = 0;
        check(*a, parse(*file, binary), interp, inexact);
        // Most coordinates come back exactly (the rest within float rounding: 4% of tube's).
        EXPECT_LE(inexact * 10, a->coords.size()) << inexact;
      }
  }
}

// Far-apart values, negative zero, a key equal to the base, repeated keys, and normals that
// are not unit length (written unit, as glTF requires).
TEST(Gltf, AwkwardValues) {
  Animation a;
  a.mesh.coords = {{0.1f, 1.0f / 3.0f, -123.456f}, {1.0e-7f, 3.0e5f, -0.0f}, {2.0f, -1.5f, 0.75f}};
  a.mesh.normals = {{0.0f, 0.0f, 2.0f}, {0.6f, 0.8f, 0.0f}, {0.0f, -1.0f, 0.0f}};
  a.mesh.faces = {{0, 1, 2}};
  a.frames = 3;
  const float keys[3][9] = {{0.1f, 1.0f / 3.0f, -123.456f, 1.0e-7f, 3.0e5f, -0.0f, 2, -1.5f, 0.75f},
                            {1.3f, -7.0f, 1000.5f, -2.0e-7f, 3.1e5f, 0.0f, 2.5f, 1e-3f, -0.25f},
                            {0.11f, 0.3f, -123.0f, 7.0f, -3.0e5f, 5.0f, 1e4f, 0.2f, 0.7f}};
  for (const auto& k : keys) a.coords.insert(a.coords.end(), k, k + 9);
  for (size_t f = 0; f < 3; ++f)
    for (const Vec3f& n : a.mesh.normals)
      for (int k = 0; k < 3; ++k) a.normals.push_back(n[k] * (1.0f + 0.5f * float(f)) + 0.1f);
  a.keys = {0.0f, 0.5f, 0.5f};
  a.duration = 2.0;
  ASSERT_TRUE(validate_animation(a).ok());
  auto file = encode_gltf(a, GltfOptions());
  ASSERT_TRUE(file.ok()) << file.status().message();
  // 1e4 from 2 and 0.2 from -1.5: no float delta gives them exactly.
  size_t inexact = 0;
  check(a, parse(*file, false), GltfInterpolation::kLinear, inexact);
  EXPECT_LE(inexact, 4u);
}

// glTF 2.0 allows COLOR_n in morph targets (float VEC3/VEC4); animated colours are written so.
TEST(Gltf, AnimatedColoursAreColorMorphTargets) {
  SyntheticOptions so;
  so.frames = 6;
  so.normals = true;
  so.colors = true;
  auto a = synthetic_animation("blob", so);
  ASSERT_TRUE(a.ok()) << a.status().message();
  ASSERT_FALSE(a->colors.empty());
  for (bool binary : {false, true}) {
    GltfOptions o;
    o.binary = binary;
    auto file = encode_gltf(*a, o);
    ASSERT_TRUE(file.ok()) << file.status().message();
    const Gltf g = parse(*file, binary);
    size_t inexact = 0;
    check(*a, g, GltfInterpolation::kLinear, inexact);
    EXPECT_LE(inexact * 10, a->coords.size()) << inexact;
    // The colours do change between the keys.
    const Json& targets = g.json["meshes"][0]["primitives"][0]["targets"];
    size_t moving = 0;
    for (size_t f = 0; f < a->frames; ++f)
      for (float d : g.floats(targets[f]["COLOR_0"].index())) moving += d != 0;
    EXPECT_GT(moving, a->vertices());
  }
  // Out-of-range key colours are clamped like the base's; constant colours write no targets.
  Animation c = *a;
  c.colors[0] = 1.5f;
  c.colors[1] = -0.25f;
  auto file = encode_gltf(c, GltfOptions());
  ASSERT_TRUE(file.ok());
  size_t inexact = 0;
  check(c, parse(*file, false), GltfInterpolation::kLinear, inexact);
  c.colors.clear();
  file = encode_gltf(c, GltfOptions());
  ASSERT_TRUE(file.ok());
  check(c, parse(*file, false), GltfInterpolation::kLinear, inexact);
}

TEST(Gltf, WriteAnimationPicksTheContainer) {
  auto a = synthetic_animation("twist", SyntheticOptions());
  ASSERT_TRUE(a.ok());
  const std::string dir = ::testing::TempDir();
  for (const char* name : {"famc_gltf_test.gltf", "famc_gltf_test.GLB"}) {
    const std::string path = dir + "/" + name;
    ASSERT_TRUE(write_animation(path, *a).ok());
    const bool binary = std::string(name).back() == 'B';
    const std::vector<uint8_t> bytes = test::read_bytes(path);
    EXPECT_EQ(bytes[0], binary ? 'g' : '{');
    size_t inexact = 0;
    check(*a, parse(bytes, binary), GltfInterpolation::kLinear, inexact);
    std::remove(path.c_str());
  }
  Animation bad = *a;
  bad.keys.pop_back();
  const Status st = write_animation(dir + "/famc_gltf_bad.gltf", bad);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("famc_gltf_bad.gltf"), std::string::npos);
}

// A short synthetic animation: the tube with normals, the flag without.
StatusOr<Animation> nine_frames(const char* shape) {
  SyntheticOptions so;
  so.frames = 9;
  so.normals = std::string(shape) == "tube";
  return synthetic_animation(shape, so);
}

// Writing an animation given up (its frames turned into the morph targets in place, for a GLB
// of coordinates alone) gives the bytes encode_gltf gives, with and without normals, in both
// containers.
TEST(Gltf, WritingAnAnimationGivenUpGivesTheSameBytes) {
  const std::string dir = ::testing::TempDir();
  for (const char* shape : {"flag", "tube"}) {
    auto a = nine_frames(shape);
    ASSERT_TRUE(a.ok()) << a.status().message();
    for (const char* name : {"famc_gltf_moved.glb", "famc_gltf_moved.gltf"}) {
      const std::string path = dir + "/" + name;
      const bool binary = std::string(name).back() == 'b';
      GltfOptions o;
      o.binary = binary;
      o.name = "famc_gltf_moved";
      auto expected = encode_gltf(*a, o);
      ASSERT_TRUE(expected.ok());
      Animation given_up = *a;
      ASSERT_TRUE(write_gltf(path, std::move(given_up)).ok());
      EXPECT_EQ(test::read_bytes(path), *expected) << shape << " " << name;
      std::remove(path.c_str());
    }
  }
}

bool exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

// A GLB written as its frames come (in any order, a few at a time, copied or in place) has the
// bytes of the whole animation's; frames written twice or missing, and values that are not finite,
// are errors that leave no file.
TEST(Gltf, GlbWrittenAsItsFramesComeHasTheWholeAnimationsBytes) {
  const std::string dir = ::testing::TempDir();
  for (const char* shape : {"flag", "tube"}) {
    auto a = nine_frames(shape);
    ASSERT_TRUE(a.ok()) << a.status().message();
    a->normals.clear();  // the mesh's normals, not animated
    GltfOptions o;
    o.binary = true;
    o.name = "famc_glb_streamed";
    auto expected = encode_gltf(*a, o);
    ASSERT_TRUE(expected.ok());
    const std::string path = dir + "/famc_glb_streamed.glb";
    auto w = GlbWriter::open(path, a->mesh, a->frames, a->keys, a->duration);
    ASSERT_TRUE(w.ok()) << w.status().message();
    for (auto [first, count] : {std::pair<size_t, size_t>{5, 4}, {0, 2}})
      ASSERT_TRUE((*w)->write_frames(first, count, a->frame_coords(first)).ok());
    // Frames 2..4 made into their targets in place, in a copy given up.
    std::vector<float> given_up(a->frame_coords(2), a->frame_coords(5));
    ASSERT_TRUE((*w)->write_frames_in_place(2, 3, given_up.data()).ok());
    EXPECT_FALSE(exists(path));  // not before finish
    ASSERT_TRUE((*w)->finish().ok());
    EXPECT_EQ(test::read_bytes(path), *expected) << shape;
    std::remove(path.c_str());

    auto twice = GlbWriter::open(path, a->mesh, a->frames, a->keys, a->duration);
    ASSERT_TRUE(twice.ok());
    ASSERT_TRUE((*twice)->write_frames(0, 4, a->frame_coords(0)).ok());
    const Status again = (*twice)->write_frames(3, 2, a->frame_coords(3));
    EXPECT_NE(again.message().find("frame 3 twice"), std::string::npos) << again.message();
    const Status missing = (*twice)->finish();
    EXPECT_NE(missing.message().find("frame 4 was never written"), std::string::npos)
        << missing.message();
    twice->reset();
    EXPECT_FALSE(exists(path));

    std::vector<float> bad(a->frame_coords(0), a->frame_coords(0) + 2 * a->vertices() * 3);
    bad[a->vertices() * 3 + 7] = std::nanf("");
    auto nan = GlbWriter::open(path, a->mesh, a->frames, a->keys, a->duration);
    ASSERT_TRUE(nan.ok());
    const Status st = (*nan)->write_frames(0, 2, bad.data());
    EXPECT_NE(st.message().find("frame 1: vertices 2 is not finite"), std::string::npos)
        << st.message();
    nan->reset();
    EXPECT_FALSE(exists(path));
  }
}

// The decoder's glTF sink gives the file write_gltf makes of the collected frames: streamed
// (coordinates alone) and collected (animated normals, colours), over several segments.
TEST(Gltf, DecoderSinkWritesTheCollectedAnimationsFile) {
  const std::string dir = ::testing::TempDir();
  for (const char* name : {"tube-dct-ld", "tube-lift", "twist-c-ld", "flag-nc-dct"}) {
    const std::string base = std::string(FAMC_SOURCE_DIR) + "/streams/encoded/" + name;
    auto mesh = read_static_mesh(base + ".static.wrl");
    ASSERT_TRUE(mesh.ok()) << mesh.status().message();
    const std::vector<uint8_t> bytes = test::read_bytes(base + ".famc");
    decoder::DecodeOptions opt;
    opt.overlap_sink = true;
    const std::string a = dir + "/famc_sink_a", b = dir + "/famc_sink_b";
    ::mkdir(a.c_str(), 0755);
    ::mkdir(b.c_str(), 0755);
    decoder::GltfSink sink(a + "/out.glb", *mesh);
    ASSERT_TRUE(decoder::decode_stream(bytes.data(), bytes.size(), *mesh, opt, sink).ok());
    decoder::AnimationCollector frames;
    frames.mesh = &*mesh;
    ASSERT_TRUE(decoder::decode_stream(bytes.data(), bytes.size(), *mesh, opt, frames).ok());
    ASSERT_GT(frames.layout.segments, 1u) << name;
    ASSERT_TRUE(write_gltf(b + "/out.glb", frames.take_animation(*mesh)).ok());
    EXPECT_EQ(test::read_bytes(a + "/out.glb"), test::read_bytes(b + "/out.glb")) << name;
    std::remove((a + "/out.glb").c_str());
    std::remove((b + "/out.glb").c_str());
  }
}

}  // namespace
}  // namespace famc
