#include "codec/decoder/diagnostics.h"

#include <cstdio>

namespace famc::decoder {

Status Diagnostics::violation(const char* id, const std::string& element, size_t byte_offset,
                              const std::string& rule) {
  if (!lenient_)
    return rule_error(id, element + " at byte " + std::to_string(byte_offset) + ": " + rule);
  list_.push_back({segment_, element, byte_offset, rule, id});
  return Status();
}

Status Diagnostics::block_error(const BlockRef& ref, const Status& st) const {
  return Status(st.code(),
                ref.element + " at byte " + std::to_string(ref.byte_offset) + ": " + st.message());
}

std::string describe(const Violation& v) {
  return "segment " + std::to_string(v.segment) + ": " + v.element + " at byte " +
         std::to_string(v.byte_offset) + ": " + v.rule + rule_tag(v.id.c_str());
}

size_t used_bytes_from_error(const Status& st) {
  // The wording of codec/entropy/block_status.h finish_block().
  static const char kPrefix[] = "the CABAC stream ends after ";
  const std::string& m = st.message();
  if (m.compare(0, sizeof kPrefix - 1, kPrefix) != 0) return 0;
  size_t used = 0, total = 0;
  if (std::sscanf(m.c_str() + sizeof kPrefix - 1, "%zu of its %zu bytes", &used, &total) != 2)
    return 0;
  return used;
}

}  // namespace famc::decoder
