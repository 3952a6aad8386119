#include "codec/encoder/ld_encoder.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>

#include "codec/decoder/parallel.h"
#include "codec/entropy/binarization.h"
#include "codec/entropy/ld_side_info_coder.h"
#include "codec/entropy/vx3_coder.h"
#include "codec/ld/layered_decomposition.h"
#include "codec/syntax/visitors.h"

namespace famc::encoder {

namespace {

// Residuals and lossless values are kept well inside what a Vx3 block can carry (31
// magnitude bit-planes, int32 values).
constexpr double kMaxMagnitude = 1 << 30;
// The reference's first context initialisation value of every Vx3 stream kind.
constexpr int kFirstInit = 61;
constexpr int kModes = 5;

Status invalid(const std::string& what) {
  return Status(StatusCode::kInvalidArgument, "LD encoder: " + what);
}

// B frames between anchors lo and hi (both coded), coarsest level first: the midpoint of
// every interval of a level before the next level. With hi - lo a power of 2 this is spec
// §4.5's dyadic order.
void bisection_b_frames(int lo, int hi, std::vector<LDFrameRef>& order) {
  std::vector<std::pair<int, int>> level{{lo, hi}}, next;
  while (!level.empty()) {
    next.clear();
    for (const auto& [a, b] : level) {
      if (b - a < 2) continue;
      const int m = a + (b - a) / 2;
      order.push_back({m, 2, a, b});
      next.emplace_back(a, m);
      next.emplace_back(m, b);
    }
    level.swap(next);
  }
}

// Spec §4.5 with anchors every `group` frames and an I frame at every multiple of `period`
// (0: none but the first). The I test is the intended one, (LD_P+1)*(LD_B+1), not the
// reference's precedence slip. The frames after the last anchor: P frames from the previous
// frame, as the reference encoder codes them, or (`close_tail`) a P anchor on the last frame
// and B frames between.
std::vector<LDFrameRef> coding_order(int frames, int64_t period, int group, bool close_tail) {
  std::vector<LDFrameRef> order;
  int last_anchor = 0;
  for (int64_t a64 = 0; a64 < frames; a64 += group) {
    const int a = static_cast<int>(a64);
    last_anchor = a;
    if (a == 0 || (period > 0 && a % period == 0))
      order.push_back({a, 0, 0, 0});
    else
      order.push_back({a, 1, a - group, 0});
    if (a > 0) bisection_b_frames(a - group, a, order);
  }
  if (close_tail && frames - 1 > last_anchor + 1) {
    order.push_back({frames - 1, 1, last_anchor, 0});
    bisection_b_frames(last_anchor, frames - 1, order);
    return order;
  }
  for (int d = last_anchor + 1; d < frames; ++d) order.push_back({d, 1, d - 1, 0});
  return order;
}

// The headers of `order`; false when an offset does not fit its field (i8 display offset,
// 7-bit reference offsets in decoding order).
bool frame_headers(const std::vector<LDFrameRef>& order, std::vector<syntax::LDFrame>& out) {
  std::vector<int> coded_at(order.size(), -1);
  out.assign(order.size(), syntax::LDFrame());
  int previous = 0;
  for (size_t j = 0; j < order.size(); ++j) {
    const LDFrameRef& r = order[j];
    syntax::LDFrame& f = out[j];
    const int offset = r.display - previous;
    if (offset < -128 || offset > 127) return false;
    f.frameNumberOffsetDis = static_cast<int8_t>(offset);
    f.frameType = static_cast<uint8_t>(r.type);
    const int refs[2] = {r.r0, r.r1};
    uint8_t* fields[2] = {&f.refFrameNumberOffsetDec0, &f.refFrameNumberOffsetDec1};
    for (int k = 0; k < r.type && k < 2; ++k) {
      const int at = coded_at[static_cast<size_t>(refs[k])];
      if (at < 0) return false;  // cannot happen with coding_order; keeps the check local
      const int back = static_cast<int>(j) - at;
      if (back < 1 || back > 127) return false;
      *fields[k] = static_cast<uint8_t>(back);
    }
    coded_at[static_cast<size_t>(r.display)] = static_cast<int>(j);
    previous = r.display;
  }
  return true;
}

bool has_pred_bits(int mode) {
  return mode == 3 || mode == 4;
}

// The predictors a prediction mode uses (LDPredictor bits): modes 3 and 4 choose per vertex
// between the linear one and the non-linear or delta one.
unsigned predictors_of(int mode) {
  static const unsigned kUsed[kModes] = {kLDDelta, kLDLinear, kLDNonLinear,
                                         kLDLinear | kLDNonLinear, kLDLinear | kLDDelta};
  return kUsed[mode];
}

// One attribute's coding of one frame under one prediction mode.
struct Candidate {
  std::vector<std::vector<int32_t>> r;     // per coded layer, 3 per vertex in layer order
  std::vector<std::vector<uint8_t>> bits;  // per coded layer, modes 3 and 4 only
  std::vector<Vec3d> frame;                // the frame's reconstruction, every vertex
};

// The closed prediction loop of one attribute: `rec` holds what the decoder has
// reconstructed so far, frames being filled in coding order exactly as it does.
class AttributeCoder {
 public:
  AttributeCoder(const std::vector<Vec3d>& signal, double step, bool lossless,
                 const LayeredDecomposition& d, size_t coded_layers, int frames, size_t vertices)
      : signal_(signal), step_(step), lossless_(lossless), d_(d), coded_layers_(coded_layers) {
    rec_.frames = frames;
    rec_.vertices = vertices;
    rec_.values.assign(static_cast<size_t>(frames) * vertices, Vec3d{0, 0, 0});
  }

