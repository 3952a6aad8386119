#include "codec/coverage/coverage.h"

#include <array>
#include <string>
#include <unordered_map>

#include "codec/syntax/famc_syntax.h"

namespace famc::coverage {

namespace {

struct DecodingSpec {
  const char* id;
  const char* description;
  const char* place;
};
constexpr DecodingSpec kDecodingPoints[] = {
#define FAMC_DECODING_POINT(name, id, description, place) {id, description, place},
#include "codec/coverage/decoding_points.def"
#undef FAMC_DECODING_POINT
};
static_assert(std::size(kDecodingPoints) == static_cast<size_t>(DecodingPoint::kCount));

// The contexts each block decoder names (cabac::Decoder::name_context), with their counts.
struct ContextSpec {
  Block block;
  const char* name;
  int count;  // 0: a single context, named without an index
};
constexpr const char* kBlockNames[] = {"residual",         "partition",      "weights",
                                       "normalPredictors", "vertexLayer",    "simplificationModes",
                                       "vx3.sigMap",       "vx3.magnitudes", "vx3.predBits"};
static_assert(std::size(kBlockNames) == static_cast<size_t>(Block::kCount));
constexpr const char* kBlockPlaces[] = {"3",   "2.2 b", "2.2 d", "2.3", "2.6",
                                        "2.6", "2.6",   "2.6",   "2.6"};
constexpr ContextSpec kContexts[] = {
    {Block::kResidual, "cbp", 0},          {Block::kResidual, "sig", 64},
    {Block::kResidual, "last", 64},        {Block::kResidual, "unary", 2},
    {Block::kResidual, "skip", 0},         {Block::kResidual, "pred", 0},
    {Block::kResidual, "dim", 0},          {Block::kPartition, "runLength", 0},
    {Block::kWeights, "weights", 0},       {Block::kNormalPredictors, "predictor", 0},
    {Block::kVertexLayer, "runLength", 0}, {Block::kSimplificationModes, "mode", 0},
    {Block::kVx3SigMap, "vx3", 0},         {Block::kVx3Magnitudes, "vx3", 0},
    {Block::kVx3PredBits, "vx3", 0},
};

std::string context_id(Block b, const char* name, int index) {
  std::string id = std::string("cabac.") + kBlockNames[static_cast<size_t>(b)] + "." + name;
  if (index >= 0) id += "[" + std::to_string(index) + "]";
  return id;
}

struct Registry {
  std::vector<Point> points;
  std::unordered_map<std::string_view, int> index;
  size_t first_decoding = 0;

  Registry() {
    for (size_t i = 0; i < syntax::kSyntaxCoveragePointCount; ++i) {
      const auto& p = syntax::kSyntaxCoveragePoints[i];
      points.push_back({std::string("syntax.") + p.id, Category::kSyntax, p.description,
                        std::string("syntax/famc.xml ") + p.element});
    }
    first_decoding = points.size();
    for (const DecodingSpec& d : kDecodingPoints)
      points.push_back({std::string("decoding.") + d.id, Category::kDecoding, d.description,
                        std::string("famc-bitstream.md ") + d.place});
    for (const ContextSpec& c : kContexts) {
      const size_t b = static_cast<size_t>(c.block);
      for (int i = 0; i < (c.count ? c.count : 1); ++i)
        points.push_back({context_id(c.block, c.name, c.count ? i : -1), Category::kCabac,
                          std::string("a decision bin of the ") + kBlockNames[b] +
                              " block with context " + c.name +
                              (c.count ? "[" + std::to_string(i) + "]" : std::string()),
                          std::string("famc-bitstream.md ") + kBlockPlaces[b]});
    }
    for (size_t i = 0; i < points.size(); ++i) index.emplace(points[i].id, static_cast<int>(i));
  }
};

const Registry& registry() {
  static const Registry r;
  return r;
}

thread_local Recorder* t_recorder = nullptr;

// Maps the contexts a block decoder names to their points, and marks those its decision bins
// use. One per block type and thread: decoders of one type run one after another.
class ContextObserver : public cabac::BinObserver {
 public:
  void set_block(Block b) { block_ = b; }
  void name_context(const cabac::Context* ctx, const char* name, int index) override {
    const int point = find_point(context_id(block_, name, index));
    for (auto& [c, p] : named_)
      if (c == ctx) {
        p = point;
        return;
      }
    named_.emplace_back(ctx, point);
  }
  void on_bin(cabac::BinKind kind, const cabac::Context* ctx, cabac::Context, uint32_t, uint32_t,
              size_t, int) override {
    if (kind != cabac::BinKind::kDecision || !t_recorder) return;
    for (const auto& [c, p] : named_)
      if (c == ctx) {
        if (p >= 0) t_recorder->hit(static_cast<size_t>(p));
        return;
      }
  }

