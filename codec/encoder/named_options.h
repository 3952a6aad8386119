// The encoder's options by name: `famc encode`'s flags without the leading dashes
// ("segment-size" "8", "transform" "dct", ...). The command line and the conformance
// harness's encode cases (<encoder-options segment-size="8" .../>) both parse them here, so
// that an attribute means exactly what the flag means.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "codec/encoder/encoder.h"
#include "codec/status.h"

namespace famc::encoder {

// segment-size transform clusters partition ratio-weights q-affine q-coord q-normal q-color
// ld-auto ld-layers ld-coded-layers ld-p ld-b ld-pred snr-layers snr-coded-layers normal-pred
// ref-args max-error target-bpvf threads.
const std::vector<std::string>& named_option_names();
bool is_named_option(const std::string& name);

struct NamedOptionsResult {
  // max-error was given as "E%": options.max_error is E percent of the bounding-box diagonal
  // of the animation's first frame, which the caller applies with resolve_relative_error().
  bool relative_max_error = false;
};

// Applies (name, value) pairs to `o`: ref-args first (the reference's 18 numbers), then the
// others in order, refining them. `partition` is the path of a file of cluster ids (one per
// vertex, blank-separated), read here. Errors (kInvalidArgument) name the option as
// `prefix` + name ("--segment-size takes an integer in [1, 1048576]").
StatusOr<NamedOptionsResult> apply_named_options(
    const std::vector<std::pair<std::string, std::string>>& named, EncodeOptions& o,
    const std::string& prefix = "");

// max_error from a percentage of the diagonal of `first_frame` to a distance.
void resolve_relative_error(const NamedOptionsResult& r, const std::vector<Vec3f>& first_frame,
                            EncodeOptions& o);

// Cluster ids, one per vertex, separated by blanks or line ends.
StatusOr<std::vector<int32_t>> read_partition(const std::string& path);

}  // namespace famc::encoder
