#include "tests/test_util.h"

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace famc::test {

namespace fs = std::filesystem;

TempDir::TempDir(const std::string& base) {
  std::error_code ec;
  std::string p =
      (base.empty() ? fs::temp_directory_path(ec).string() : base) + "/famc-test-XXXXXX";
  if (::mkdtemp(p.data())) path_ = p;
}

TempDir::~TempDir() {
  std::error_code ec;
  if (!path_.empty()) fs::remove_all(path_, ec);
}

std::vector<std::string> TempDir::files() const {
  std::vector<std::string> out;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(path_, ec); !ec && it != fs::end(it);
       it.increment(ec))
    if (it->is_regular_file()) out.push_back(fs::relative(it->path(), path_).string());
  std::sort(out.begin(), out.end());
  return out;
}

std::string shared_dir() {
  struct stat st {};
  const std::string dir = FAMC_SHARED_DIR;
  if (::stat((dir + "/conformance/streams").c_str(), &st) == 0 && S_ISDIR(st.st_mode)) return dir;
  return "";
}

namespace {
void list_streams(const std::string& dir, std::vector<std::string>& out) {
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  std::vector<std::string> found;
  while (dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() > 5 && name.compare(name.size() - 5, 5, ".famc") == 0) {
      const std::string path = dir + "/" + name;
      struct stat st {};
      const std::string trace = path.substr(0, path.size() - 5) + ".trace.tsv";
      if (::stat(trace.c_str(), &st) == 0) found.push_back(path);
    }
  }
  ::closedir(d);
  std::sort(found.begin(), found.end());
  out.insert(out.end(), found.begin(), found.end());
}
}  // namespace

std::vector<std::string> reference_streams() {
  std::vector<std::string> out;
  const std::string dir = shared_dir();
  if (dir.empty()) return out;
  list_streams(dir + "/conformance/streams", out);
  list_streams(dir + "/bench", out);
  list_streams(dir + "/data/reference", out);
  return out;
}

std::vector<uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> trace_columns(const std::string& text, bool drop_ld_buffer_lines) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    size_t tab = 0;
    int tabs = 0;
    for (size_t i = 0; i < line.size(); ++i)
      if (line[i] == '\t' && ++tabs == 3) {
        tab = i;
        break;
      }
    if (tabs == 3) line.resize(tab);
    if (drop_ld_buffer_lines) {
      const size_t t1 = line.find('\t');
      const std::string name = line.substr(t1 + 1, line.find('\t', t1 + 1) - t1 - 1);
      if (name.rfind("LD.coord.", 0) == 0 || name.rfind("LD.normal.", 0) == 0 ||
          name.rfind("LD.color.", 0) == 0)
        continue;
    }
    out.push_back(line);
  }
  return out;
}

std::string first_difference(const std::vector<std::string>& ours,
                             const std::vector<std::string>& reference) {
  const size_t n = std::min(ours.size(), reference.size());
  for (size_t i = 0; i < n; ++i)
    if (ours[i] != reference[i])
      return "line " + std::to_string(i + 1) + ": ours '" + ours[i] + "', reference '" +
             reference[i] + "'";
  if (ours.size() != reference.size())
    return "ours has " + std::to_string(ours.size()) + " lines, the reference " +
           std::to_string(reference.size()) + "; first extra: '" +
           (ours.size() > n ? ours[n] : reference[n]) + "'";
  return "";
}

std::map<std::string, CaseRow> conformance_cases() {
  std::map<std::string, CaseRow> out;
  const std::string dir = shared_dir();
  if (dir.empty()) return out;
  std::istringstream in(read_text(dir + "/conformance/cases.tsv"));
  std::string line;
  std::vector<std::string> header;
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::istringstream ss(l);
    std::string c;
    while (std::getline(ss, c, '\t')) cells.push_back(c);
    return cells;
  };
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    auto cells = split(line);
    if (header.empty()) {
      header = cells;
      continue;
    }
    CaseRow row;
    for (size_t i = 0; i < cells.size() && i < header.size(); ++i) row[header[i]] = cells[i];
    out[cells[0]] = row;
  }
  return out;
}

std::string stem(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  std::string s = slash == std::string::npos ? path : path.substr(slash + 1);
  const size_t dot = s.find('.');
  return dot == std::string::npos ? s : s.substr(0, dot);
}

std::vector<InvalidCase> invalid_cases(const std::string& dir) {
  std::vector<InvalidCase> out;
  std::istringstream in(read_text(dir + "expected.tsv"));
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    InvalidCase e;
    std::string offset;
    std::getline(ls, e.stream, '\t');
    std::getline(ls, e.mesh, '\t');
    std::getline(ls, e.rule, '\t');
    std::getline(ls, e.element, '\t');
    std::getline(ls, offset, '\t');
    e.offset = std::stoul(offset);
    out.push_back(e);
  }
  return out;
}

}  // namespace famc::test