  // prepare will be called for the frames of `order` in turn: what they take from each
  // reference frame is computed once (LDFramePredictor::keep_references).
  void keep_references(const std::vector<LDFrameRef>& order) { predictor_.keep_references(order); }

  // The next frame of the coding order: what its predictions take from its references, for
  // the predictors in `wanted` (LDPredictor bits).
  void prepare(const LDFrameRef& fr, unsigned wanted) {
    fr_ = fr;
    predictor_.prepare(rec_, d_, coded_layers_, fr, wanted);
  }

  // The prepared frame coded with `mode`, into `c` (whose buffers are reused).
  Status code(int mode, Candidate& c) const {
    const size_t V = rec_.vertices, base = static_cast<size_t>(fr_.display) * V;
    // Before the decoder reaches a frame all its values are 0, and a vertex can appear in its
    // own 'from' list (degenerate faces): every trial starts from that state.
    c.frame.assign(V, Vec3d{0, 0, 0});
    c.r.resize(coded_layers_);
    c.bits.resize(coded_layers_);
    const bool choose = has_pred_bits(mode);
    const unsigned wanted = predictors_of(mode);
    // Modes 3 and 4: per vertex, the linear predictor or this one, whichever leaves the
    // smaller residual (linear on a tie).
    const int other = ld_vertex_predictor(mode, false);
    size_t k = 0;
    for (size_t l = 0; l < coded_layers_; ++l) {
      const LDLayer& layer = d_.layers[l];
      const size_t n = layer.vertices.size();
      c.r[l].resize(3 * n);
      c.bits[l].resize(choose ? n : 0);
      for (size_t i = 0; i < n; ++i, ++k) {
        const size_t to = static_cast<size_t>(layer.vertices[i]);
        const Vec3d& x = signal_[base + to];
        int32_t* q = &c.r[l][3 * i];
        Vec3d p[3];
        predictor_.predict(k, wanted, c.frame.data(), p);
        const Vec3d* pred = nullptr;  // p[mode] only for modes 0-2 (3 and 4 choose per vertex)
        if (choose) {
          std::array<int32_t, 3> q1{}, q0{};
          FAMC_TRY(quantise(x, p[1], q1.data()));
          FAMC_TRY(quantise(x, p[other], q0.data()));
          const bool linear = cost(q1) <= cost(q0);
          c.bits[l][i] = linear ? 1 : 0;
          pred = linear ? &p[1] : &p[other];
          std::copy(linear ? q1.begin() : q0.begin(), linear ? q1.end() : q0.end(), q);
        } else {
          pred = &p[mode];
          FAMC_TRY(quantise(x, *pred, q));
        }
        c.frame[to] = ld_reconstruct(*pred, q, step_, lossless_);
      }
    }
    return Status();
  }

  void commit(const Candidate& c) {
    std::copy(c.frame.begin(), c.frame.end(),
              rec_.values.begin() +
                  static_cast<ptrdiff_t>(static_cast<size_t>(fr_.display) * rec_.vertices));
  }

  LDSignal& reconstruction() { return rec_; }

