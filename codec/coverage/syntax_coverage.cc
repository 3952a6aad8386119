#include "codec/coverage/syntax_coverage.h"

#include <string>

#include "codec/coverage/coverage.h"
#include "codec/syntax/visitors.h"

namespace famc::coverage {

namespace {

syntax_rt::SyntaxCoverage visitor(Recorder& r, const char* root) {
  return syntax_rt::SyntaxCoverage([&r](const std::string& point) { r.hit_id("syntax." + point); },
                                   root);
}

}  // namespace

void cover_segment(const syntax::AnimationSegment& seg, StreamState& state) {
  if (Recorder* r = active()) {
    auto v = visitor(*r, syntax::kCoverageRoot_AnimationSegment);
    // The visitor only reads; the generated bodies take the structs by reference.
    (void)syntax::visit(v, const_cast<syntax::AnimationSegment&>(seg),
                        state.inheritedDecomposedLayers);
  }
  state.advance(seg);
}

void cover_ld_layer(const syntax::LDLayerBuffer& layer, int64_t values, bool coord, bool normal,
                    bool color, bool coord_bits, bool normal_bits, bool color_bits) {
  Recorder* r = active();
  if (!r) return;
  auto v = visitor(*r, syntax::kCoverageRoot_LDLayerBuffer);
  (void)syntax::visit(v, const_cast<syntax::LDLayerBuffer&>(layer), values, coord, normal, color,
                      coord_bits, normal_bits, color_bits);
}

}  // namespace famc::coverage
