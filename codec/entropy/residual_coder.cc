#include "codec/entropy/residual_coder.h"

#include <algorithm>
#include <string>

#include "codec/coverage/coverage.h"
#include "codec/entropy/binarization.h"
#include "codec/entropy/block_status.h"
#include "codec/validate/rules.h"

namespace famc::cabac {

namespace {

constexpr int kCells = 64;        // significance and last contexts
constexpr int kUnaryLength = 16;  // unary prefix bins of a level before the Exp-Golomb suffix
constexpr int kDimQuantBits = 2;  // prediction dimensions are coded in steps of 4

struct Contexts {
  Context cbp = Context::from_init(64);
  Context sig[kCells];
  Context last[kCells];
  Context unary[2];
  Context skip = Context::from_init(64);
  Context pred = Context::from_init(64);
  Context dim = Context::from_init(64);
  Contexts() {
    for (auto& c : sig) c = Context::from_init(64);
    for (auto& c : last) c = Context::from_init(64);
    for (auto& c : unary) c = Context::from_init(64);
  }
};

// The significant coefficients of a block in coding order (v, c, k), kept small: the k of
// each in 2 bytes where the length allows (4 otherwise) and a count per (v, c), not a
// 4-byte position each (the decoder's peak memory holds them beside the block's values).
class SignificantList {
 public:
  SignificantList(int nbr, int len) : wide_(len > 65536), count_(static_cast<size_t>(nbr) * 3) {}
  void add(int v, int c, int k) {
    ++count_[static_cast<size_t>(v) * 3 + static_cast<size_t>(c)];
    if (wide_)
      k32_.push_back(static_cast<uint32_t>(k));
    else
      k16_.push_back(static_cast<uint16_t>(k));
  }
  // fn(position in the block) for each, in coding order; stops at the first false.
  template <class Fn>
  bool each(const ResidualBlock& b, Fn&& fn) const {
    size_t i = 0;
    for (int v = 0; v < b.nbr; ++v)
      for (int c = 0; c < 3; ++c)
        for (uint32_t j = count_[static_cast<size_t>(v) * 3 + static_cast<size_t>(c)]; j > 0;
             --j, ++i)
          if (!fn(b.index(v, static_cast<int>(wide_ ? k32_[i] : k16_[i]), c))) return false;
    return true;
  }