 private:
  Block block_ = Block::kResidual;
  std::vector<std::pair<const cabac::Context*, int>> named_;
};

thread_local std::array<ContextObserver, static_cast<size_t>(Block::kCount)> t_observers;

}  // namespace

namespace detail {

std::atomic<int> active_scopes{0};

void hit(DecodingPoint p) {
  if (t_recorder) t_recorder->hit(p);
}

cabac::BinObserver* context_observer(Block b) {
  if (!t_recorder) return nullptr;
  ContextObserver& o = t_observers[static_cast<size_t>(b)];
  o.set_block(b);
  return &o;
}

}  // namespace detail

const char* category_name(Category c) {
  switch (c) {
    case Category::kSyntax: return "syntax";
    case Category::kDecoding: return "decoding";
    case Category::kCabac: return "cabac";
  }
  return "?";
}

const std::vector<Point>& points() {
  return registry().points;
}

int find_point(std::string_view id) {
  const auto& index = registry().index;
  auto it = index.find(id);
  return it == index.end() ? -1 : it->second;
}

namespace {

struct UnreachableSpec {
  const char* pattern;
  const char* reason;
};
constexpr UnreachableSpec kUnreachable[] = {
#define FAMC_UNREACHABLE(pattern, reason) {pattern, reason},
#include "codec/coverage/unreachable.def"
#undef FAMC_UNREACHABLE
    {nullptr, nullptr}};

// '*' matches any run of characters.
bool matches(std::string_view pattern, std::string_view s) {
  const size_t star = pattern.find('*');
  if (star == std::string_view::npos) return pattern == s;
  if (s.substr(0, star) != pattern.substr(0, star)) return false;
  const std::string_view rest = pattern.substr(star + 1);
  for (size_t at = star; at <= s.size(); ++at)
    if (matches(rest, s.substr(at))) return true;
  return false;
}

}  // namespace

const char* unreachable_reason(std::string_view id) {
  for (const UnreachableSpec& u : kUnreachable)
    if (u.pattern && matches(u.pattern, id)) return u.reason;
  return nullptr;
}

std::vector<std::string> stale_unreachable_patterns() {
  std::vector<std::string> out;
  for (const UnreachableSpec& u : kUnreachable) {
    if (!u.pattern) continue;
    bool used = false;
    for (const Point& p : points()) used = used || matches(u.pattern, p.id);
    if (!used) out.push_back(u.pattern);
  }
  return out;
}

Recorder::Recorder()
    : size_(points().size()), hits_(std::make_unique<std::atomic<uint8_t>[]>(size_)) {
  for (size_t i = 0; i < size_; ++i) hits_[i].store(0, std::memory_order_relaxed);
}

void Recorder::hit(DecodingPoint p) {
  hit(registry().first_decoding + static_cast<size_t>(p));
}

void Recorder::hit_id(std::string_view id) {
  const int i = find_point(id);
  if (i >= 0) hit(static_cast<size_t>(i));
}

std::vector<uint8_t> Recorder::reached() const {
  std::vector<uint8_t> out(size_);
  for (size_t i = 0; i < size_; ++i) out[i] = hits_[i].load(std::memory_order_relaxed);
  return out;
}

Scope::Scope(Recorder* r) : previous_(t_recorder), counted_(r != nullptr) {
  t_recorder = r;
  if (counted_) detail::active_scopes.fetch_add(1, std::memory_order_relaxed);
}

Scope::~Scope() {
  if (counted_) detail::active_scopes.fetch_sub(1, std::memory_order_relaxed);
  t_recorder = previous_;
}

Recorder* active() {
  return t_recorder;
}

}  // namespace famc::coverage
