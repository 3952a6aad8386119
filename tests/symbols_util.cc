#include "tests/symbols_util.h"

#include "codec/decoder/md5.h"

#include <cstdio>
#include <fstream>
#include <sstream>

namespace famc::test {

std::string md5_hex(const std::string& text) {
  return decoder::md5_hex(text);
}

std::map<std::string, SymbolLine> read_symbols(const std::string& path) {
  std::map<std::string, SymbolLine> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string name, count, md5;
    if (!std::getline(ss, name, '\t') || !std::getline(ss, count, '\t') ||
        !std::getline(ss, md5, '\t'))
      continue;
    SymbolLine s;
    s.count = std::stoul(count);
    s.md5 = md5;
    std::getline(ss, s.first);
    out[name] = s;
  }
  return out;
}

std::string symbol_text(const std::vector<int32_t>& values) {
  std::string s;
  for (int32_t v : values) s += std::to_string(v) + '\n';
  return s;
}

std::string symbol_text(const std::vector<int64_t>& values) {
  std::string s;
  for (int64_t v : values) s += std::to_string(v) + '\n';
  return s;
}

std::string symbol_text(const std::vector<float>& values) {
  std::string s;
  char buf[40];
  for (float v : values) {
    std::snprintf(buf, sizeof buf, "%.9g\n", static_cast<double>(v));
    s += buf;
  }
  return s;
}

}  // namespace famc::test