 private:
  bool wide_;
  std::vector<uint32_t> count_;
  std::vector<uint16_t> k16_;
  std::vector<uint32_t> k32_;
};

// How the bins of a block ended before its terminate bin.
enum class Stop { kDone, kOverrun, kError };

int cell_size(int len) {
  return (len + kCells - 1) / kCells;
}

}  // namespace

StatusOr<ResidualBlock> decode_residual_block(
    const uint8_t* data, size_t size, int nbr, int len, BinObserver* observer, bool keep_residual,
    const std::function<std::vector<int32_t>(size_t)>& zeroed) {
  // The decoder checks the band width first (residuals.empty-band); `famc trace` meets an empty
  // band here. nbr < 0 is not a stream's doing: counts come from the static mesh.
  if (nbr < 0 || len < 1)
    return rule_error(rule::kResidualsEmptyBand, "residual block of " + std::to_string(nbr) +
                                                     " vectors of length " + std::to_string(len));
  ResidualBlock b;
  b.nbr = nbr;
  b.len = len;
  const size_t n = static_cast<size_t>(nbr) * static_cast<size_t>(len) * 3;
  Decoder d(data, size);
  d.set_observer(coverage::observer_for(observer, coverage::Block::kResidual));
  Contexts ctx;
  if (d.observer()) {
    d.name_context(ctx.cbp, "cbp");
    for (int i = 0; i < kCells; ++i) {
      d.name_context(ctx.sig[i], "sig", i);
      d.name_context(ctx.last[i], "last", i);
    }
    for (int i = 0; i < 2; ++i) d.name_context(ctx.unary[i], "unary", i);
    d.name_context(ctx.skip, "skip");
    d.name_context(ctx.pred, "pred");
    d.name_context(ctx.dim, "dim");
  }
  const int cell = cell_size(len);
  if (cell == 1)
    FAMC_COVER(kResidualShortCells);
  else
    FAMC_COVER(kResidualWideCells);

  // 1.-5. With the engine in registers when nothing observes the bins (with_bins).
  Status error;
  const Stop stopped = with_bins(d, ctx, [&](auto& bins, Contexts& cx) {
    auto stop = [&](Status st) {
      error = std::move(st);
      return Stop::kError;
    };
    // 1. Significance map.
    SignificantList significant(nbr, len);
    for (int v = 0; v < nbr; ++v) {
      for (int c = 0; c < 3; ++c) {
        if (!bins.decision(cx.cbp)) {
          FAMC_COVER(kResidualZeroVector);
          continue;
        }
        for (int k = 0; k < len; ++k) {
          if (!bins.decision(cx.sig[k / cell])) continue;
          significant.add(v, c, k);
          if (k + 1 >= len) {
            FAMC_COVER(kResidualToEnd);
            break;
          }
          if (bins.decision(cx.last[k / cell])) {
            FAMC_COVER(kResidualLastCoded);
            break;
          }
          if (k + 2 == len) {  // the final coefficient is inferred significant
            FAMC_COVER(kResidualInferred);
            significant.add(v, c, k + 1);
            break;
          }
        }
      }
      if ((v & 255) == 0 && bins.overrun()) return Stop::kOverrun;
    }

    // 2. Level parameters, LSB first.
    const int g0 = bins.bypass();
    const int g1 = bins.bypass();
    const int g2 = bins.bypass();
    b.gol_par = 1 + (g0 | g1 << 1 | g2 << 2);
    b.cut_off = 1 + bins.bypass();
    if (coverage::enabled()) {
      using coverage::DecodingPoint;
      static constexpr DecodingPoint kGolPar[] = {
          DecodingPoint::kResidualGolPar1, DecodingPoint::kResidualGolPar2,
          DecodingPoint::kResidualGolPar3, DecodingPoint::kResidualGolPar4,
          DecodingPoint::kResidualGolPar5, DecodingPoint::kResidualGolPar6,
          DecodingPoint::kResidualGolPar7, DecodingPoint::kResidualGolPar8};
      coverage::cover(kGolPar[b.gol_par - 1]);
      if (b.cut_off == 1)
        FAMC_COVER(kResidualCutOff1);
      else
        FAMC_COVER(kResidualCutOff2);
    }

    // 3. Absolute levels, into zeros (made while the significance map was decoded, where the
    // caller has them made).
    if (zeroed) b.residual = zeroed(n);
    if (b.residual.size() != n) b.residual.assign(n, 0);
    bool overflow = false;
    Status level_error;
    size_t i = 0;
    const bool complete = significant.each(b, [&](size_t at) {
      int level = 1;
      int bin = 0;
      while (bin < kUnaryLength && bins.decision(cx.unary[std::min(bin, b.cut_off - 1)])) ++bin;
      if (bin < kUnaryLength) {
        level = 1 + bin;
      } else {
        const uint32_t rest = decode_eg_bypass(bins, b.gol_par, overflow);
        if (overflow || rest > static_cast<uint32_t>(INT32_MAX - kUnaryLength - 1)) {
          level_error =
              rule_error(rule::kResidualLevelSuffix, "a level's Exp-Golomb suffix is too long");
          return false;
        }
        FAMC_COVER(kResidualEscape);
        if (rest >= (1u << b.gol_par)) FAMC_COVER(kResidualEscapeLong);
        level = kUnaryLength + 1 + static_cast<int>(rest);
      }
      b.residual[at] = level;
      return (i++ & 1023) != 0 || !bins.overrun();
    });
    if (!level_error.ok()) return stop(std::move(level_error));
    if (!complete) return Stop::kOverrun;
    // 4. Signs.
    significant.each(b, [&](size_t at) {
      if (bins.bypass()) b.residual[at] = -b.residual[at];
      return true;
    });
    if (coverage::enabled())
      significant.each(b, [&](size_t at) {
        if (b.residual[at] < 0) FAMC_COVER(kResidualNegative);
        return true;
      });

    // 5. Inter-vector prediction parameters.
    const size_t pairs = static_cast<size_t>(nbr) * 3;
    b.pred.assign(pairs, 0);
    b.dim.assign(pairs, 0);
    b.skip.assign(pairs, 0);
    int prev_dim[3] = {1, 1, 1};
    for (int v = 1; v < nbr; ++v) {
      for (int c = 0; c < 3; ++c) {
        const size_t at = static_cast<size_t>(v) * 3 + static_cast<size_t>(c);
        if (bins.decision(cx.skip)) {
          FAMC_COVER(kResidualSkip);
          b.skip[at] = 1;
          b.pred[at] = b.pred[at - 3];
          b.dim[at] = b.pred[at] ? b.dim[at - 3] : 0;
          continue;
        }
        const uint32_t pred = decode_ueg2(bins, cx.pred, overflow);
        if (overflow || pred > static_cast<uint32_t>(v))
          return stop(rule_error(rule::kResidualPredictionDistance,
                                 "vector " + std::to_string(v) + ": prediction from " +
                                     std::to_string(pred) + " vectors back"));
        b.pred[at] = static_cast<int32_t>(pred);
        if (pred == 0) {
          FAMC_COVER(kResidualNoPred);
          continue;
        }
        if (pred == 1)
          FAMC_COVER(kResidualPredPrevious);
        else
          FAMC_COVER(kResidualPredFar);
        const uint32_t q = decode_ueg2(bins, cx.dim, overflow);
        if (overflow || q > static_cast<uint32_t>((len + 4) >> kDimQuantBits))
          return stop(rule_error(rule::kResidualDimensionStep,
                                 "vector " + std::to_string(v) + ": prediction dimension step " +
                                     std::to_string(q) + " is too large"));
        const int dim_res = static_cast<int>(q) << kDimQuantBits;
        int dim = prev_dim[c];
        if (dim_res == 0) FAMC_COVER(kResidualDimSame);
        if (dim_res != 0) {
          bool negative;
          if (prev_dim[c] + dim_res >= len + 4) {
            FAMC_COVER(kResidualDimNegativeInferred);
            negative = true;
          } else if (prev_dim[c] - dim_res >= 0) {
            FAMC_COVER(kResidualDimSignCoded);
            negative = bins.bypass() != 0;
          } else {
            FAMC_COVER(kResidualDimPositiveInferred);
            negative = false;
          }
          dim = negative ? prev_dim[c] - dim_res : prev_dim[c] + dim_res;
        }
        b.dim[at] = dim;
        prev_dim[c] = dim;
      }
      if ((v & 255) == 0 && bins.overrun()) return Stop::kOverrun;
    }
    return Stop::kDone;
  });
  if (stopped == Stop::kError) return error;
  if (stopped == Stop::kOverrun) return finish_block(d, size);
  FAMC_TRY(finish_block(d, size));

  // 6. Apply the prediction, in increasing v.
  if (keep_residual)
    b.values = b.residual;
  else
    b.values = std::move(b.residual);
  for (int v = 1; v < nbr; ++v)
    for (int c = 0; c < 3; ++c) {
      const size_t at = static_cast<size_t>(v) * 3 + static_cast<size_t>(c);
      if (!b.pred[at]) continue;
      const int from = v - b.pred[at];
      if (b.dim[at] > len) FAMC_COVER(kResidualPredBeyondLen);
      const int kmax = std::min(len, b.dim[at]);
      for (int k = 0; k < kmax; ++k) b.values[b.index(v, k, c)] += b.values[b.index(from, k, c)];
    }
  return b;
}

std::vector<uint8_t> encode_residual_block(const ResidualBlock& b) {
  Encoder e;
  Contexts ctx;
  const int len = b.len;
  const int cell = cell_size(len);
  std::vector<uint32_t> significant;
  for (int v = 0; v < b.nbr; ++v)
    for (int c = 0; c < 3; ++c) {
      int last_nz = -1;
      for (int k = 0; k < len; ++k)
        if (b.residual[b.index(v, k, c)]) last_nz = k;
      e.decision(ctx.cbp, last_nz >= 0);
      if (last_nz < 0) continue;
      for (int k = 0; k < len; ++k) {
        const bool sig = b.residual[b.index(v, k, c)] != 0;
        e.decision(ctx.sig[k / cell], sig);
        if (!sig) continue;
        significant.push_back(static_cast<uint32_t>(b.index(v, k, c)));
        if (k + 1 >= len) break;
        e.decision(ctx.last[k / cell], k == last_nz);
        if (k == last_nz) break;
        if (k + 2 == len) {
          significant.push_back(static_cast<uint32_t>(b.index(v, k + 1, c)));
          break;
        }
      }
    }
  const int g = b.gol_par - 1, u = b.cut_off - 1;
  e.bypass(g & 1);
  e.bypass((g >> 1) & 1);
  e.bypass((g >> 2) & 1);
  e.bypass(u & 1);
  for (uint32_t at : significant) {
    const uint32_t level = static_cast<uint32_t>(std::abs(b.residual[at]));
    const uint32_t ones = std::min<uint32_t>(level - 1, kUnaryLength);
    for (uint32_t i = 0; i < ones; ++i)
      e.decision(ctx.unary[std::min<int>(static_cast<int>(i), b.cut_off - 1)], 1);
    if (ones < kUnaryLength)
      e.decision(ctx.unary[std::min<int>(static_cast<int>(ones), b.cut_off - 1)], 0);
    else
      encode_eg_bypass(e, level - kUnaryLength - 1, b.gol_par);
  }
  for (uint32_t at : significant) e.bypass(b.residual[at] < 0);
  int prev_dim[3] = {1, 1, 1};
  for (int v = 1; v < b.nbr; ++v)
    for (int c = 0; c < 3; ++c) {
      const size_t at = static_cast<size_t>(v) * 3 + static_cast<size_t>(c);
      const int pred = b.pred[at], dim = b.dim[at];
      const bool skip = pred == b.pred[at - 3] && dim == (pred ? b.dim[at - 3] : 0);
      e.decision(ctx.skip, skip);
      if (skip) continue;
      encode_ueg2(e, ctx.pred, static_cast<uint32_t>(pred));
      if (!pred) continue;
      const int dim_res = std::abs(dim - prev_dim[c]);
      encode_ueg2(e, ctx.dim, static_cast<uint32_t>(dim_res >> kDimQuantBits));
      if (dim_res != 0 && prev_dim[c] + dim_res < len + 4 && prev_dim[c] - dim_res >= 0)
        e.bypass(dim < prev_dim[c]);
      prev_dim[c] = dim;
    }
  e.terminate(1);
  return e.take();
}

}  // namespace famc::cabac
