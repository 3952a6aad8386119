#include "codec/decoder/symbols.h"

#include "codec/decoder/md5.h"
#include "codec/io/float_text.h"

namespace famc::decoder {

namespace {

std::string first_values(const std::string& text) {
  std::string out;
  size_t lines = 0;
  for (char ch : text) {
    if (ch == '\n') {
      if (++lines == 8) break;
      out += ' ';
    } else {
      out += ch;
    }
  }
  if (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

void add_line(std::string& out, const std::string& name, size_t count, const std::string& text) {
  out += name;
  out += '\t';
  out += std::to_string(count);
  out += '\t';
  out += md5_hex(text);
  out += '\t';
  out += first_values(text);
  out += '\n';
}

}  // namespace

std::string symbol_text(const std::vector<int32_t>& values) {
  std::string s;
  for (int32_t v : values) {
    s += std::to_string(v);
    s += '\n';
  }
  return s;
}

std::string symbol_text(const std::vector<float>& values) {
  std::string s;
  char buf[kFloatTextMax];
  for (float v : values) {
    s.append(buf, format_float_g9(v, buf));
    s += '\n';
  }
  return s;
}

void SymbolDumpWriter::ints(const std::string& name, const std::vector<int32_t>& values) {
  add_line(text_, name, values.size(), symbol_text(values));
}

void SymbolDumpWriter::floats(const std::string& name, const std::vector<float>& values) {
  add_line(text_, name, values.size(), symbol_text(values));
}

}  // namespace famc::decoder
