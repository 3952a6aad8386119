// Coverage of the FAMC standard: which syntax cases, decoding-process branches and CABAC
// contexts a stream exercises.
//
// Three kinds of point, in one list (points()):
//   syntax    derived by the generator from syntax/famc.xml: every cond both ways, every
//             field at its declared bounds and between, every enumerated value, every
//             counted list empty and not empty (syntax_rt::SyntaxCoverage names them);
//   decoding  one per branch of the decoding process (decoding_points.def), marked where
//             the decoder takes it with FAMC_COVER;
//   cabac     every context of every block type, marked when a decision bin uses it.
//
// Recording is per thread: a Scope makes a Recorder active for the code it runs (the
// decoder's worker threads inherit it). With no Scope anywhere, a mark costs one load of a
// global and a branch that is never taken.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "codec/entropy/cabac_decoder.h"

namespace famc::coverage {

enum class Category : uint8_t { kSyntax, kDecoding, kCabac };
inline constexpr Category kCategories[] = {Category::kSyntax, Category::kDecoding,
                                           Category::kCabac};
const char* category_name(Category c);  // "syntax", "decoding", "cabac"

struct Point {
  std::string id;  // "syntax.transformType=2", "decoding.ld.refs.b-from-b", "cabac.residual.sig[3]"
  Category category;
  std::string description;
  std::string place;  // the element of syntax/famc.xml, or the section of the bitstream note
};

// Every point, in a fixed order: syntax, decoding, cabac.
const std::vector<Point>& points();
// The index of a point in points(), or -1.
int find_point(std::string_view id);

// Why no conforming stream reaches a point (codec/coverage/unreachable.def), or null.
const char* unreachable_reason(std::string_view id);
// The patterns of unreachable.def that name no point (a stale entry is an error of the list).
std::vector<std::string> stale_unreachable_patterns();

enum class DecodingPoint : uint16_t {
#define FAMC_DECODING_POINT(name, id, description, place) name,
#include "codec/coverage/decoding_points.def"
#undef FAMC_DECODING_POINT
  kCount
};

// The block decoders whose contexts are points.
enum class Block : uint8_t {
  kResidual,
  kPartition,
  kWeights,
  kNormalPredictors,
  kVertexLayer,
  kSimplificationModes,
  kVx3SigMap,
  kVx3Magnitudes,
  kVx3PredBits,
  kCount
};

// Which points were reached. Marks may come from several threads at once.
class Recorder {
 public:
  Recorder();
  void hit(size_t index) {
    if (index < size_) hits_[index].store(1, std::memory_order_relaxed);
  }
  void hit(DecodingPoint p);
  // Ignores a name that is not a point (SyntaxCoverage proposes candidates).
  void hit_id(std::string_view id);
  bool reached(size_t index) const {
    return index < size_ && hits_[index].load(std::memory_order_relaxed);
  }
  std::vector<uint8_t> reached() const;  // per point of points()

 private:
  size_t size_;
  std::unique_ptr<std::atomic<uint8_t>[]> hits_;
};

namespace detail {
extern std::atomic<int> active_scopes;
void hit(DecodingPoint p);
cabac::BinObserver* context_observer(Block b);
}  // namespace detail

// Makes `r` the recorder of this thread until the scope ends (null: none).
class Scope {
 public:
  explicit Scope(Recorder* r);
  ~Scope();
  Scope(const Scope&) = delete;
  Scope& operator=(const Scope&) = delete;

 private:
  Recorder* previous_;
  bool counted_;
};

// This thread's recorder, or null.
Recorder* active();
// True when some thread records: the cheap test every mark starts with.
inline bool enabled() {
  return detail::active_scopes.load(std::memory_order_relaxed) != 0;
}
inline void cover(DecodingPoint p) {
  if (__builtin_expect(enabled(), 0)) detail::hit(p);
}
// The observer a block decoder gives its engine: `given` when there is one (a tracer), else
// the recorder's context observer for `block` when this thread records, else none.
inline cabac::BinObserver* observer_for(cabac::BinObserver* given, Block block) {
  if (given) return given;
  return __builtin_expect(enabled(), 0) ? detail::context_observer(block) : nullptr;
}

}  // namespace famc::coverage

#define FAMC_COVER(point) ::famc::coverage::cover(::famc::coverage::DecodingPoint::point)
