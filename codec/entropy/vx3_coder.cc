#include "codec/entropy/vx3_coder.h"

#include <algorithm>
#include <cstdlib>
#include <string>

#include "codec/coverage/coverage.h"
#include "codec/entropy/binarization.h"
#include "codec/entropy/block_status.h"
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
  if (vertices < 0 || static_cast<size_t>(vertices) * 3 != r_.size())
    return Status(StatusCode::kInvalidStream, "predictor bits for " + std::to_string(vertices) +
                                                  " vertices after residuals of " +
                                                  std::to_string(r_.size() / 3));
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

Vx3Streams encode_vx3(const std::vector<int32_t>& residuals, int sig_init, int abs_init,
                      const std::vector<uint8_t>* pred_bits, int pred_init, bool fewest_planes) {
  Vx3Streams out;
  std::vector<uint32_t> significant;
  uint32_t max_abs = 0;
  {
    Encoder e;
    Context ctx = Context::from_init(sig_init);
    for (size_t i = 0; i < residuals.size(); ++i) {
      e.decision(ctx, residuals[i] != 0);
      if (residuals[i]) {
        significant.push_back(static_cast<uint32_t>(i));
        const uint32_t a = static_cast<uint32_t>(std::abs(residuals[i]));
        if (a > max_abs) max_abs = a;
      }
    }
    for (uint32_t i : significant) e.bypass(residuals[i] < 0);
    e.terminate(1);
    out.sig_map_and_signs = e.take();
    out.sig_final_init = ctx.init_value();
  }
  out.number_of_abs_values_bit_planes =
      fewest_planes ? (max_abs > 1 ? binary_bits(max_abs - 1) : 0) : binary_bits(max_abs);
  {
    Encoder e;
    Context ctx = Context::from_init(abs_init);
    for (int bp = out.number_of_abs_values_bit_planes - 1; bp >= 0; --bp)
      for (uint32_t i : significant)
        e.decision(
            ctx, static_cast<int>(((static_cast<uint32_t>(std::abs(residuals[i])) - 1) >> bp) & 1));
    e.terminate(1);
    out.abs_values = e.take();
    out.abs_final_init = ctx.init_value();
  }
  if (pred_bits) {
    Encoder e;
    Context ctx = Context::from_init(pred_init);
    for (uint8_t b : *pred_bits) e.decision(ctx, b);
    e.terminate(1);
    out.pred_bits = e.take();
    out.pred_final_init = ctx.init_value();
  }
  return out;
}

}  // namespace famc::cabac
