// The triangle connectivity that the layered decomposition decimates: faces keep their index
// for life (a removed face is only flagged), and each vertex keeps the sorted list of the faces
// that use it. Every query and operation follows the reference software's SConnectivity exactly,
// quirks included (see the notes at each function), because the decimation is normative.
#pragma once

#include <cstdint>
#include <vector>

#include "codec/mesh/static_mesh.h"
#include "codec/status.h"

namespace famc::ld {

// Simplification modes of one vertex: 0..valence-1 collapse it onto ring[mode]; for valence 6,
// kRegularOntoRing1 / kRegularOntoRing0 collapse it onto ring[1] / ring[0] and then flip the
// middle edge of the remaining fan (the "regular" 4-triangle retriangulation).
inline constexpr int32_t kRegularOntoRing1 = 6;
inline constexpr int32_t kRegularOntoRing0 = 7;

class DecimationMesh {
 public:
  // `faces` must only name vertices in [0, num_vertices).
  DecimationMesh(const std::vector<Face>& faces, int32_t num_vertices);

  int32_t num_vertices() const { return static_cast<int32_t>(incident_.size()); }
  int32_t num_faces() const { return static_cast<int32_t>(faces_.size()); }
  const Face& face(int32_t f) const { return faces_[f]; }
  bool face_removed(int32_t f) const { return face_removed_[f] != 0; }
  bool vertex_removed(int32_t v) const { return vertex_removed_[v] != 0; }
  // Sorted; a face that names v twice (degenerate input) is listed twice.
  const std::vector<int32_t>& incident_faces(int32_t v) const { return incident_[v]; }
  // The number of incident faces (not of neighbours: a boundary vertex has one more neighbour).
  int32_t degree(int32_t v) const { return static_cast<int32_t>(incident_[v].size()); }

  // The 1-ring in fan order when the incident faces make one fan (true), else the sorted set of
  // the vertices of the incident faces (false). `ring` is overwritten.
  bool one_ring(int32_t v, std::vector<int32_t>& ring) const;

  // Faces sharing exactly two vertex pairs with f, sorted (possibly with repeats).
  void edge_neighbours(int32_t f, std::vector<int32_t>& out) const;
  // The faces not removed, in index order, with their current vertices.
  std::vector<Face> live_faces() const;

  // Costs of a mode (sum over the new ring of |degree - 6|), -1 when the mode is not allowed.
  // The overloads with `ring` take one_ring(v) already computed.
  int32_t collapse_cost(int32_t v, int32_t mode) const;
  int32_t regular_cost(int32_t v, int32_t mode) const;
  int32_t collapse_cost(int32_t v, const std::vector<int32_t>& ring, int32_t mode) const;
  int32_t regular_cost(int32_t v, const std::vector<int32_t>& ring, int32_t mode) const;

  // Applies a mode: true when applied, false when not allowed (nothing changes then); an error
  // when the neighbourhood is too broken for the regular retriangulation.
  StatusOr<bool> simplify(int32_t v, int32_t mode);
  StatusOr<bool> simplify(int32_t v, int32_t mode, const std::vector<int32_t>& ring);

 private:
  // A face seen from one of its vertices: rotated to start at its first occurrence of the anchor,
  // it reads (anchor, left, right). `valid` is false when the face lacks the anchor.
  struct Wedge {
    int32_t face;
    int32_t left;
    int32_t right;
    bool valid;
  };
  Wedge wedge(int32_t f, int32_t anchor) const;
  void wedges(const std::vector<int32_t>& faces, int32_t anchor, std::vector<Wedge>& out) const;
  // g follows f counter-clockwise (clockwise) around their common anchor.
  static bool ccw_next(const Wedge& f, const Wedge& g) {
    return f.valid && g.valid && f.right == g.left && f.left != g.right;
  }
  static bool cw_next(const Wedge& f, const Wedge& g) {
    return f.valid && g.valid && f.left == g.right && f.right != g.left;
  }
  bool order_fan(std::vector<Wedge>& fan) const;
  static bool is_closed_fan(const std::vector<Wedge>& fan);
  void sorted_ring(int32_t v, std::vector<int32_t>& ring) const;
  bool fan_ring(int32_t v, std::vector<int32_t>& ring) const;
  bool are_neighbours(int32_t v, int32_t w) const;
  // Whether v's fan (ordered where it can be) is closed: what the regular mode needs. Kept for
  // the last vertex asked (or whose ring was made) until the mesh changes: choosing a mode
  // and applying it ask it three times in a row.
  bool fan_closed(int32_t v) const;
  void keep_closed(int32_t v, bool closed) const;
  bool regular_allowed(int32_t v, size_t valence, int32_t target) const;
  int32_t ring_cost(int32_t v, const std::vector<int32_t>& ring, int32_t target,
                    bool regular) const;

  bool collapse(int32_t v, int32_t target);
  StatusOr<bool> regular(int32_t v, size_t valence, int32_t target);
  Status flip(int32_t f0, int32_t f1, int32_t anchor);
  void remove_face(int32_t f);
  void unlink_face(int32_t f);
  bool degenerate(int32_t f) const;

  std::vector<Face> faces_;
  std::vector<uint8_t> face_removed_;
  std::vector<uint8_t> vertex_removed_;
  std::vector<std::vector<int32_t>> incident_;
  // Scratch space of order_fan and fan_ring, kept to spare allocations (not thread-safe).
  mutable std::vector<Wedge> fan_wedges_, fan_ordered_;
  mutable std::vector<size_t> fan_forward_, fan_backward_;
  mutable std::vector<uint8_t> fan_added_;
  uint64_t changes_ = 0;  // counts the changes to faces_ and incident_
  mutable int32_t closed_vertex_ = -1;
  mutable bool closed_ = false;
  mutable uint64_t closed_at_ = 0;
};

}  // namespace famc::ld
