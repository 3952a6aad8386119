#include "codec/inspect/segment_costs.h"

#include "codec/ld/ld_reconstruction.h"

namespace famc::inspect {

namespace {

// The generated visit functions take non-const structs; the sizer never modifies them.
template <class T, class... Args>
size_t bytes_of(const T& part, Args... args) {
  syntax_rt::SyntaxSizer sizer;
  if (!syntax::visit(sizer, const_cast<T&>(part), args...).ok()) return 0;
  return sizer.bytes();
}

}  // namespace

std::vector<size_t> residual_layer_bytes(const AnimationSegment& seg) {
  std::vector<size_t> out;
  if (seg.transformType >= 2) return out;
  for (size_t l = 0; l < seg.residualLayer.size(); ++l) {
    const syntax::ResidualLayer& layer = seg.residualLayer[l];
    out.push_back(bytes_of(layer, static_cast<int64_t>(l), int64_t{!layer.coord.bytes.empty()},
                           int64_t{!layer.normal.bytes.empty()},
                           int64_t{!layer.color.bytes.empty()}));
  }
  return out;
}

StatusOr<std::vector<LDFrameCost>> ld_frame_costs(const syntax::LDSegment& ld) {
  FAMC_ASSIGN_OR_RETURN(std::vector<int> display, ld_display_order(ld));
  const std::vector<int> level = ld_temporal_levels(ld);
  std::vector<LDFrameCost> out(ld.frame.size());
  for (size_t j = 0; j < ld.frame.size(); ++j) {
    const syntax::LDFrame& f = ld.frame[j];
    LDFrameCost& c = out[j];
    c.coding = static_cast<int>(j);
    c.display = display[j];
    c.type = f.frameType;
    // The syntax's checks keep the offsets within 1..j for the frames that use them.
    if (f.frameType >= 1 && f.refFrameNumberOffsetDec0 <= j)
      c.ref0 = static_cast<int>(j - f.refFrameNumberOffsetDec0);
    if (f.frameType == 2 && f.refFrameNumberOffsetDec1 <= j)
      c.ref1 = static_cast<int>(j - f.refFrameNumberOffsetDec1);
    c.temporal_level = level[j];
    c.coord_pred = f.coordPredMode;
    c.normal_pred = f.normalPredMode;
    c.color_pred = f.colorPredMode;
    c.bytes = bytes_of(f, static_cast<int64_t>(j));
  }
  return out;
}

}  // namespace famc::inspect
