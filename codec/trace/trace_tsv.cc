#include "codec/trace/trace_tsv.h"

namespace famc {

void TsvTrace::element(size_t byte_offset, std::string_view name, std::string_view value,
                       std::string_view comment) {
  text_ += std::to_string(byte_offset);
  text_ += '\t';
  text_ += name;
  text_ += '\t';
  text_ += value;
  if (!comment.empty()) {
    text_ += '\t';
    text_ += comment;
  }
  text_ += '\n';
}

void TsvTrace::mark(std::string_view text) {
  text_ += "# ";
  text_ += text;
  text_ += '\n';
}

}  // namespace famc
