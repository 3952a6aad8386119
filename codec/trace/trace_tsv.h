// The canonical trace: one line per syntax element, `offset<TAB>element<TAB>value[<TAB>comment]`,
// and `# ` lines marking structure (conformance/README.md of the reference material).
#pragma once

#include <string>
#include <string_view>

#include "codec/syntax/visitors.h"

namespace famc {

class TsvTrace : public syntax_rt::TraceSink {
 public:
  void element(size_t byte_offset, std::string_view name, std::string_view value,
               std::string_view comment) override;
  void mark(std::string_view text) override;

  const std::string& text() const { return text_; }
  std::string take() { return std::move(text_); }

 private:
  std::string text_;
};

}  // namespace famc
