#include "codec/ld/connectivity.h"

#include <algorithm>
#include <cstdlib>
#include <string>

#include "codec/coverage/coverage.h"

namespace famc::ld {
namespace {

bool contains(const Face& f, int32_t v) {
  return f[0] == v || f[1] == v || f[2] == v;
}

void replace_vertex(Face& f, int32_t from, int32_t to) {
  for (int32_t& x : f) {
    if (x == from) x = to;
  }
}

void insert_sorted(std::vector<int32_t>& list, int32_t value) {
  list.insert(std::upper_bound(list.begin(), list.end(), value), value);
}

}  // namespace

DecimationMesh::DecimationMesh(const std::vector<Face>& faces, int32_t num_vertices)
    : faces_(faces),
      face_removed_(faces.size(), 0),
      vertex_removed_(static_cast<size_t>(num_vertices), 0),
      incident_(static_cast<size_t>(num_vertices)) {
  // One entry per corner, so the lists come out sorted and a degenerate face counts twice.
  // Sized first: one allocation a vertex, not one a doubling.
  std::vector<int32_t> degree(static_cast<size_t>(num_vertices), 0);
  for (const Face& face : faces_)
    for (int32_t v : face) ++degree[static_cast<size_t>(v)];
  for (size_t v = 0; v < incident_.size(); ++v)
    incident_[v].reserve(static_cast<size_t>(degree[v]));
  for (size_t f = 0; f < faces_.size(); ++f) {
    for (int32_t v : faces_[f]) incident_[v].push_back(static_cast<int32_t>(f));
  }
}

DecimationMesh::Wedge DecimationMesh::wedge(int32_t f, int32_t anchor) const {
  const Face& a = faces_[f];
  for (int i = 0; i < 3; ++i) {
    if (a[i] == anchor) return {f, a[(i + 1) % 3], a[(i + 2) % 3], true};
  }
  return {f, -1, -1, false};
}

void DecimationMesh::wedges(const std::vector<int32_t>& faces, int32_t anchor,
                            std::vector<Wedge>& out) const {
  out.clear();
  for (int32_t f : faces) out.push_back(wedge(f, anchor));
}

// Grows a fan from the first wedge: first CCW (always taking the first listed wedge that continues
// it), then CW at its front. Reorders `fan` only when that takes every wedge. The chains are
// written in place in scratch arrays (the fans of a mesh are a few wedges, and this is most of
// the decomposition's time).
bool DecimationMesh::order_fan(std::vector<Wedge>& fan) const {
  if (fan.empty()) return false;
  const size_t n = fan.size();
  std::vector<uint8_t>& added = fan_added_;
  std::vector<size_t>& forward = fan_forward_;
  std::vector<size_t>& backward = fan_backward_;  // prepended wedges, nearest first
  added.assign(n, 0);
  forward.resize(n);
  backward.resize(n);
  size_t nf = 1, nb = 0;
  forward[0] = 0;
  added[0] = 1;
  // Appends to `chain` the first wedge not yet taken that follows `end` (next(end, wedge)).
  auto grow = [&](size_t end, auto next, std::vector<size_t>& chain, size_t& length) {
    for (size_t i = 0; i < n; ++i)
      if (!added[i] && next(fan[end], fan[i])) {
        chain[length++] = i;
        added[i] = 1;
        return true;
      }
    return false;
  };
  while (grow(forward[nf - 1], ccw_next, forward, nf)) {
  }
  while (nf + nb < n && grow(nb ? backward[nb - 1] : forward[0], cw_next, backward, nb)) {
  }
  if (nf + nb != n) return false;
  std::vector<Wedge>& ordered = fan_ordered_;
  ordered.resize(n);
  size_t at = 0;
  for (size_t k = nb; k-- > 0;) ordered[at++] = fan[backward[k]];
  for (size_t k = 0; k < nf; ++k) ordered[at++] = fan[forward[k]];
  fan.swap(ordered);
  return true;
}

bool DecimationMesh::is_closed_fan(const std::vector<Wedge>& fan) {
  if (fan.empty()) return false;
  for (size_t k = 0; k + 1 < fan.size(); ++k) {
    if (!ccw_next(fan[k], fan[k + 1])) return false;
  }
  return ccw_next(fan.back(), fan.front());
}

bool DecimationMesh::fan_ring(int32_t v, std::vector<int32_t>& ring) const {
  ring.clear();
  std::vector<Wedge>& fan = fan_wedges_;
  wedges(incident_[v], v, fan);
  const bool ordered = order_fan(fan);
  const bool closed = is_closed_fan(fan);
  keep_closed(v, closed);
  if (!ordered) return false;
  for (const Wedge& w : fan) ring.push_back(w.left);
  // An open fan also ends with the far vertex of its last face.
  if (closed) {
    FAMC_COVER(kLdRingClosed);
  } else {
    FAMC_COVER(kLdRingOpen);
    ring.push_back(fan.back().right);
  }
  return true;
}

void DecimationMesh::sorted_ring(int32_t v, std::vector<int32_t>& ring) const {
  ring.clear();
  for (int32_t f : incident_[v]) {
    for (int32_t w : faces_[f]) {
      if (w != v) ring.push_back(w);
    }
  }
  std::sort(ring.begin(), ring.end());
  ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
}

bool DecimationMesh::one_ring(int32_t v, std::vector<int32_t>& ring) const {
  if (fan_ring(v, ring)) return true;
  FAMC_COVER(kLdRingFallback);
  sorted_ring(v, ring);
  return false;
}

bool DecimationMesh::are_neighbours(int32_t v, int32_t w) const {
  if (v == w) return false;
  for (int32_t f : incident_[v]) {
    if (contains(faces_[f], w)) return true;
  }
  return false;
}

void DecimationMesh::edge_neighbours(int32_t f, std::vector<int32_t>& out) const {
  out.clear();
  const Face& a = faces_[f];
  for (int32_t v : a) {
    for (int32_t g : incident_[v]) {
      // Counts equal (corner, corner) pairs, as the reference does: a duplicate face (3) is not
      // a neighbour, nor is f itself (3, or 5 or 9 when degenerate).
      if (g == f) continue;
      const Face& b = faces_[g];
      int shared = 0;
      for (int32_t x : a) shared += (x == b[0]) + (x == b[1]) + (x == b[2]);
      if (shared == 2) out.push_back(g);
    }
  }
  std::sort(out.begin(), out.end());
}

std::vector<Face> DecimationMesh::live_faces() const {
  std::vector<Face> out;
  out.reserve(faces_.size());
  for (size_t f = 0; f < faces_.size(); ++f) {
    if (!face_removed_[f]) out.push_back(faces_[f]);
  }
  return out;
}

bool DecimationMesh::regular_allowed(int32_t v, size_t valence, int32_t target) const {
  if (!are_neighbours(v, target) || valence != 6) return false;
  return fan_closed(v);
}

bool DecimationMesh::fan_closed(int32_t v) const {
  if (closed_vertex_ == v && closed_at_ == changes_) return closed_;
  // The fan order is used when it exists; otherwise the faces stay in index order.
  std::vector<Wedge>& fan = fan_wedges_;
  wedges(incident_[v], v, fan);
  order_fan(fan);
  const bool closed = is_closed_fan(fan);
  keep_closed(v, closed);
  return closed;
}

void DecimationMesh::keep_closed(int32_t v, bool closed) const {
  closed_vertex_ = v;
  closed_ = closed;
  closed_at_ = changes_;
}

int32_t DecimationMesh::ring_cost(int32_t v, const std::vector<int32_t>& ring, int32_t target,
                                  bool regular) const {
  // The ring rotated to start at the first occurrence of target.
  const size_t n = ring.size();
  const size_t start =
      static_cast<size_t>(std::find(ring.begin(), ring.end(), target) - ring.begin());
  int32_t cost = 0;
  for (size_t k = 0; k < n; ++k) {
    int32_t excess = degree(ring[(start + k) % n]) - 6;
    if (regular) {
      excess += (k % 2 == 0) ? 1 : -1;
    } else {
      if (k == 0) excess += degree(v) - 4;
      if (k == 1) excess -= 1;
      if (k == n - 1) excess -= 1;
    }
    cost += std::abs(excess);
  }
  return cost;
}

int32_t DecimationMesh::collapse_cost(int32_t v, int32_t mode) const {
  std::vector<int32_t> ring;
  one_ring(v, ring);
  return collapse_cost(v, ring, mode);
}

int32_t DecimationMesh::regular_cost(int32_t v, int32_t mode) const {
  std::vector<int32_t> ring;
  one_ring(v, ring);
  return regular_cost(v, ring, mode);
}

int32_t DecimationMesh::collapse_cost(int32_t v, const std::vector<int32_t>& ring,
                                      int32_t mode) const {
  if (ring.size() < 3 || mode < 0 || static_cast<size_t>(mode) >= ring.size()) return -1;
  const int32_t target = ring[mode];
  if (!are_neighbours(v, target)) return -1;
  return ring_cost(v, ring, target, false);
}

int32_t DecimationMesh::regular_cost(int32_t v, const std::vector<int32_t>& ring,
                                     int32_t mode) const {
  if (mode != kRegularOntoRing1 && mode != kRegularOntoRing0) return -1;
  if (ring.size() != 6) return -1;
  // The reference prices mode 6 with ring[0] and mode 7 with ring[1], the opposite of the
  // vertex each mode collapses onto (simplify); reproduced because it decides the mode.
  const int32_t target = (mode == kRegularOntoRing1) ? ring[0] : ring[1];
  if (!regular_allowed(v, ring.size(), target)) return -1;
  return ring_cost(v, ring, target, true);
}

StatusOr<bool> DecimationMesh::simplify(int32_t v, int32_t mode) {
  if (v < 0 || v >= num_vertices()) return false;
  std::vector<int32_t> ring;
  one_ring(v, ring);
  return simplify(v, mode, ring);
}

StatusOr<bool> DecimationMesh::simplify(int32_t v, int32_t mode, const std::vector<int32_t>& ring) {
  if (ring.size() == 6) {
    if (mode == kRegularOntoRing1 || mode == kRegularOntoRing0) {
      FAMC_ASSIGN_OR_RETURN(const bool done,
                            regular(v, ring.size(), ring[mode == kRegularOntoRing1 ? 1 : 0]));
      if (done && mode == kRegularOntoRing1) FAMC_COVER(kLdRegular6);
      if (done && mode == kRegularOntoRing0) FAMC_COVER(kLdRegular7);
      return done;
    }
  }
  if (mode < 0 || static_cast<size_t>(mode) >= ring.size()) return false;
  const bool done = collapse(v, ring[mode]);
  if (done) FAMC_COVER(kLdCollapse);
  return done;
}

bool DecimationMesh::degenerate(int32_t f) const {
  const Face& a = faces_[f];
  return a[0] == a[1] || a[0] == a[2] || a[1] == a[2];
}

void DecimationMesh::unlink_face(int32_t f) {
  ++changes_;
  for (int32_t v : faces_[f]) {
    std::vector<int32_t>& list = incident_[v];
    list.erase(std::remove(list.begin(), list.end(), f), list.end());
  }
}

void DecimationMesh::remove_face(int32_t f) {
  if (face_removed_[f]) return;
  face_removed_[f] = 1;
  unlink_face(f);
}

// Half-edge collapse of v onto target: v's faces take target's index, and the faces that then
// name target twice are removed. Faces that become duplicates of others are kept.
bool DecimationMesh::collapse(int32_t v, int32_t target) {
  if (!are_neighbours(v, target)) return false;
  ++changes_;
  for (int32_t f : incident_[v]) replace_vertex(faces_[f], v, target);
  std::vector<int32_t>& list = incident_[target];
  list.insert(list.end(), incident_[v].begin(), incident_[v].end());
  // The reference removes while it scans the (not yet sorted) merged list by index, so the entry
  // after each removed face is skipped; kept, since it can leave a degenerate face in place.
  for (size_t i = 0; i < list.size(); ++i) {
    const int32_t f = list[i];
    if (degenerate(f)) remove_face(f);
  }
  incident_[v].clear();
  vertex_removed_[v] = 1;
  std::sort(list.begin(), list.end());
  return true;
}

StatusOr<bool> DecimationMesh::regular(int32_t v, size_t valence, int32_t target) {
  if (!regular_allowed(v, valence, target)) return false;
  const std::vector<int32_t> old_fan = incident_[v];
  if (!collapse(v, target)) return false;
  std::vector<Wedge> fan;
  for (int32_t f : old_fan) {
    if (!face_removed_[f]) fan.push_back(wedge(f, target));
  }
  order_fan(fan);
  if (fan.size() == 4) FAMC_TRY(flip(fan[1].face, fan[2].face, target));
  return true;
}

// Turns the faces (a, p, q), (a, q, r) that follow each other CCW around a into (a, p, r) and
// (p, q, r), each keeping its index.
Status DecimationMesh::flip(int32_t f0, int32_t f1, int32_t anchor) {
  if (!ccw_next(wedge(f0, anchor), wedge(f1, anchor))) {
    return Status(StatusCode::kUnsupported,
                  "layered decomposition: the regular retriangulation around vertex " +
                      std::to_string(anchor) + " needs faces " + std::to_string(f0) + " and " +
                      std::to_string(f1) + " to follow each other in its fan (non-manifold mesh)");
  }
  unlink_face(f0);
  unlink_face(f1);
  const Wedge a = wedge(f0, anchor);
  const Wedge b = wedge(f1, anchor);
  replace_vertex(faces_[f0], a.right, b.right);
  replace_vertex(faces_[f1], anchor, a.left);
  for (int32_t w : faces_[f0]) insert_sorted(incident_[w], f0);
  for (int32_t w : faces_[f1]) insert_sorted(incident_[w], f1);
  ++changes_;
  return Status::ok_status();
}

}  // namespace famc::ld
