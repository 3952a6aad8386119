#include "codec/encoder/named_options.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "codec/encoder/segment_encoder.h"
#include "codec/io/file_io.h"

namespace famc::encoder {

namespace {

bool parse_int(const std::string& s, int lo, int hi, int& out) {
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || v < lo || v > hi) return false;
  out = static_cast<int>(v);
  return true;
}

bool parse_double(const std::string& s, double& out) {
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return !s.empty() && *end == '\0' && std::isfinite(out);
}

Status invalid(const std::string& what) {
  return Status(StatusCode::kInvalidArgument, what);
}

}  // namespace

const std::vector<std::string>& named_option_names() {
  static const std::vector<std::string> names = {
      "segment-size", "transform",        "clusters",    "partition", "ratio-weights",
      "q-affine",     "q-coord",          "q-normal",    "q-color",   "ld-auto",
      "ld-layers",    "ld-coded-layers",  "ld-p",        "ld-b",      "ld-pred",
      "snr-layers",   "snr-coded-layers", "normal-pred", "ref-args",  "max-error",
      "target-bpvf",  "threads"};
  return names;
}

bool is_named_option(const std::string& name) {
  const auto& n = named_option_names();
  return std::find(n.begin(), n.end(), name) != n.end();
}

StatusOr<std::vector<int32_t>> read_partition(const std::string& path) {
  FAMC_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, read_file(path));
  std::vector<int32_t> labels;
  std::string word;
  size_t line = 1;
  auto flush = [&]() -> Status {
    if (word.empty()) return Status();
    int k = 0;
    if (!parse_int(word, 0, 1 << 20, k))
      return invalid(path + ":" + std::to_string(line) + ": '" + word + "' is not a cluster id");
    labels.push_back(k);
    word.clear();
    return Status();
  };
  for (uint8_t b : bytes) {
    if (b == '\n' || b == '\r' || b == ' ' || b == '\t') {
      FAMC_TRY(flush());
      if (b == '\n') ++line;
    } else {
      word.push_back(static_cast<char>(b));
    }
  }
  FAMC_TRY(flush());
  return labels;
}

StatusOr<NamedOptionsResult> apply_named_options(
    const std::vector<std::pair<std::string, std::string>>& named, EncodeOptions& o,
    const std::string& prefix) {
  NamedOptionsResult result;
  for (const auto& [name, value] : named)
    if (!is_named_option(name)) return invalid("unknown encoder option '" + prefix + name + "'");
  // The reference's numbers first, so that the named options can refine them.
  for (const auto& [name, value] : named)
    if (name == "ref-args") FAMC_TRY(apply_reference_args(value, o));

  struct IntOption {
    const char* name;
    int lo, hi;
    int* target;
  };
  int ld_auto = o.ld_auto ? 1 : 0;
  const IntOption ints[] = {
      {"segment-size", 1, 1 << 20, &o.segment_size},
      {"q-affine", 1, 30, &o.q_affine},
      {"q-coord", 1, 30, &o.q_coord},
      {"q-normal", 1, 30, &o.q_normal},
      {"q-color", 1, 30, &o.q_color},
      {"ld-auto", 0, 1, &ld_auto},
      {"ld-layers", 1, 16, &o.ld_layers},
      {"ld-coded-layers", 1, 16, &o.ld_coded_layers},
      {"ld-p", -1, 1 << 20, &o.ld_p},
      {"ld-b", 0, 63, &o.ld_b},
      {"snr-layers", 0, 255, &o.snr_layers},
      {"snr-coded-layers", 1, 255, &o.snr_coded_layers},
      {"normal-pred", 0, 3, &o.normal_pred},
      {"threads", 0, 256, &o.threads},
  };
  const std::string* partition = nullptr;
  bool target_bpvf = false;
  for (const auto& [name, v] : named) {
    const std::string flag = prefix + name;
    bool done = false;
    for (const IntOption& i : ints) {
      if (name != i.name) continue;
      if (!parse_int(v, i.lo, i.hi, *i.target))
        return invalid(flag + " takes an integer in [" + std::to_string(i.lo) + ", " +
                       std::to_string(i.hi) + "]");
      done = true;
    }
    if (done || name == "ref-args") continue;
    if (name == "ld-pred") {
      if (v == "auto")
        o.ld_pred = -1;
      else if (!parse_int(v, 0, 4, o.ld_pred))
        return invalid(flag + " is 0..4 or auto");
    } else if (name == "transform") {
      const char* names[] = {"lift", "dct", "ld", "lift+ld", "dct+ld"};
      int t = -2;
      for (int i = 0; i < 5; ++i)
        if (v == names[i] || v == std::to_string(i)) t = i;
      if (v == "auto") t = -1;
      if (t == -2) return invalid(flag + " is lift, dct, ld, lift+ld, dct+ld or auto");
      o.transform = t;
    } else if (name == "clusters") {
      if (v == "auto")
        o.clusters = 0;
      else if (!parse_int(v, 1, 1 << 16, o.clusters))
        return invalid(flag + " is a count (1 or more) or auto");
      o.partition.clear();
    } else if (name == "partition") {
      partition = &v;  // read last: a partition given wins over a cluster count
    } else if (name == "ratio-weights") {
      if (!parse_double(v, o.ratio_weights) || o.ratio_weights < 0 || o.ratio_weights > 1)
        return invalid(flag + " is a fraction in [0, 1]");
    } else if (name == "max-error") {
      std::string e = v;
      result.relative_max_error = !e.empty() && e.back() == '%';
      if (result.relative_max_error) e.pop_back();
      if (!parse_double(e, o.max_error) || o.max_error <= 0)
        return invalid(flag + " is a positive number, or a percentage of the diagonal");
    } else if (name == "target-bpvf") {
      if (!parse_double(v, o.target_bpvf) || o.target_bpvf <= 0)
        return invalid(flag + " is a positive number of bits");
      target_bpvf = true;
    }
  }
  o.ld_auto = ld_auto == 1;
  if (target_bpvf && o.max_error > 0)
    return invalid("give " + prefix + "max-error or " + prefix + "target-bpvf, not both");
  if (partition) {
    FAMC_ASSIGN_OR_RETURN(o.partition, read_partition(*partition));
  }
  return result;
}

void resolve_relative_error(const NamedOptionsResult& r, const std::vector<Vec3f>& first_frame,
                            EncodeOptions& o) {
  if (r.relative_max_error) o.max_error *= bounding_box_diagonal(first_frame) / 100.0;
}

}  // namespace famc::encoder
