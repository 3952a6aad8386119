// Helpers shared by the tests: where the reference material is, reading files and traces.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace famc::test {

// A fresh directory (in $TMPDIR or /tmp, or in `base` when given), removed with everything in
// it at the end of the scope.
class TempDir {
 public:
  explicit TempDir(const std::string& base = "");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }  // "" when it could not be made
  std::string file(const std::string& name) const { return path_ + "/" + name; }
  std::string operator/(const std::string& name) const { return file(name); }
  // Every file below the directory, relative to it, sorted.
  std::vector<std::string> files() const;

 private:
  std::string path_;
};

// ../shared beside the source tree, or "" when it is not there (tests then skip).
std::string shared_dir();

// Every reference stream with a trace: conformance/streams, bench and data/reference.
std::vector<std::string> reference_streams();

std::vector<uint8_t> read_bytes(const std::string& path);
std::string read_text(const std::string& path);

// Lines of a canonical trace, '#' lines dropped, cut to columns 1-3 (offset, element, value).
// With drop_ld_buffer_lines, also drops the elements inside LD frame buffers (LD.coord.*,
// LD.normal.*, LD.color.*), which need the entropy decoder.
std::vector<std::string> trace_columns(const std::string& text, bool drop_ld_buffer_lines);

// "" if equal, else a description of the first differing line.
std::string first_difference(const std::vector<std::string>& ours,
                             const std::vector<std::string>& reference);

// One row of ../shared/conformance/cases.tsv, by column name ("vertices", "LD_L", ...).
using CaseRow = std::map<std::string, std::string>;
// case name -> row; empty without the shared material.
std::map<std::string, CaseRow> conformance_cases();

// "dance_t1_q10" for ".../dance_t1_q10.famc".
std::string stem(const std::string& path);

// The validator's regression suite, streams/syntax/invalid (made by `famc demo -o
// streams/syntax`): one line of its expected.tsv each.
struct InvalidCase {
  std::string stream, mesh, rule, element;  // stream and mesh: paths in the suite's folder
  size_t offset = 0;
};
std::vector<InvalidCase> invalid_cases(const std::string& dir);
#ifdef FAMC_SOURCE_DIR
inline std::string invalid_dir() {
  return std::string(FAMC_SOURCE_DIR) + "/streams/syntax/invalid/";
}
inline std::vector<InvalidCase> invalid_cases() {
  return invalid_cases(invalid_dir());
}
#endif

}  // namespace famc::test