 private:
  Status quantise(const Vec3d& x, const Vec3d& pred, int32_t q[3]) const {
    for (size_t c = 0; c < 3; ++c) {
      const double v =
          lossless_ ? x[c] - ld_round(pred[c]) : std::floor((x[c] - pred[c]) / step_ + 0.5);
      if (!(std::fabs(v) <= kMaxMagnitude))
        return invalid("a residual of " + std::to_string(v) +
                       " steps does not fit a Vx3 block (is the step too small?)");
      q[c] = static_cast<int32_t>(v);
    }
    return Status();
  }

  static int64_t cost(const std::array<int32_t, 3>& q) {
    return std::abs(int64_t{q[0]}) + std::abs(int64_t{q[1]}) + std::abs(int64_t{q[2]});
  }

  const std::vector<Vec3d>& signal_;
  double step_;
  bool lossless_;
  const LayeredDecomposition& d_;
  size_t coded_layers_;
  LDSignal rec_;
  LDFrameRef fr_;
  LDFramePredictor predictor_;
};

// The context initialisation values the next stream of each kind starts from: like the
// reference encoder, each stream carries on from the final state of the previous stream of the
// same kind, across attributes, layers and frames (starting afresh in every segment).
struct InitChains {
  int sig = kFirstInit, abs = kFirstInit, bits = kFirstInit;
};

// The context initialisation value whose probability is closest to that of the first bins
// of a stream (the context adapts after that): what the next stream should start from.
constexpr size_t kMatchedBins = 48;
int init_for(const std::vector<uint8_t>& bins) {
  const size_t n = std::min(bins.size(), kMatchedBins);
  if (n == 0) return kFirstInit;
  double ones = 0.5;
  for (size_t i = 0; i < n; ++i) ones += bins[i];
  const double p1 = ones / (static_cast<double>(n) + 1.0);
  const bool mps = p1 >= 0.5;
  const double lps = mps ? 1 - p1 : p1;
  // p_LPS(state) = 0.5 * alpha^state, alpha = (0.01875 / 0.5)^(1/63) (H.264 9.3.1.1).
  const double alpha = std::pow(0.01875 / 0.5, 1.0 / 63.0);
  const int state =
      std::clamp(static_cast<int>(std::lround(std::log(lps / 0.5) / std::log(alpha))), 0, 62);
  return mps ? state + 64 : 63 - state;
}

// The initialisation values of one Vx3 block's streams.
struct BlockInits {
  int sig = kFirstInit, abs = kFirstInit, bits = kFirstInit;
};

// The values matched to the block's first bins of each stream (init_for).
BlockInits matched_inits(const std::vector<int32_t>& r, const std::vector<uint8_t>* pred_bits,
                         const InitChains& chains) {
  std::vector<uint8_t> sig_bins, abs_bins;
  uint32_t top = 0;
  for (int32_t x : r) {
    if (sig_bins.size() < kMatchedBins) sig_bins.push_back(x != 0);
    top = std::max(top, static_cast<uint32_t>(std::abs(x)));
  }
  for (int bp = top > 1 ? cabac::binary_bits(top - 1) - 1 : -1;
       bp >= 0 && abs_bins.size() < kMatchedBins; --bp)
    for (int32_t x : r)
      if (x) {
        abs_bins.push_back(
            static_cast<uint8_t>(((static_cast<uint32_t>(std::abs(x)) - 1) >> bp) & 1));
        if (abs_bins.size() == kMatchedBins) break;
      }
  return {init_for(sig_bins), init_for(abs_bins), pred_bits ? init_for(*pred_bits) : chains.bits};
}

// One frame buffer: for each coded layer, a Vx3 block per animated attribute. With
// `best_inits`, each stream starts from the initialisation value (the chained one, or one
// matched to the stream's first bins) that makes it smallest: the values are transmitted.
// The chains advance as the streams are coded. The buffer is coded into `buffer` unless
// `sized_only`, which gives one of the right size (zeros) for what only needs the sizes; the
// bytes are returned either way.
StatusOr<size_t> write_frame_buffer(const std::array<const Candidate*, 3>& cand,
                                    const std::array<int, 3>& mode,
                                    const std::vector<size_t>& layer_sizes, InitChains& chains,
                                    std::vector<uint8_t>* buffer, bool best_inits,
                                    bool sized_only) {
  if (buffer) buffer->clear();
  std::vector<uint8_t> unused;
  syntax_rt::SyntaxWriter writer(buffer ? *buffer : unused);
  syntax_rt::SyntaxSizer sizer;
  for (size_t l = 0; l < layer_sizes.size(); ++l) {
    syntax::LDLayerBuffer layer;
    syntax::Vx3Block* blocks[3] = {&layer.coord, &layer.normal, &layer.color};
    for (size_t a = 0; a < 3; ++a) {
      if (!cand[a]) continue;
      const bool bits = has_pred_bits(mode[a]);
      const std::vector<int32_t>& r = cand[a]->r[l];
      const std::vector<uint8_t>* pred_bits = bits ? &cand[a]->bits[l] : nullptr;
      BlockInits init{chains.sig, chains.abs, chains.bits};
      cabac::Vx3Sizes sizes = cabac::vx3_sizes(r, init.sig, init.abs, pred_bits, init.bits, true);
      if (best_inits) {
        // The three streams depend each on its own value only: pick them independently.
        const BlockInits matched = matched_inits(r, pred_bits, chains);
        const cabac::Vx3Sizes s1 =
            cabac::vx3_sizes(r, matched.sig, matched.abs, pred_bits, matched.bits, true);
        if (s1.sig_map_and_signs < sizes.sig_map_and_signs) {
          init.sig = matched.sig;
          sizes.sig_map_and_signs = s1.sig_map_and_signs;
          sizes.sig_final_init = s1.sig_final_init;
        }
        if (s1.abs_values < sizes.abs_values) {
          init.abs = matched.abs;
          sizes.abs_values = s1.abs_values;
          sizes.abs_final_init = s1.abs_final_init;
        }
        if (bits && s1.pred_bits < sizes.pred_bits) {
          init.bits = matched.bits;
          sizes.pred_bits = s1.pred_bits;
          sizes.pred_final_init = s1.pred_final_init;
        }
      }
      syntax::Vx3Block& b = *blocks[a];
      b.sigMapInitProb = static_cast<uint8_t>(init.sig);
      b.absInitProb = static_cast<uint8_t>(init.abs);
      b.numberOfAbsValuesBitPlanes = static_cast<uint8_t>(sizes.number_of_abs_values_bit_planes);
      if (bits) b.bitsInitProb = static_cast<uint8_t>(init.bits);
      if (sized_only) {
        b.sigMapAndSigns.assign(sizes.sig_map_and_signs, 0);
        b.absValuesMinusOne.assign(sizes.abs_values, 0);
        if (bits) b.predBits.assign(sizes.pred_bits, 0);
      } else {
        cabac::Vx3Streams s = cabac::encode_vx3(r, init.sig, init.abs, pred_bits, init.bits, true);
        b.sigMapAndSigns = std::move(s.sig_map_and_signs);
        b.absValuesMinusOne = std::move(s.abs_values);
        if (bits) b.predBits = std::move(s.pred_bits);
      }
      chains.sig = sizes.sig_final_init;
      chains.abs = sizes.abs_final_init;
      if (bits) chains.bits = sizes.pred_final_init;
    }
    const int64_t n = static_cast<int64_t>(layer_sizes[l]);
    const bool has[3] = {cand[0] != nullptr, cand[1] != nullptr, cand[2] != nullptr};
    const bool pb[3] = {has_pred_bits(mode[0]), has_pred_bits(mode[1]), has_pred_bits(mode[2])};
    if (buffer)
      FAMC_TRY(syntax::visit(writer, layer, n, has[0], has[1], has[2], pb[0], pb[1], pb[2]));
    else
      FAMC_TRY(syntax::visit(sizer, layer, n, has[0], has[1], has[2], pb[0], pb[1], pb[2]));
  }
  return buffer ? buffer->size() : sizer.bytes();
}

// produce(j, item) for j = 0, 1, ... on this thread and consume(j, item) in the same order on
// a second one, each item consumed once produced (and then freed); in sequence when no
// thread can be had. The first failure of either stops both and is returned.
template <class Item>
Status pipelined(size_t n, const std::function<Status(size_t, Item&)>& produce,
                 const std::function<Status(size_t, const Item&)>& consume) {
  std::vector<Item> items(n);
  std::mutex mu;
  std::condition_variable cv;
  size_t ready = 0;
  bool stop = false;
  Status consumed;
  auto consumer = [&] {
    for (size_t j = 0; j < n; ++j) {
      {
        std::unique_lock<std::mutex> lock(mu);
        cv.wait(lock, [&] { return ready > j || stop; });
        if (ready <= j) return;
      }
      Status st = consume(j, items[j]);
      items[j] = Item();
      if (!st.ok()) {
        const std::lock_guard<std::mutex> lock(mu);
        consumed = st;
        stop = true;
        return;
      }
    }
  };
  std::thread thread;
  try {
    thread = std::thread(consumer);
  } catch (const std::system_error&) {
    for (size_t j = 0; j < n; ++j) {
      FAMC_TRY(produce(j, items[j]));
      FAMC_TRY(consume(j, items[j]));
      items[j] = Item();
    }
    return Status();
  }
  Status produced;
  for (size_t j = 0; j < n; ++j) {
    produced = produce(j, items[j]);
    const std::lock_guard<std::mutex> lock(mu);
    if (!produced.ok() || stop) {
      stop = true;
      break;
    }
    ready = j + 1;
    cv.notify_one();
  }
  {
    const std::lock_guard<std::mutex> lock(mu);
    if (!produced.ok()) stop = true;
  }
  cv.notify_one();
  thread.join();
  FAMC_TRY(produced);
  return consumed;
}

// The frames of a segment coded with prediction mode `pred` throughout, or with -1 the mode
// of each frame and attribute that gives the fewest bytes for that frame. `sized_only`: the
// frame buffers are zeros of the right sizes (for comparing codings).
struct CodedFrames {
  std::vector<syntax::LDFrame> frames;
  std::array<LDSignal, 3> rec;
  size_t bytes = 0;                     // of the frame buffers
  std::array<size_t, kModes> chosen{};  // frames x attributes coded with each mode
};

StatusOr<CodedFrames> code_frames(std::vector<syntax::LDFrame> headers,
                                  const LDAttributeInput in[3], bool lossless,
                                  const LayeredDecomposition& d,
                                  const std::vector<size_t>& layer_sizes, int frames, size_t V,
                                  int pred, bool sized_only, int threads) {
  std::array<std::unique_ptr<AttributeCoder>, 3> coder;
  for (size_t a = 0; a < 3; ++a)
    if (in[a].values)
      coder[a] = std::make_unique<AttributeCoder>(*in[a].values, in[a].step, lossless, d,
                                                  layer_sizes.size(), frames, V);

  CodedFrames out;
  InitChains chains;
  const std::vector<LDFrameRef> refs = ld_frame_refs(headers);
  for (size_t a = 0; a < 3; ++a)
    if (coder[a]) coder[a]->keep_references(refs);
  // Every candidate mode of every attribute, each from the same decoder state (the buffers
  // serve every frame). They are independent: coded, and sized, side by side on `threads`.
  std::array<std::vector<Candidate>, 3> cand;
  std::vector<std::pair<size_t, int>> tasks;  // (attribute, mode)
  for (size_t a = 0; a < 3; ++a) {
    if (!coder[a]) continue;
    cand[a].resize(kModes);
    for (int m = pred >= 0 ? pred : 0; m < (pred >= 0 ? pred + 1 : kModes); ++m)
      tasks.emplace_back(a, m);
  }
  // Frame j's buffer with these candidates and modes; the chains advance.
  auto write = [&](size_t j, const std::array<int, 3>& mode,
                   const std::array<const Candidate*, 3>& c) -> Status {
    syntax::LDFrame& h = headers[j];
    FAMC_ASSIGN_OR_RETURN(size_t bytes, write_frame_buffer(c, mode, layer_sizes, chains, &h.buffer,
                                                           true, sized_only));
    h.bufSize = static_cast<uint32_t>(bytes);
    out.bytes += bytes;
    h.coordPredMode = static_cast<uint8_t>(mode[0]);
    h.normalPredMode = static_cast<uint8_t>(mode[1]);
    h.colorPredMode = static_cast<uint8_t>(mode[2]);
    for (size_t a = 0; a < 3; ++a)
      if (coder[a]) ++out.chosen[static_cast<size_t>(mode[a])];
    return Status();
  };
  const bool pipeline = pred >= 0 && threads > 1;
  if (pipeline) {
    // One mode: a frame's predictions need its references' reconstruction only, not their
    // buffers (which carry the context chains from frame to frame). The buffers are written on
    // a second thread while the predictions go on.
    Status st = pipelined<std::array<Candidate, 3>>(
        headers.size(),
        [&](size_t j, std::array<Candidate, 3>& c) -> Status {
          for (size_t a = 0; a < 3; ++a) {
            if (!coder[a]) continue;
            coder[a]->prepare(refs[j], predictors_of(pred));
            FAMC_TRY(coder[a]->code(pred, c[a]));
            coder[a]->commit(c[a]);
            c[a].frame = {};  // committed: the buffer needs the residuals only
          }
          return Status();
        },
        [&](size_t j, const std::array<Candidate, 3>& c) {
          std::array<const Candidate*, 3> p{nullptr, nullptr, nullptr};
          std::array<int, 3> mode{0, 0, 0};  // 0 where not animated, as the other path
          for (size_t a = 0; a < 3; ++a)
            if (coder[a]) {
              p[a] = &c[a];
              mode[a] = pred;
            }
          return write(j, mode, p);
        });
    if (!st.ok()) return st;
  }
  std::vector<Status> coded(tasks.size());
  std::vector<StatusOr<size_t>> sizes(kModes, Status());
  for (size_t j = 0; !pipeline && j < headers.size(); ++j) {
    std::array<int, 3> mode{0, 0, 0};
    for (size_t a = 0; a < 3; ++a) {
      if (!coder[a]) continue;
      mode[a] = pred >= 0 ? pred : 1;
      coder[a]->prepare(refs[j],
                        pred >= 0 ? predictors_of(pred) : kLDDelta | kLDLinear | kLDNonLinear);
    }
    auto chosen = [&](const std::array<int, 3>& m) {
      std::array<const Candidate*, 3> c{nullptr, nullptr, nullptr};
      for (size_t a = 0; a < 3; ++a)
        if (coder[a]) c[a] = &cand[a][static_cast<size_t>(m[a])];
      return c;
    };
    // The size of attribute a's buffer with mode m, the others' modes as in `mode`.
    auto size_mode = [&](size_t a, size_t m) {
      std::array<int, 3> trial = mode;
      trial[a] = static_cast<int>(m);
      InitChains ch = chains;
      sizes[m] = write_frame_buffer(chosen(trial), trial, layer_sizes, ch, nullptr, false, true);
    };
    // With one attribute to choose for (the usual case: coordinates only), each mode's
    // candidate is sized where it is coded: one wait for the threads a frame, not two.
    const bool size_where_coded = pred < 0 && tasks.size() == static_cast<size_t>(kModes);
    decoder::parallel_for(tasks.size(), threads, 1, [&](size_t t0, size_t t1) {
      for (size_t t = t0; t < t1; ++t) {
        const auto [a, m] = tasks[t];
        coded[t] = coder[a]->code(m, cand[a][static_cast<size_t>(m)]);
        if (size_where_coded && coded[t].ok()) size_mode(a, static_cast<size_t>(m));
      }
    });
    for (const Status& st : coded) FAMC_TRY(st);
    if (pred < 0) {
      // The exact size of the frame buffer decides, one attribute at a time with the others
      // fixed (the attributes share the context chains, so their choices interact a little).
      for (size_t a = 0; a < 3; ++a) {
        if (!coder[a]) continue;
        if (!size_where_coded)
          decoder::parallel_for(kModes, threads, 1, [&](size_t m0, size_t m1) {
            for (size_t m = m0; m < m1; ++m) size_mode(a, m);
          });
        size_t best_bytes = SIZE_MAX;
        int best = mode[a];
        for (int m = 0; m < kModes; ++m) {
          FAMC_ASSIGN_OR_RETURN(size_t bytes, sizes[static_cast<size_t>(m)]);
          if (bytes < best_bytes) {
            best_bytes = bytes;
            best = m;
          }
        }
        mode[a] = best;
      }
    }
    FAMC_TRY(write(j, mode, chosen(mode)));
    const auto c = chosen(mode);
    for (size_t a = 0; a < 3; ++a)
      if (coder[a]) coder[a]->commit(*c[a]);
  }
  out.frames = std::move(headers);
  for (size_t a = 0; a < 3; ++a)
    if (coder[a]) out.rec[a] = std::move(coder[a]->reconstruction());
  return out;
}

Status check_input(const LDAttributeInput& in, const char* name, int frames, size_t V,
                   bool lossless) {
  if (!in.values) return Status();
  if (in.values->size() != static_cast<size_t>(frames) * V)
    return invalid(std::string(name) + ": " + std::to_string(in.values->size()) +
                   " values, expected " + std::to_string(frames) + " frames x " +
                   std::to_string(V) + " vertices");
  if (!lossless && !(in.step > 0 && std::isfinite(in.step)))
    return invalid(std::string(name) + ": the quantisation step must be positive");
  for (const Vec3d& x : *in.values)
    for (double c : x) {
      if (!std::isfinite(c) || (lossless && std::fabs(c) > kMaxMagnitude))
        return invalid(std::string(name) + ": value " + std::to_string(c) + " out of range");
      if (lossless && c != std::floor(c))
        return invalid(std::string(name) + ": lossless coding needs integer values, not " +
                       std::to_string(c));
    }
  return Status();
}

}  // namespace

StatusOr<std::vector<syntax::LDFrame>> ld_frame_order(int frames, int periodic_i, int b_frames,
                                                      bool close_tail) {
  if (frames < 1) return invalid("an LD segment needs at least one frame");
  if (periodic_i < -1) return invalid("LD_P must be -1 or more");
  if (b_frames < 0 || (b_frames & (b_frames + 1)) != 0)
    return invalid("LD_B + 1 must be a power of 2, not " + std::to_string(b_frames + 1));
  const int64_t period = periodic_i >= 0 ? (int64_t{periodic_i} + 1) * (int64_t{b_frames} + 1) : 0;
  std::vector<syntax::LDFrame> headers;
  // Halving the group keeps every I frame an anchor: the period stays a multiple of it.
  for (int group = b_frames + 1; group >= 1; group /= 2)
    if (frame_headers(coding_order(frames, period, group, close_tail), headers)) return headers;
  return invalid("no frame order fits the frame headers");  // unreachable: LD_B 0 always fits
}

StatusOr<LDPlan> plan_ld_segment(const StaticMesh& mesh, int frames, const LDEncodeOptions& o,
                                 const SharedDecomposition& previous,
                                 const SharedDecomposition& known) {
  LDPlan plan;
  FAMC_ASSIGN_OR_RETURN(plan.headers,
                        ld_frame_order(frames, o.periodic_i, o.b_frames, o.close_tail));
  syntax::LDSegment& ld = plan.ld;
  if (o.reuse_previous) {
    if (!previous) return invalid("there is no previous decomposition to reuse");
    ld.numberOfDecomposedLayers = static_cast<uint32_t>(previous->layers.size());
  } else {
    if (o.layers < 1 || o.layers > kMaxDecomposedLayers)
      return invalid("LD_L must be 1..16, not " + std::to_string(o.layers));
    ld.newLayeredDecompositionNeeded = 1;
    ld.numberOfDecomposedLayers = static_cast<uint32_t>(o.layers);
    // With one layer the decoder derives the base layer whatever is sent: send nothing.
    if (o.transmit && o.layers > 1) {
      FAMC_ASSIGN_OR_RETURN(TransmittedDecomposition t,
                            o.patch_cost ? choose_transmitted_decomposition(
                                               mesh, o.layers, o.patch_cost, o.patch_fraction)
                                         : derive_transmitted_decomposition(mesh, o.layers));
      ld.layeredDecompositionIsEncoded = 1;
      ld.compressedPartitionBuffer = cabac::encode_vertex_layers(t.vertexLayer, o.layers);
      ld.simplificationModeBuffer = cabac::encode_simplification_modes(t.modesPerLayer);
      ld.compressedPartitionBufferSize = static_cast<uint32_t>(ld.compressedPartitionBuffer.size());
      ld.simplificationModeBufferSize = static_cast<uint32_t>(ld.simplificationModeBuffer.size());
    }
  }
  // The decoder's own path to the decomposition (transmitted buffers decoded and replayed),
  // so that both sides predict from the same neighbours.
  if (known) {
    plan.decomposition = known;
  } else {
    FAMC_ASSIGN_OR_RETURN(plan.decomposition, ld_segment_decomposition(ld, mesh, previous));
  }
  const size_t L = plan.decomposition->layers.size();
  if (o.coded_layers == 0 || o.coded_layers < -1 || o.coded_layers > static_cast<int>(L))
    return invalid("LD_l must be 1.." + std::to_string(L) + " or -1, not " +
                   std::to_string(o.coded_layers));
  plan.coded_layers = o.coded_layers < 0 ? L : static_cast<size_t>(o.coded_layers);
  ld.numberOfEncodedLayers = static_cast<uint32_t>(plan.coded_layers);
  return plan;
}

std::vector<LDFrameRef> ld_frame_refs(const std::vector<syntax::LDFrame>& headers) {
  std::vector<LDFrameRef> refs(headers.size());
  for (size_t j = 0; j < headers.size(); ++j) {
    const syntax::LDFrame& h = headers[j];
    LDFrameRef& r = refs[j];
    r.display = (j ? refs[j - 1].display : 0) + h.frameNumberOffsetDis;
    r.type = h.frameType;
    if (h.frameType >= 1) r.r0 = refs[j - h.refFrameNumberOffsetDec0].display;
    if (h.frameType == 2) r.r1 = refs[j - h.refFrameNumberOffsetDec1].display;
  }
  return refs;
}

StatusOr<LDEncoded> encode_ld_segment(const StaticMesh& mesh, int frames,
                                      const LDAttributeInput in[3], const LDEncodeOptions& o,
                                      const SharedDecomposition& previous) {
  FAMC_ASSIGN_OR_RETURN(LDPlan plan, plan_ld_segment(mesh, frames, o, previous));
  return encode_ld_segment(mesh, frames, in, o, std::move(plan));
}

StatusOr<LDEncoded> encode_ld_segment(const StaticMesh& mesh, int frames,
                                      const LDAttributeInput in[3], const LDEncodeOptions& o,
                                      LDPlan plan) {
  const size_t V = mesh.num_vertices();
  if (o.pred < -1 || o.pred >= kModes) return invalid("LD_Pred must be -1..4");
  const char* names[3] = {"coords", "normals", "colours"};
  for (size_t a = 0; a < 3; ++a) FAMC_TRY(check_input(in[a], names[a], frames, V, o.lossless));
  std::vector<syntax::LDFrame> headers = std::move(plan.headers);
  LDEncoded out;
  syntax::LDSegment& ld = out.ld;
  ld = std::move(plan.ld);
  out.decomposition = plan.decomposition;
  const LayeredDecomposition& d = *out.decomposition;
  ld.coordsQuantizationStep = in[0].values ? in[0].step : 0;
  ld.normalsQuantizationStep = in[1].values ? in[1].step : 0;
  ld.colorsQuantizationStep = in[2].values ? in[2].step : 0;
  std::vector<size_t> layer_sizes = ld_layer_sizes(d);
  layer_sizes.resize(plan.coded_layers);

  // The choice frame by frame is greedy: in the lossy loop a mode also changes what later
  // frames predict from. Coding the segment with fixed modes as well, and keeping the
  // smallest, makes the automatic choice never worse than they are (LDEncodeOptions).
  std::vector<int> fixed;
  StatusOr<CodedFrames> greedy = code_frames(headers, in, o.lossless, d, layer_sizes, frames, V,
                                             o.pred, o.sized_only, std::max(1, o.threads));
  if (!greedy.ok()) return greedy.status();
  if (o.pred < 0 && o.fixed_mode_passes) {
    size_t total = 0;
    for (size_t n : greedy->chosen) total += n;
    for (int m = 0; m < kModes; ++m)
      if (o.every_fixed_mode || 2 * greedy->chosen[static_cast<size_t>(m)] > total)
        fixed.push_back(m);
  }
  // The fixed-mode passes are independent: side by side, the smallest (the earliest of
  // equals) kept whatever ran where; a lone pass (mode 2's) has the threads to itself.
  std::vector<StatusOr<CodedFrames>> passes(fixed.size(), Status());
  decoder::parallel_for(fixed.size(), std::max(1, o.threads), 1, [&](size_t p0, size_t p1) {
    for (size_t p = p0; p < p1; ++p)
      passes[p] = code_frames(headers, in, o.lossless, d, layer_sizes, frames, V, fixed[p],
                              o.sized_only, fixed.size() == 1 ? std::max(1, o.threads) : 1);
  });
  StatusOr<CodedFrames>* won = &greedy;
  for (StatusOr<CodedFrames>& p : passes) {
    if (!p.ok()) return p.status();
    if (p->bytes < (*won)->bytes) won = &p;
  }
  CodedFrames best = std::move(**won);
  ld.frame = std::move(best.frames);
  LDSignal* rec[3] = {&out.coord, &out.normal, &out.color};
  for (size_t a = 0; a < 3; ++a)
    if (in[a].values) *rec[a] = std::move(best.rec[a]);
  return out;
}

}  // namespace famc::encoder
