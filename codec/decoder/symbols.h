// The decoder's intermediate arrays, named as in the reference decoder's symbol dumps
// (../shared/conformance/symbols.md: "seg[s].globalMotion.g", "seg[s].coordTraversal", ...),
// for bisecting a mismatch stage by stage.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace famc::decoder {

class SymbolSink {
 public:
  virtual ~SymbolSink() = default;
  virtual void ints(const std::string& name, const std::vector<int32_t>& values) = 0;
  virtual void floats(const std::string& name, const std::vector<float>& values) = 0;
};

// One line per array in the reference's format: name, count, MD5 of the values written one
// a line ("%d" / "%.9g"), the first 8 values.
class SymbolDumpWriter : public SymbolSink {
 public:
  void ints(const std::string& name, const std::vector<int32_t>& values) override;
  void floats(const std::string& name, const std::vector<float>& values) override;
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

// The text the MD5 of a dump line covers.
std::string symbol_text(const std::vector<int32_t>& values);
std::string symbol_text(const std::vector<float>& values);

}  // namespace famc::decoder
