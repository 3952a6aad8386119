// What the mesh and animation format readers and writers share: errors naming the file and
// the line or byte offset, a line tokenizer for the text formats, polygon fans, and loads and
// stores in either byte order for the binary ones.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "codec/mesh/static_mesh.h"
#include "codec/status.h"

namespace famc::formats {

// Frames, vertices, normals, colours: counts that fit in an int32.
inline constexpr size_t kMaxCount = static_cast<size_t>(kMaxVertices);

// "NAME:LINE: MSG" and "NAME: byte OFFSET: MSG".
Status line_error(const std::string& name, int line, StatusCode code, const std::string& msg);
Status byte_error(const std::string& name, size_t offset, StatusCode code, const std::string& msg);

// A token in quotes for a message, cut after 40 characters.
std::string quote(std::string_view s);

using Tokens = std::vector<std::string_view>;

// Iterates over the lines holding at least one token, split at blanks ('\r' is a blank).
class Lines {
 public:
  Lines(const char* begin, const char* end, bool hash_comments, int first_line = 1)
      : p_(begin),
        end_(end),
        hash_comments_(hash_comments),
        next_line_(first_line),
        first_line_(first_line) {}

  bool next(Tokens& tok) { return hash_comments_ ? scan<true>(tok) : scan<false>(tok); }

  int line() const { return line_; }
  const char* pos() const { return p_; }
  size_t remaining() const { return size_t(end_ - p_); }

 private:
  // One instance per comment rule keeps the test out of the character loop.
  template <bool kHash>
  bool scan(Tokens& tok) {
    // Locals: the stores into `tok` could alias the members, which would be reloaded.
    const char* p = p_;
    const char* const end = end_;
    auto stop = [](char c) {
      return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v' || (kHash && c == '#');
    };
    while (p < end) {
      tok.clear();
      line_ = next_line_++;
      const char* e = static_cast<const char*>(std::memchr(p, '\n', size_t(end - p)));
      if (!e) e = end;
      const char* q = p;
      while (q < e) {
        const char c = *q;
        if (!stop(c)) {
          const char* w = q;
          while (q < e && !stop(*q)) ++q;
          tok.emplace_back(w, size_t(q - w));
        } else if (kHash && c == '#') {
          break;
        } else {
          ++q;
        }
      }
      p = e < end ? e + 1 : end;
      if (!tok.empty()) {
        p_ = p;
        return true;
      }
    }
    p_ = p;
    line_ = std::max(first_line_, next_line_ - 1);  // the last line of the file
    return false;
  }

  const char* p_;
  const char* end_;
  bool hash_comments_;
  int next_line_;
  int first_line_;
  int line_ = 0;
};

// Triangles fanned from the polygon's first vertex, appended to `faces`.
void fan(const std::vector<int32_t>& polygon, std::vector<Face>& faces);

inline std::vector<uint8_t> to_bytes(const std::string& s) {
  return {s.begin(), s.end()};
}

inline constexpr bool kHostBigEndian = __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__;

template <class T>
T load(const uint8_t* p, bool big_endian) {
  uint8_t b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (big_endian != kHostBigEndian) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

template <class T>
void store(uint8_t* p, T v, bool big_endian) {
  uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big_endian != kHostBigEndian) std::reverse(b, b + sizeof(T));
  std::memcpy(p, b, sizeof(T));
}

// Appended little endian.
template <class T>
void append_le(std::string& out, T v) {
  char b[sizeof(T)];
  store(reinterpret_cast<uint8_t*>(b), v, false);
  out.append(b, sizeof(T));
}

}  // namespace famc::formats
