// Rule violations found while decoding: an error in strict mode, a listed warning in lenient
// mode (where decoding is still defined). Every message names the element and its byte offset.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "codec/status.h"
#include "codec/syntax/famc_syntax.h"
#include "codec/validate/rules.h"

namespace famc::decoder {

struct Violation {
  size_t segment = 0;
  std::string element;  // e.g. "weights", "coordResiduals.layer[1]"
  size_t byte_offset = 0;
  std::string rule;  // what is wrong
  std::string id;    // the rule's id (codec/validate/rules.h)
};

// A CABAC payload of the segment being decoded, with where it is in the stream.
struct BlockRef {
  const syntax::CabacBlock* block = nullptr;
  std::string element;
  size_t byte_offset = 0;  // of the payload's first byte
};

class Diagnostics {
 public:
  Diagnostics(bool lenient, size_t segment) : lenient_(lenient), segment_(segment) {}

  bool lenient() const { return lenient_; }
  // Strict: the kInvalidStream error, tagged with the rule id. Lenient: records the violation
  // and returns OK.
  Status violation(const char* id, const std::string& element, size_t byte_offset,
                   const std::string& rule);
  // An error of a block decoder, named after its element.
  Status block_error(const BlockRef& ref, const Status& st) const;
  // Decodes a block with `decode(data, size)`. In lenient mode a block that leaves bytes
  // unread is recorded and decoded again over the bytes it actually uses.
  template <class T>
  StatusOr<T> decode_block(const BlockRef& ref,
                           const std::function<StatusOr<T>(const uint8_t*, size_t)>& decode);

  const std::vector<Violation>& violations() const { return list_; }
  std::vector<Violation> take() { return std::move(list_); }

 private:
  bool lenient_;
  size_t segment_;
  std::vector<Violation> list_;
};

std::string describe(const Violation& v);

// How many bytes a block decoder says it used, from its "ends after N of its M bytes" error;
// 0 if the error is another one.
size_t used_bytes_from_error(const Status& st);

template <class T>
StatusOr<T> Diagnostics::decode_block(
    const BlockRef& ref, const std::function<StatusOr<T>(const uint8_t*, size_t)>& decode) {
  const auto& bytes = ref.block->bytes;
  StatusOr<T> r = decode(bytes.data(), bytes.size());
  if (r.ok()) return r;
  const size_t used = used_bytes_from_error(r.status());
  if (!lenient_ || used == 0 || used >= bytes.size()) return block_error(ref, r.status());
  FAMC_TRY(violation(rule::kCabacConsumption, ref.element, ref.byte_offset,
                     "the CABAC stream leaves " + std::to_string(bytes.size() - used) + " of its " +
                         std::to_string(bytes.size()) + " bytes unread"));
  StatusOr<T> again = decode(bytes.data(), used);
  if (!again.ok()) return block_error(ref, again.status());
  return again;
}

}  // namespace famc::decoder
