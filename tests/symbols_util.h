// The reference symbol dumps (../shared/conformance/streams/<case>.symbols.tsv, described in
// ../shared/conformance/symbols.md): one line per decoded array, "name count md5 first-values".
// Tests compare their own arrays to them by count and MD5 of the values, one per line.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace famc::test {

std::string md5_hex(const std::string& text);

struct SymbolLine {
  size_t count = 0;
  std::string md5;
  std::string first;  // up to 8 values, space-separated
};

// name -> line; empty when the file is missing.
std::map<std::string, SymbolLine> read_symbols(const std::string& path);

// The dump's text of an array: each value on its own line, "%d" or "%.9g".
std::string symbol_text(const std::vector<int32_t>& values);
std::string symbol_text(const std::vector<int64_t>& values);
std::string symbol_text(const std::vector<float>& values);

// "" when `values` matches the dump's line `name`, else what differs.
template <class T>
std::string compare_symbols(const std::map<std::string, SymbolLine>& dump, const std::string& name,
                            const std::vector<T>& values) {
  auto it = dump.find(name);
  if (it == dump.end()) return name + ": not in the reference dump";
  if (it->second.count != values.size())
    return name + ": " + std::to_string(values.size()) + " values, the reference has " +
           std::to_string(it->second.count);
  const std::string text = symbol_text(values);
  if (md5_hex(text) != it->second.md5) {
    std::string first;
    size_t lines = 0;
    for (size_t i = 0; i < text.size() && lines < 8; ++i) {
      if (text[i] == '\n') {
        ++lines;
        if (lines < 8) first += ' ';
      } else {
        first += text[i];
      }
    }
    return name + ": md5 differs; ours begin '" + first + "', the reference's '" +
           it->second.first + "'";
  }
  return "";
}

}  // namespace famc::test
