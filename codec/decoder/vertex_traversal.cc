#include "codec/decoder/vertex_traversal.h"

#include <algorithm>

namespace famc::decoder {

std::vector<int32_t> vertex_traversal(const std::vector<Face>& faces,
                                      const std::vector<int32_t>& labels) {
  const size_t n = labels.size();
  // Directed neighbour lists in insertion order, as compressed rows: count, place, dedupe.
  std::vector<uint32_t> start(n + 1, 0);
  for (const Face& f : faces)
    for (int i = 0; i < 3; ++i) ++start[static_cast<size_t>(f[i]) + 1];
  for (size_t v = 0; v < n; ++v) start[v + 1] += start[v];
  std::vector<int32_t> nbr(start[n]);
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  for (const Face& f : faces)
    for (int i = 0; i < 3; ++i) {
      const size_t a = static_cast<size_t>(f[i]);
      const int32_t b = f[(i + 1) % 3];
      const int32_t* first = nbr.data() + start[a];
      const int32_t* last = nbr.data() + fill[a];
      if (std::find(first, last, b) == last) nbr[fill[a]++] = b;
    }
  std::vector<int32_t> order;
  order.reserve(n);
  std::vector<char> visited(n, 0);
  for (size_t seed = 0; seed < n; ++seed) {
    if (visited[seed]) continue;
    const int32_t cluster = labels[seed];
    size_t head = order.size();
    order.push_back(static_cast<int32_t>(seed));
    visited[seed] = 1;
    // `order` doubles as the FIFO: vertices leave it in the order they were queued.
    while (head < order.size()) {
      const size_t v = static_cast<size_t>(order[head++]);
      for (uint32_t i = start[v]; i < fill[v]; ++i) {
        const size_t a = static_cast<size_t>(nbr[i]);
        if (labels[a] == cluster && !visited[a]) {
          visited[a] = 1;
          order.push_back(static_cast<int32_t>(a));
        }
      }
    }
  }
  return order;
}

}  // namespace famc::decoder
