#include "codec/entropy/normal_predictor_coder.h"

#include <string>

#include "codec/coverage/coverage.h"
#include "codec/entropy/binarization.h"
#include "codec/entropy/block_status.h"
#include "codec/validate/rules.h"

namespace famc::cabac {

StatusOr<std::vector<int32_t>> decode_normal_predictors(const uint8_t* data, size_t size,
                                                        size_t normals, BinObserver* observer) {
  std::vector<int32_t> out(normals);
  Decoder d(data, size);
  d.set_observer(coverage::observer_for(observer, coverage::Block::kNormalPredictors));
  Context ctx = Context::from_init(kInit61);
  d.name_context(ctx, "predictor");
  bool overflow = false;
  for (size_t n = 0; n < normals; ++n) {
    const uint32_t code = decode_ueg2(d, ctx, overflow);
    if (overflow || d.overrun() || code > 2)
      return rule_error(overflow || d.overrun() ? rule::kCabacOverrun : rule::kNormalsPredictorCode,
                        "normal " + std::to_string(n) + ": predictor code " + std::to_string(code) +
                            " is not 0, 1 or 2 (or the CABAC stream ends)");
    out[n] = 2 - static_cast<int32_t>(code);
  }
  FAMC_TRY(finish_block(d, size));
  return out;
}

std::vector<uint8_t> encode_normal_predictors(const std::vector<int32_t>& predictors) {
  Encoder e;
  Context ctx = Context::from_init(kInit61);
  for (int32_t p : predictors) encode_ueg2(e, ctx, static_cast<uint32_t>(2 - p));
  e.terminate(1);
  return e.take();
}

}  // namespace famc::cabac
