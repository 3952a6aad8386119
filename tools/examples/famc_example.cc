// famc_example [INPUT [OUT.famc]]: reads an animation (default: a small synthetic flag),
// encodes it in DCT mode within 0.1% of its bounding-box diagonal, decodes the stream, prints
// the largest coordinate error and the first lines of the stream's trace, and writes the
// stream when OUT is given. Built against the installed package (find_package(famc)).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "codec/famc.h"
#include "codec/io/file_io.h"
#include "codec/mesh/synthetic_animation.h"

int main(int argc, char** argv) {
  auto anim = argc > 1 ? famc::read_animation(argv[1])
                       : famc::synthetic_animation("flag", famc::SyntheticOptions());
  if (!anim.ok()) {
    std::fprintf(stderr, "famc_example: %s\n", anim.status().message().c_str());
    return 1;
  }

  // The error bound from the first frame's bounding box.
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (const famc::Vec3f& v : anim->mesh.coords)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], v[k]), hi[k] = std::max(hi[k], v[k]);
  const double diagonal = std::hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);

  famc::EncodeSettings settings;
  settings.transform = famc::Transform::kDct;
  settings.max_error = 0.001 * diagonal;
  auto stream = famc::encode(*anim, settings);
  if (!stream.ok()) {
    std::fprintf(stderr, "famc_example: encode: %s\n", stream.status().message().c_str());
    return 1;
  }
  auto decoded = famc::decode(*stream, anim->mesh);
  if (!decoded.ok()) {
    std::fprintf(stderr, "famc_example: decode: %s\n", decoded.status().message().c_str());
    return 1;
  }
  double max_error = 0;
  for (size_t i = 0; i < anim->coords.size(); ++i)
    max_error = std::max(max_error, double(std::fabs(anim->coords[i] - decoded->coords[i])));

  auto trace = famc::trace(*stream, &anim->mesh);
  if (!trace.ok()) {
    std::fprintf(stderr, "famc_example: trace: %s\n", trace.status().message().c_str());
    return 1;
  }
  std::printf("famc %s: %zu vertices, %zu frames, %zu bytes, max error %.6g (bound %.6g)\n",
              famc::version(), anim->vertices(), decoded->frames, stream->size(), max_error,
              settings.max_error);
  size_t at = 0;
  for (int line = 0; line < 3 && at < trace->size(); ++line) {
    const size_t end = trace->find('\n', at);
    std::printf("  %s\n", trace->substr(at, end - at).c_str());
    at = end == std::string::npos ? trace->size() : end + 1;
  }
  if (argc > 2) {
    if (famc::Status st = famc::write_file_atomic(argv[2], *stream); !st.ok()) {
      std::fprintf(stderr, "famc_example: %s\n", st.message().c_str());
      return 1;
    }
  }
  return max_error <= settings.max_error ? 0 : 1;
}
