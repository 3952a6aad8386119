#include "codec/entropy/vx3_coder.h"

#include <algorithm>
#include <cstdlib>
#include <string>
#include <type_traits>
#include <vector>

#include "codec/coverage/coverage.h"
#include "codec/entropy/binarization.h"
#include "codec/entropy/block_status.h"
#include "codec/entropy/cabac_encoder.h"
#include "codec/validate/rules.h"

namespace famc::cabac {

namespace {
// The arguments come from the table, which bounds the initialisation values (max 127) and the
// bit-planes (max 31), and from the decomposition's layer sizes: not checks a stream can fail
// (syntax.range has rejected it first).
Status bad_init(int64_t init) {
  return Status(StatusCode::kInvalidStream,
                "context initialisation value " + std::to_string(init) + " is not in [0, 127]");
}
}  // namespace

StatusOr<size_t> Vx3Decoder::decode_sig_map_and_signs(const uint8_t* data, size_t avail,
                                                      int64_t values, int64_t init) {
  if (init < 0 || init > 127) return bad_init(init);
  if (values < 0 || values > (int64_t{1} << 28))
    return Status(StatusCode::kInvalidStream,
                  std::to_string(values) + " values in a spatial layer");
  const size_t n = static_cast<size_t>(values) * 3;
  values_ = n;
  r_.assign(n, 0);
  significant_.resize(n);
  pred_.clear();
  Decoder d(data, avail);
  d.set_observer(coverage::observer_for(observer_, coverage::Block::kVx3SigMap));
  Context ctx = Context::from_init(static_cast<int>(init));
  d.name_context(ctx, "vx3");
  const size_t count = with_bins(d, ctx, [&](auto& bins, Context& c) {
    int32_t* r = r_.data();
    uint32_t* significant = significant_.data();
    size_t k = 0;
    for (size_t i = 0; i < n; ++i) {
      const int bin = bins.decision(c);
      significant[k] = static_cast<uint32_t>(i);  // kept when significant
      k += static_cast<size_t>(bin);
      r[i] = bin;
      if ((i & 1023) == 0 && bins.overrun()) break;
    }
    for (size_t j = 0; j < k; ++j) r[significant[j]] = 1 - 2 * bins.bypass();
    return k;
  });
  significant_.resize(count);
  if (coverage::enabled()) {  // after the loops: nothing on the decoding path when off
    if (significant_.empty()) FAMC_COVER(kVx3AllZero);
    for (uint32_t i : significant_)
      if (r_[i] < 0) FAMC_COVER(kVx3Negative);
  }
  return finish_unsized(d, avail);
}

StatusOr<size_t> Vx3Decoder::decode_abs_values(const uint8_t* data, size_t avail, int64_t init,
                                               int64_t planes) {
  if (init < 0 || init > 127) return bad_init(init);
  if (planes < 0 || planes > 31)
    return Status(StatusCode::kInvalidStream, std::to_string(planes) + " magnitude bit-planes");
  Decoder d(data, avail);
  d.set_observer(coverage::observer_for(observer_, coverage::Block::kVx3Magnitudes));
  Context ctx = Context::from_init(static_cast<int>(init));
  d.name_context(ctx, "vx3");
  std::vector<uint32_t> mag(significant_.size(), 0);
  with_bins(d, ctx, [&](auto& bins, Context& c) {
    uint32_t* m = mag.data();
    const size_t count = mag.size();
    for (int64_t bp = planes - 1; bp >= 0 && !bins.overrun(); --bp)
      for (size_t i = 0; i < count; ++i) {
        m[i] |= static_cast<uint32_t>(bins.decision(c)) << bp;
        if ((i & 1023) == 0 && bins.overrun()) break;
      }
    return 0;
  });
  if (coverage::enabled() && std::any_of(mag.begin(), mag.end(), [](uint32_t m) { return m; }))
    FAMC_COVER(kVx3Magnitudes);
  for (size_t i = 0; i < mag.size(); ++i) {
    if (mag[i] > static_cast<uint32_t>(INT32_MAX - 1))
      return rule_error(rule::kVx3Magnitude, "a residual magnitude does not fit in 31 bits");
    int32_t& r = r_[significant_[i]];
    r = r < 0 ? -static_cast<int32_t>(mag[i] + 1) : static_cast<int32_t>(mag[i] + 1);
  }
  return finish_unsized(d, avail);
}

StatusOr<size_t> Vx3Decoder::decode_pred_bits(const uint8_t* data, size_t avail, int64_t vertices,
                                              int64_t init) {
  if (init < 0 || init > 127) return bad_init(init);
  // The table gives the predictor bits the residuals' nValues: not a check a stream can fail.
  if (vertices < 0 || static_cast<size_t>(vertices) * 3 != values_)
    return Status(StatusCode::kInvalidStream, "predictor bits for " + std::to_string(vertices) +
                                                  " vertices after residuals of " +
                                                  std::to_string(values_ / 3));
  Decoder d(data, avail);
  d.set_observer(coverage::observer_for(observer_, coverage::Block::kVx3PredBits));
  Context ctx = Context::from_init(static_cast<int>(init));
  d.name_context(ctx, "vx3");
  pred_.assign(static_cast<size_t>(vertices), 0);
  with_bins(d, ctx, [&](auto& bins, Context& c) {
    uint8_t* p = pred_.data();
    const size_t count = pred_.size();
    for (size_t i = 0; i < count; ++i) {
      p[i] = static_cast<uint8_t>(bins.decision(c));
      if ((i & 1023) == 0 && bins.overrun()) break;
    }
    return 0;
  });
  return finish_unsized(d, avail);
}

namespace {

// The three streams of a Vx3 block on any engine with Encoder's interface (Encoder codes,
// SizeCounter sizes); returns the bit-planes coded and leaves each stream's final context
// state in the `*_final` arguments.
template <class Engine>
int code_vx3(const std::vector<int32_t>& residuals, int sig_init, int abs_init,
             const std::vector<uint8_t>* pred_bits, int pred_init, bool fewest_planes, Engine& sig,
             Engine& abs, Engine& pred, int finals[3]) {
  // |r| - 1 of the significant values, in coding order (the buffer kept between calls).
  thread_local std::vector<uint32_t> magnitudes;
  magnitudes.clear();
  uint32_t max_abs = 0;
  {
    Context ctx = Context::from_init(sig_init);
    for (int32_t r : residuals) {
      sig.decision(ctx, r != 0);
      if (r) {
        const uint32_t a = static_cast<uint32_t>(std::abs(r));
        magnitudes.push_back(a - 1);
        if (a > max_abs) max_abs = a;
      }
    }
    if constexpr (std::is_same_v<Engine, SizeCounter>) {
      sig.bypass_bins(magnitudes.size());
    } else {
      for (int32_t r : residuals)
        if (r) sig.bypass(r < 0);
    }
    sig.terminate(1);
    finals[0] = ctx.init_value();
  }
  const int planes =
      fewest_planes ? (max_abs > 1 ? binary_bits(max_abs - 1) : 0) : binary_bits(max_abs);
  {
    Context ctx = Context::from_init(abs_init);
    for (int bp = planes - 1; bp >= 0; --bp)
      for (uint32_t m : magnitudes) abs.decision(ctx, static_cast<int>((m >> bp) & 1));
    abs.terminate(1);
    finals[1] = ctx.init_value();
  }
  finals[2] = 0;
  if (pred_bits) {
    Context ctx = Context::from_init(pred_init);
    for (uint8_t b : *pred_bits) pred.decision(ctx, b);
    pred.terminate(1);
    finals[2] = ctx.init_value();
  }
  return planes;
}

// code_vx3 on three engines of type Engine, its bit-planes and final states in `out`; then
// `take(out, sig, abs, pred)` collects what the engines made.
template <class Engine, class Out, class Take>
Out run_vx3(const std::vector<int32_t>& residuals, int sig_init, int abs_init,
            const std::vector<uint8_t>* pred_bits, int pred_init, bool fewest_planes, Take take) {
  Out out;
  Engine sig, abs, pred;
  int finals[3];
  out.number_of_abs_values_bit_planes = code_vx3(residuals, sig_init, abs_init, pred_bits,
                                                 pred_init, fewest_planes, sig, abs, pred, finals);
  out.sig_final_init = finals[0];
  out.abs_final_init = finals[1];
  out.pred_final_init = finals[2];
  take(out, sig, abs, pred);
  return out;
}

}  // namespace

Vx3Streams encode_vx3(const std::vector<int32_t>& residuals, int sig_init, int abs_init,
                      const std::vector<uint8_t>* pred_bits, int pred_init, bool fewest_planes) {
  return run_vx3<Encoder, Vx3Streams>(
      residuals, sig_init, abs_init, pred_bits, pred_init, fewest_planes,
      [&](Vx3Streams& out, Encoder& sig, Encoder& abs, Encoder& pred) {
        out.sig_map_and_signs = sig.take();
        out.abs_values = abs.take();
        if (pred_bits) out.pred_bits = pred.take();
      });
}

Vx3Sizes vx3_sizes(const std::vector<int32_t>& residuals, int sig_init, int abs_init,
                   const std::vector<uint8_t>* pred_bits, int pred_init, bool fewest_planes) {
  return run_vx3<SizeCounter, Vx3Sizes>(
      residuals, sig_init, abs_init, pred_bits, pred_init, fewest_planes,
      [&](Vx3Sizes& out, SizeCounter& sig, SizeCounter& abs, SizeCounter& pred) {
        out.sig_map_and_signs = sig.bytes();
        out.abs_values = abs.bytes();
        out.pred_bits = pred_bits ? pred.bytes() : 0;
      });
}

}  // namespace famc::cabac
