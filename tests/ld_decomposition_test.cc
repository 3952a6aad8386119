// The layered decomposition (codec/ld): hand-worked results on small meshes, the rules'
// invariants, the errors, and the reference decoder's LD symbols (vertexLayer, layer vertices,
// from counts) of every LD case of ../shared/conformance, plus the bench mesh's layer sizes.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "codec/entropy/ld_side_info_coder.h"
#include "codec/famc_stream.h"
#include "codec/ld/connectivity.h"
#include "codec/ld/layered_decomposition.h"
#include "codec/ld/simplification.h"
#include "codec/mesh/mesh_io.h"
#include "tests/symbols_util.h"
#include "tests/test_util.h"

namespace famc {
namespace {

using Ids = std::vector<int32_t>;

StaticMesh mesh_of(size_t vertices, std::vector<Face> faces) {
  StaticMesh m;
  m.coords.assign(vertices, Vec3f{0, 0, 0});
  m.faces = std::move(faces);
  return m;
}

// 0 = +z, 1 = +x, 2 = +y, 3 = -x, 4 = -y, 5 = -z; faces CCW from outside.
StaticMesh octahedron() {
  return mesh_of(
      6, {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 1}, {5, 2, 1}, {5, 3, 2}, {5, 4, 3}, {5, 1, 4}});
}

// 3x3 vertices (id = 3 row + column), two CCW triangles per cell: an open patch.
StaticMesh grid3x3() {
  return mesh_of(
      9, {{0, 1, 4}, {0, 4, 3}, {1, 2, 5}, {1, 5, 4}, {3, 4, 7}, {3, 7, 6}, {4, 5, 8}, {4, 8, 7}});
}

StaticMesh icosahedron() {
  return mesh_of(
      12, {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
           {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
           {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}});
}

Ids from_counts(const LDLayer& layer) {
  Ids counts;
  for (const auto& f : layer.from) counts.push_back(static_cast<int32_t>(f.size()));
  return counts;
}

// Every vertex in exactly one layer that agrees with vertexLayer, and every 'from' vertex decoded
// before (layers 0..L-1 in order): what the reference's isConsistent checks (it is not run when
// decoding).
void expect_consistent(const LayeredDecomposition& ld, size_t num_vertices) {
  ASSERT_EQ(ld.vertexLayer.size(), num_vertices);
  std::vector<int> seen(num_vertices, 0);
  std::vector<uint8_t> decoded(num_vertices, 0);
  for (size_t l = 0; l < ld.layers.size(); ++l) {
    const LDLayer& layer = ld.layers[l];
    ASSERT_EQ(layer.vertices.size(), layer.from.size());
    for (size_t k = 0; k < layer.vertices.size(); ++k) {
      const int32_t v = layer.vertices[k];
      EXPECT_EQ(ld.vertexLayer[v], static_cast<int32_t>(l));
      ++seen[v];
      for (int32_t w : layer.from[k]) {
        // A degenerate input face (v v x) puts v in its own 1-ring; the reference keeps it.
        if (w == v && l > 0) continue;
        EXPECT_TRUE(decoded[w]) << "layer " << l << " vertex " << v << " from " << w;
      }
      decoded[v] = 1;
    }
  }
  for (size_t v = 0; v < num_vertices; ++v) {
    EXPECT_EQ(seen[v], ld.vertexLayer[v] < 0 ? 0 : 1) << "vertex " << v;
  }
}

TEST(LdDecomposition, OctahedronOneLayerIsTheFaceTraversal) {
  auto ld = decompose_from_connectivity(octahedron(), 1);
  ASSERT_TRUE(ld.ok()) << ld.status().message();
  ASSERT_EQ(ld->layers.size(), 1u);
  EXPECT_EQ(ld->layers[0].vertices, (Ids{0, 1, 2, 3, 4, 5}));
  // 1-rings (CCW from the smallest incident face): 0 [1 2 3 4], 1 [2 0 4 5], 2 [0 1 5 3],
  // 3 [0 2 5 4], 4 [0 3 5 1], 5 [2 1 4 3]; 'from' keeps the entries already coded.
  EXPECT_EQ(ld->layers[0].from,
            (std::vector<Ids>{{}, {0}, {0, 1}, {0, 2}, {0, 3, 1}, {2, 1, 4, 3}}));
  EXPECT_EQ(ld->vertexLayer, (Ids{0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(ld->layers[0].faces, octahedron().faces);
}

TEST(LdDecomposition, OctahedronTwoLayers) {
  auto ld = decompose_from_connectivity(octahedron(), 2);
  ASSERT_TRUE(ld.ok()) << ld.status().message();
  // Patches 0 and 5 (1..4 touch 0's faces). Every collapse of 0 costs 10: mode 0, onto 1; faces 0
  // and 3 degenerate. Then 5 (ring [2 1 4 3], all costs 12) collapses onto 2: a tetrahedron.
  EXPECT_EQ(ld->vertexLayer, (Ids{1, 0, 0, 0, 0, 1}));
  EXPECT_EQ(ld->layers[1].vertices, (Ids{5, 0}));  // removal order reversed
  EXPECT_EQ(ld->layers[1].from, (std::vector<Ids>{{2, 1, 4, 3}, {1, 2, 3, 4}}));
  EXPECT_EQ(ld->layers[1].faces, octahedron().faces);
  EXPECT_EQ(ld->layers[0].faces, (std::vector<Face>{{1, 2, 3}, {1, 3, 4}, {2, 4, 3}, {2, 1, 4}}));
  // Tetrahedron rings: 1 [2 3 4], 2 [3 1 4], 3 [1 2 4], 4 [1 3 2].
  EXPECT_EQ(ld->layers[0].vertices, (Ids{1, 2, 3, 4}));
  EXPECT_EQ(ld->layers[0].from, (std::vector<Ids>{{}, {1}, {1, 2}, {1, 3, 2}}));
  expect_consistent(*ld, 6);
}

TEST(LdDecomposition, OctahedronThreeAndFourLayers) {
  auto ld = decompose_from_connectivity(octahedron(), 3);
  ASSERT_TRUE(ld.ok()) << ld.status().message();
  // The tetrahedron loses 1 (onto 2); two faces (2 3 4), (2 4 3) remain, sharing three vertices:
  // no fan, so the rings are sorted sets, and the faces are not neighbours.
  EXPECT_EQ(ld->vertexLayer, (Ids{2, 1, 0, 0, 0, 2}));
  EXPECT_EQ(ld->layers[2].vertices, (Ids{5, 0}));
  EXPECT_EQ(ld->layers[1].vertices, (Ids{1}));
  EXPECT_EQ(ld->layers[1].from, (std::vector<Ids>{{2, 3, 4}}));
  EXPECT_EQ(ld->layers[1].faces, (std::vector<Face>{{1, 2, 3}, {1, 3, 4}, {2, 4, 3}, {2, 1, 4}}));
  EXPECT_EQ(ld->layers[0].faces, (std::vector<Face>{{2, 3, 4}, {2, 4, 3}}));
  EXPECT_EQ(ld->layers[0].vertices, (Ids{2, 3, 4}));
  EXPECT_EQ(ld->layers[0].from, (std::vector<Ids>{{}, {2}, {2, 3}}));
  expect_consistent(*ld, 6);

  // Vertices with two faces are never patch centres: the fourth pass removes nothing.
  auto ld4 = decompose_from_connectivity(octahedron(), 4);
  ASSERT_TRUE(ld4.ok()) << ld4.status().message();
  EXPECT_TRUE(ld4->layers[1].vertices.empty());
  EXPECT_EQ(ld4->layers[1].faces, ld4->layers[0].faces);
  EXPECT_EQ(ld4->layers[2].vertices, (Ids{1}));
  EXPECT_EQ(ld4->layers[3].vertices, (Ids{5, 0}));
  EXPECT_EQ(ld4->layers[0].vertices, (Ids{2, 3, 4}));
  expect_consistent(*ld4, 6);
}

TEST(LdDecomposition, OpenGridPatch) {
  auto one = decompose_from_connectivity(grid3x3(), 1);
  ASSERT_TRUE(one.ok()) << one.status().message();
  EXPECT_EQ(one->layers[0].vertices, (Ids{0, 1, 4, 3, 5, 7, 2, 8, 6}));

  auto ld = decompose_from_connectivity(grid3x3(), 2);
  ASSERT_TRUE(ld.ok()) << ld.status().message();
  // Patches 1 and 3 (boundary vertices with three faces; 0 has two, 4 touches 1's faces). Their
  // open rings are [2 5 4 0] and [0 4 7 6]; every mode costs 15, so both collapse onto ring[0].
  EXPECT_EQ(ld->vertexLayer, (Ids{0, 1, 0, 1, 0, 0, 0, 0, 0}));
  EXPECT_EQ(ld->layers[1].vertices, (Ids{3, 1}));
  EXPECT_EQ(ld->layers[1].from, (std::vector<Ids>{{0, 4, 7, 6}, {2, 5, 4, 0}}));
  EXPECT_EQ(ld->layers[0].faces,
            (std::vector<Face>{{0, 2, 4}, {2, 5, 4}, {0, 4, 7}, {0, 7, 6}, {4, 5, 8}, {4, 8, 7}}));
  EXPECT_EQ(ld->layers[0].vertices, (Ids{0, 2, 4, 5, 7, 8, 6}));
  // Open fans start at their CW-most face and end with its last face's far vertex, e.g.
  // 2 [5 4 0], 7 [6 0 4 8].
  EXPECT_EQ(ld->layers[0].from,
            (std::vector<Ids>{{}, {0}, {0, 2}, {4, 2}, {0, 4}, {7, 4, 5}, {0, 7}}));
  expect_consistent(*ld, 9);
}

TEST(LdDecomposition, DuplicatedFaceKeepsRepeatedRingEntries) {
  StaticMesh mesh = octahedron();
  mesh.faces.push_back({0, 1, 2});  // face 8 duplicates face 0
  auto ld = decompose_from_connectivity(mesh, 1);
  ASSERT_TRUE(ld.ok()) << ld.status().message();
  // Face 8 shares three vertices with face 0, so it is nobody's neighbour; it comes in as a seed
  // and adds nothing. Around 0, 1 and 2 it extends the fan once more, which is then open: ring(0)
  // = [1 2 3 4 1 2], ring(1) = [2 0 4 5 2 0], ring(2) = [0 1 5 3 0 1].
  EXPECT_EQ(ld->layers[0].vertices, (Ids{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(ld->layers[0].from,
            (std::vector<Ids>{{}, {0, 0}, {0, 1, 0, 1}, {0, 2}, {0, 3, 1}, {2, 1, 4, 3}}));
  for (int L = 2; L <= 5; ++L) {
    auto deeper = decompose_from_connectivity(mesh, L);
    ASSERT_TRUE(deeper.ok()) << deeper.status().message();
    expect_consistent(*deeper, 6);
  }
}

TEST(LdDecomposition, IcosahedronInvariants) {
  const StaticMesh mesh = icosahedron();
  size_t previous_base = 13;
  for (int L = 1; L <= 6; ++L) {
    auto ld = decompose_from_connectivity(mesh, L);
    ASSERT_TRUE(ld.ok()) << ld.status().message();
    ASSERT_EQ(ld->layers.size(), static_cast<size_t>(L));
    expect_consistent(*ld, 12);
    for (int32_t layer : ld->vertexLayer) EXPECT_GE(layer, 0);
    EXPECT_LE(ld->layers[0].vertices.size(), previous_base);
    previous_base = ld->layers[0].vertices.size();
    EXPECT_EQ(ld->layers[static_cast<size_t>(L) - 1].faces, mesh.faces);
    // Each pass keeps the lower layers of the previous decomposition: L layers refine L-1.
    if (L >= 2) {
      auto coarser = decompose_from_connectivity(mesh, L - 1);
      ASSERT_TRUE(coarser.ok());
      for (int l = 1; l < L - 1; ++l) {
        EXPECT_EQ(ld->layers[static_cast<size_t>(l) + 1].vertices,
                  coarser->layers[static_cast<size_t>(l)].vertices);
      }
    }
  }
  // The first pass: patch 0 (all valence 5), then the vertices its ring does not touch.
  auto two = decompose_from_connectivity(mesh, 2);
  ASSERT_TRUE(two.ok());
  EXPECT_EQ(two->vertexLayer[0], 1);
  for (int32_t w : {11, 5, 1, 7, 10}) EXPECT_EQ(two->vertexLayer[w], 0);
}

TEST(LdDecomposition, UnusedVertices) {
  // Vertex 2 is used by no face but lies below the largest index: it goes last in the base layer.
  // Vertex 7 lies above it: the reference's connectivity does not have it, so it is in no layer.
  StaticMesh mesh = mesh_of(
      8, {{0, 1, 3}, {0, 3, 4}, {0, 4, 5}, {0, 5, 6}, {0, 6, 1}, {1, 6, 3}, {3, 6, 5}, {3, 5, 4}});
  auto ld = decompose_from_connectivity(mesh, 2);
  ASSERT_TRUE(ld.ok()) << ld.status().message();
  EXPECT_EQ(ld->vertexLayer[7], -1);
  EXPECT_EQ(ld->vertexLayer[2], 0);
  EXPECT_EQ(ld->layers[0].vertices.back(), 2);
  EXPECT_TRUE(ld->layers[0].from.back().empty());
  expect_consistent(*ld, 8);

  // Without faces the reference still has vertex 0.
  auto bare = decompose_from_connectivity(mesh_of(3, {}), 2);
  ASSERT_TRUE(bare.ok()) << bare.status().message();
  EXPECT_EQ(bare->vertexLayer, (Ids{0, -1, -1}));
}

TEST(LdDecomposition, RegularSimplificationOfValenceSix) {
  // A closed hexagon fan around 0 (faces 0..5, ring [1 2 3 4 5 6]); loose extra faces raise the
  // ring's degrees to 5 7 5 7 5 7, which favours the regular retriangulation.
  std::vector<Face> faces = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}, {0, 5, 6}, {0, 6, 1}};
  int32_t next = 7;
  for (int32_t r = 1; r <= 6; ++r) {
    for (int i = 0; i < (r % 2 ? 3 : 5); ++i, next += 2) faces.push_back({r, next, next + 1});
  }
  ld::DecimationMesh dm(faces, next);
  std::vector<int32_t> ring;
  EXPECT_TRUE(dm.one_ring(0, ring));
  EXPECT_EQ(ring, (Ids{1, 2, 3, 4, 5, 6}));
  // Collapse onto ring[0]: |5-6+2| + |7-6-1| + |5-6| + |7-6| + |5-6| + |7-6-1| = 4; onto ring[1]:
  // |7-6+2| + |5-6-1| + 1 + 1 + 1 + |5-6-1| = 10. Regular, priced from ring[0] (mode 6):
  // |5-6+1| + |7-6-1| + ... = 0; from ring[1] (mode 7): 2 * 6 = 12.
  EXPECT_EQ(dm.collapse_cost(0, 0), 4);
  EXPECT_EQ(dm.collapse_cost(0, 1), 10);
  EXPECT_EQ(dm.regular_cost(0, ld::kRegularOntoRing1), 0);
  EXPECT_EQ(dm.regular_cost(0, ld::kRegularOntoRing0), 12);
  EXPECT_EQ(ld::choose_mode(dm, 0, ring), ld::kRegularOntoRing1);
  // Yet mode 6 collapses onto ring[1] = 2 (the reference's pricing and operation disagree):
  // faces 0 and 1 vanish, the fan around 2 is (2 3 4) (2 4 5) (2 5 6) (2 6 1), and its middle
  // edge 2-5 is flipped into 4-6.
  auto applied = dm.simplify(0, ld::kRegularOntoRing1);
  ASSERT_TRUE(applied.ok());
  EXPECT_TRUE(*applied);
  EXPECT_TRUE(dm.vertex_removed(0));
  EXPECT_TRUE(dm.face_removed(0));
  EXPECT_TRUE(dm.face_removed(1));
  EXPECT_EQ(dm.face(2), (Face{2, 3, 4}));
  EXPECT_EQ(dm.face(3), (Face{2, 4, 6}));
  EXPECT_EQ(dm.face(4), (Face{4, 5, 6}));
  EXPECT_EQ(dm.face(5), (Face{2, 6, 1}));
  EXPECT_EQ(dm.degree(2), 5 + 3);  // lost faces 0 and 1, kept 2, 3 and 5, plus its 5 extras
  EXPECT_EQ(dm.degree(5), 1 + 3);  // only face 4 of the fan
  EXPECT_EQ(dm.live_faces().size(), faces.size() - 2);

  // An open fan with a 6-vertex ring does not allow the regular modes.
  ld::DecimationMesh open({{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}, {0, 5, 6}}, 7);
  EXPECT_TRUE(open.one_ring(0, ring));
  EXPECT_EQ(ring, (Ids{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(open.regular_cost(0, ld::kRegularOntoRing1), -1);
  EXPECT_EQ(open.regular_cost(0, ld::kRegularOntoRing0), -1);
  EXPECT_FALSE(*open.simplify(0, ld::kRegularOntoRing1));
}

TEST(LdDecomposition, TriangleSoupsEndWellDefined) {
  // Non-manifold, degenerate and inconsistently oriented faces: every result is consistent, or
  // a named kUnsupported error; never a crash or an endless loop.
  uint32_t state = 12345;
  auto next = [&state](uint32_t n) {
    state = state * 1664525u + 1013904223u;
    return static_cast<int32_t>((state >> 8) % n);
  };
  int failures = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const uint32_t vertices = 4 + static_cast<uint32_t>(next(12));
    std::vector<Face> faces(4 + static_cast<size_t>(next(30)));
    for (Face& f : faces) f = {next(vertices), next(vertices), next(vertices)};
    const StaticMesh mesh = mesh_of(vertices, faces);
    const int L = 1 + next(6);
    auto ld = decompose_from_connectivity(mesh, L);
    if (!ld.ok()) {
      EXPECT_EQ(ld.status().code(), StatusCode::kUnsupported) << ld.status().message();
      ++failures;
      continue;
    }
    expect_consistent(*ld, vertices);
    auto derived = derive_transmitted_decomposition(mesh, L);
    if (!derived.ok()) continue;
    auto replayed =
        decompose_from_transmitted(mesh, L, derived->vertexLayer, derived->modesPerLayer);
    ASSERT_TRUE(replayed.ok()) << replayed.status().message();
    expect_consistent(*replayed, vertices);
  }
  EXPECT_LT(failures, 300);
}

TEST(LdDecomposition, Errors) {
  EXPECT_EQ(decompose_from_connectivity(octahedron(), 0).status().code(),
            StatusCode::kInvalidStream);
  EXPECT_EQ(decompose_from_connectivity(octahedron(), 17).status().code(),
            StatusCode::kInvalidStream);
  EXPECT_TRUE(decompose_from_connectivity(octahedron(), 16).ok());
  EXPECT_EQ(decompose_from_connectivity(mesh_of(3, {{0, 1, 3}}), 1).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(decompose_from_connectivity(mesh_of(3, {{0, -1, 2}}), 1).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(decompose_from_connectivity(mesh_of(0, {}), 1).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(LdTransmitted, OctahedronMatchesTheAutomaticDecomposition) {
  // Patches 0 and 5, both mode 0: the same operations as LD_auto 0 (whose order is also 0, 5).
  auto ld = decompose_from_transmitted(octahedron(), 2, {1, 0, 0, 0, 0, 1}, {{}, {0, 0}});
  ASSERT_TRUE(ld.ok()) << ld.status().message();
  auto automatic = decompose_from_connectivity(octahedron(), 2);
  ASSERT_TRUE(automatic.ok());
  EXPECT_EQ(ld->vertexLayer, automatic->vertexLayer);
  for (size_t l = 0; l < 2; ++l) {
    EXPECT_EQ(ld->layers[l].vertices, automatic->layers[l].vertices);
    EXPECT_EQ(ld->layers[l].from, automatic->layers[l].from);
    EXPECT_EQ(ld->layers[l].faces, automatic->layers[l].faces);
  }
  auto derived = derive_transmitted_decomposition(octahedron(), 2);
  ASSERT_TRUE(derived.ok());
  EXPECT_EQ(derived->vertexLayer, (Ids{1, 0, 0, 0, 0, 1}));
  EXPECT_EQ(derived->modesPerLayer, (std::vector<Ids>{{}, {0, 0}}));
}

TEST(LdTransmitted, ModesAreReplayedInVertexOrder) {
  // Vertex 5 collapses onto ring[2] = 4 this time; 0 then onto ring[3] = 4.
  auto ld = decompose_from_transmitted(octahedron(), 3, {2, 0, 0, 0, 0, 1}, {{}, {2}, {3}});
  ASSERT_TRUE(ld.ok()) << ld.status().message();
  EXPECT_EQ(ld->layers[2].vertices, (Ids{0}));
  EXPECT_EQ(ld->layers[2].from, (std::vector<Ids>{{1, 2, 3, 4}}));
  EXPECT_EQ(ld->layers[1].vertices, (Ids{5}));
  // After 0 -> 4: faces (4 2 3) and (4 1 2) replace two of 0's faces; 5's ring is unchanged.
  EXPECT_EQ(ld->layers[1].from, (std::vector<Ids>{{2, 1, 4, 3}}));
  EXPECT_EQ(ld->layers[1].faces,
            (std::vector<Face>{{4, 1, 2}, {4, 2, 3}, {5, 2, 1}, {5, 3, 2}, {5, 4, 3}, {5, 1, 4}}));
  EXPECT_EQ(ld->layers[0].faces, (std::vector<Face>{{4, 1, 2}, {4, 2, 3}, {4, 2, 1}, {4, 3, 2}}));
  expect_consistent(*ld, 6);
}

TEST(LdTransmitted, EncoderSideRoundTrip) {
  for (const StaticMesh& mesh : {icosahedron(), grid3x3(), octahedron()}) {
    for (int L = 1; L <= 5; ++L) {
      auto derived = derive_transmitted_decomposition(mesh, L);
      ASSERT_TRUE(derived.ok()) << derived.status().message();
      auto ld = decompose_from_transmitted(mesh, L, derived->vertexLayer, derived->modesPerLayer);
      ASSERT_TRUE(ld.ok()) << ld.status().message();
      expect_consistent(*ld, mesh.num_vertices());
      for (int l = 1; l < L; ++l) {
        Ids expected;
        for (size_t v = 0; v < mesh.num_vertices(); ++v) {
          if (derived->vertexLayer[v] == l) expected.push_back(static_cast<int32_t>(v));
        }
        Ids got = ld->layers[static_cast<size_t>(l)].vertices;
        std::reverse(got.begin(), got.end());  // coded in reverse removal (= index) order
        EXPECT_EQ(got, expected) << "L " << L << " layer " << l;
      }
    }
  }
}

// n x n vertices (id = n row + column), two triangles per cell: an open patch with interior
// vertices of valence 6.
StaticMesh grid(int32_t n) {
  std::vector<Face> faces;
  for (int32_t r = 0; r + 1 < n; ++r)
    for (int32_t c = 0; c + 1 < n; ++c) {
      const int32_t v = n * r + c;
      faces.push_back({v, v + 1, v + n + 1});
      faces.push_back({v, v + n + 1, v + n});
    }
  return mesh_of(static_cast<size_t>(n * n), std::move(faces));
}

TEST(LdChosenDecomposition, FollowsTheCostAndReplaysToValidPatches) {
  const StaticMesh mesh = grid(9);
  const size_t V = mesh.num_vertices();
  // Costs that rank the vertices differently: the patches taken must follow them.
  const std::vector<std::pair<std::string, PatchCost>> costs = {
      {"ascending", [](int32_t v, const std::vector<int32_t>&) { return double(v); }},
      {"descending", [](int32_t v, const std::vector<int32_t>&) { return -double(v); }},
      {"scrambled", [](int32_t v, const std::vector<int32_t>&) { return double((v * 37) % 81); }},
      {"ring",
       [](int32_t v, const std::vector<int32_t>& ring) { return double(ring.size()) + 1e-3 * v; }}};
  for (int L = 2; L <= 4; ++L)
    for (double eligible : {1.0, 0.5})
      for (const auto& [name, cost] : costs) {
        const std::string what =
            name + " L " + std::to_string(L) + " eligible " + std::to_string(eligible);
        auto chosen = choose_transmitted_decomposition(mesh, L, cost, eligible);
        ASSERT_TRUE(chosen.ok()) << what << ": " << chosen.status().message();
        auto ld = decompose_from_transmitted(mesh, L, chosen->vertexLayer, chosen->modesPerLayer);
        ASSERT_TRUE(ld.ok()) << what << ": " << ld.status().message();
        expect_consistent(*ld, V);
        // The first pass ranks the valid centres of the full grid.
        ld::DecimationMesh dm(mesh.faces, static_cast<int32_t>(V));
        std::vector<std::pair<double, int32_t>> ranked;
        std::vector<int32_t> ring;
        for (int32_t v = 0; v < static_cast<int32_t>(V); ++v)
          if (dm.degree(v) >= 3 && dm.degree(v) <= 6 && dm.one_ring(v, ring))
            ranked.emplace_back(cost(v, ring), v);
        std::sort(ranked.begin(), ranked.end());
        const int32_t finest = L - 1;
        // The cheapest candidate is always taken, and its collapse applied.
        EXPECT_EQ(chosen->vertexLayer[ranked[0].second], finest) << what;
        // Only the eligible share of the candidates can be removed.
        const size_t cut = static_cast<size_t>(std::ceil(eligible * double(ranked.size())));
        size_t removed = 0;
        for (size_t k = 0; k < ranked.size(); ++k)
          if (chosen->vertexLayer[ranked[k].second] == finest) {
            ++removed;
            EXPECT_LT(k, cut) << what << ": vertex " << ranked[k].second << " is past the cut";
          }
        EXPECT_EQ(removed, ld->layers[static_cast<size_t>(finest)].vertices.size()) << what;
        // Independent patches: no vertex of a decimated layer predicted from another of it.
        for (int l = 1; l < L; ++l) {
          const LDLayer& layer = ld->layers[static_cast<size_t>(l)];
          for (const auto& from : layer.from)
            for (int32_t w : from) EXPECT_NE(ld->vertexLayer[w], l) << what << " layer " << l;
        }
      }
  // Different costs give different decompositions (the choice is the cost's, not a traversal's).
  auto a = choose_transmitted_decomposition(mesh, 3, costs[0].second);
  auto b = choose_transmitted_decomposition(mesh, 3, costs[1].second);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NE(a->vertexLayer, b->vertexLayer);
  EXPECT_EQ(choose_transmitted_decomposition(mesh, 3, costs[0].second, 0).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(choose_transmitted_decomposition(mesh, 17, costs[0].second).status().code(),
            StatusCode::kInvalidStream);
}

TEST(LdTransmitted, Errors) {
  const StaticMesh oct = octahedron();
  auto code = [&](int L, const Ids& layers, const std::vector<Ids>& modes) {
    return decompose_from_transmitted(oct, L, layers, modes).status().code();
  };
  EXPECT_EQ(code(0, {0, 0, 0, 0, 0, 0}, {}), StatusCode::kInvalidStream);
  EXPECT_EQ(code(2, {1, 0, 0, 0, 0}, {{}, {0}}), StatusCode::kInvalidStream);     // 5 ids
  EXPECT_EQ(code(2, {2, 0, 0, 0, 0, 0}, {{}, {0}}), StatusCode::kInvalidStream);  // id >= L
  EXPECT_EQ(code(2, {-1, 0, 0, 0, 0, 0}, {{}, {}}), StatusCode::kInvalidStream);
  EXPECT_EQ(code(2, {1, 0, 0, 0, 0, 0}, {{0}}), StatusCode::kInvalidStream);       // 1 list
  EXPECT_EQ(code(2, {1, 0, 0, 0, 0, 0}, {{}, {}}), StatusCode::kInvalidStream);    // no mode
  EXPECT_EQ(code(2, {1, 0, 0, 0, 0, 0}, {{0}, {0}}), StatusCode::kInvalidStream);  // layer 0
  EXPECT_EQ(code(2, {1, 0, 0, 0, 0, 0}, {{}, {4}}), StatusCode::kInvalidStream);   // valence 4
  EXPECT_EQ(code(2, {1, 0, 0, 0, 0, 0}, {{}, {6}}), StatusCode::kInvalidStream);
  EXPECT_EQ(code(2, {1, 0, 0, 0, 0, 0}, {{}, {-1}}), StatusCode::kInvalidStream);
  EXPECT_TRUE(decompose_from_transmitted(oct, 2, {1, 0, 0, 0, 0, 0}, {{}, {3}}).ok());
  EXPECT_TRUE(decompose_from_transmitted(oct, 1, {0, 0, 0, 0, 0, 0}, {{}}).ok());
  // A vertex no face reaches cannot be simplified.
  StaticMesh extra = oct;
  extra.coords.push_back({0, 0, 0});
  EXPECT_EQ(decompose_from_transmitted(extra, 2, {0, 0, 0, 0, 0, 0, 1}, {{}, {0}}).status().code(),
            StatusCode::kInvalidStream);
  // An isolated vertex (no ring) has no valid mode.
  StaticMesh hole = mesh_of(
      7, {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 1}, {6, 2, 1}, {6, 3, 2}, {6, 4, 3}, {6, 1, 4}});
  EXPECT_EQ(decompose_from_transmitted(hole, 2, {0, 0, 0, 0, 0, 1, 0}, {{}, {0}}).status().code(),
            StatusCode::kInvalidStream);
}

// ---- reference dumps ----

struct LdCase {
  std::string name;
  int layers = 0;
  bool automatic = false;  // LD_auto = 1
};

void PrintTo(const LdCase& c, std::ostream* os) {
  *os << c.name;
}

std::vector<LdCase> ld_cases() {
  std::vector<LdCase> out;
  for (const auto& [name, row] : test::conformance_cases()) {
    const int transform = std::stoi(row.at("transform"));
    if (transform < 2 || transform > 4) continue;
    out.push_back({name, std::stoi(row.at("LD_L")), row.at("LD_auto") == "1"});
  }
  return out;
}

TEST(LdReference, SharedMaterial) {
  if (test::shared_dir().empty()) GTEST_SKIP() << "../shared/conformance is not here";
  EXPECT_FALSE(ld_cases().empty());
}

class LdReferenceCase : public ::testing::TestWithParam<LdCase> {};

TEST_P(LdReferenceCase, MatchesTheReferenceSymbols) {
  const LdCase& c = GetParam();
  const std::string base = test::shared_dir() + "/conformance/streams/" + c.name;
  auto mesh = read_static_mesh(base + ".static.wrl");
  ASSERT_TRUE(mesh.ok()) << mesh.status().message();
  const auto dump = test::read_symbols(base + ".symbols.tsv");
  ASSERT_FALSE(dump.empty());

  StatusOr<LayeredDecomposition> ld = Status(StatusCode::kUnsupported, "");
  if (c.automatic) {
    // What the reference encoder derives (patches in vertex order) must be what the stream
    // transmits; the decomposition is replayed from the decoded buffers.
    auto derived = derive_transmitted_decomposition(*mesh, c.layers);
    ASSERT_TRUE(derived.ok()) << derived.status().message();
    const std::vector<uint8_t> bytes = test::read_bytes(base + ".famc");
    auto stream = read_stream(bytes.data(), bytes.size());
    ASSERT_TRUE(stream.ok()) << stream.status().message();
    const syntax::LDSegment& header = stream->segments.at(0).LD;
    ASSERT_TRUE(header.newLayeredDecompositionNeeded && header.layeredDecompositionIsEncoded);
    ASSERT_EQ(header.numberOfDecomposedLayers, static_cast<uint32_t>(c.layers));
    const auto& vb = header.compressedPartitionBuffer;
    auto layer_ids =
        cabac::decode_vertex_layers(vb.data(), vb.size(), c.layers, mesh->num_vertices());
    ASSERT_TRUE(layer_ids.ok()) << layer_ids.status().message();
    const auto& mb = header.simplificationModeBuffer;
    auto modes = cabac::decode_simplification_modes(mb.data(), mb.size(), *layer_ids, c.layers);
    ASSERT_TRUE(modes.ok()) << modes.status().message();
    EXPECT_EQ(*layer_ids, derived->vertexLayer);
    EXPECT_EQ(*modes, derived->modesPerLayer);
    ld = decompose_from_transmitted(*mesh, c.layers, *layer_ids, *modes);
  } else {
    ld = decompose_from_connectivity(*mesh, c.layers);
  }
  ASSERT_TRUE(ld.ok()) << ld.status().message();
  ASSERT_EQ(ld->layers.size(), static_cast<size_t>(c.layers));

  // Later segments reuse the decomposition and dump it again.
  int segments = 0;
  for (int s = 0;; ++s) {
    const std::string seg = "seg[" + std::to_string(s) + "].LD.";
    if (!dump.count(seg + "vertexLayer")) break;
    ++segments;
    EXPECT_EQ(test::compare_symbols(dump, seg + "vertexLayer", ld->vertexLayer), "");
    for (int l = 0; l < c.layers; ++l) {
      const std::string layer = seg + "layer[" + std::to_string(l) + "].";
      const LDLayer& ours = ld->layers[static_cast<size_t>(l)];
      EXPECT_EQ(test::compare_symbols(dump, layer + "vertices", ours.vertices), "");
      EXPECT_EQ(test::compare_symbols(dump, layer + "fromCounts", from_counts(ours)), "");
    }
  }
  EXPECT_GE(segments, 1);
}

std::string ld_case_name(const ::testing::TestParamInfo<LdCase>& info) {
  return info.param.name;
}

GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(LdReferenceCase);
INSTANTIATE_TEST_SUITE_P(Shared, LdReferenceCase, ::testing::ValuesIn(ld_cases()), ld_case_name);

TEST(LdReference, BenchMeshLayerSizes) {
  if (test::shared_dir().empty()) GTEST_SKIP() << "../shared/bench is not here";
  const std::string bench = test::shared_dir() + "/bench/";
  auto mesh = read_static_mesh(bench + "bigarm.static.wrl");
  ASSERT_TRUE(mesh.ok()) << mesh.status().message();
  // "#   spatial layer l: N vertices", first occurrence of each layer.
  std::map<int, size_t> expected;
  std::istringstream trace(test::read_text(bench + "bigarm_t2_L3.trace.tsv"));
  const std::regex line_re(R"(^#\s+spatial layer (\d+): (\d+) vertices)");
  std::smatch m;
  for (std::string line; std::getline(trace, line);) {
    if (std::regex_search(line, m, line_re)) expected.emplace(std::stoi(m[1]), std::stoul(m[2]));
  }
  ASSERT_EQ(expected.size(), 3u);

  const auto start = std::chrono::steady_clock::now();
  auto ld = decompose_from_connectivity(*mesh, 3);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(ld.ok()) << ld.status().message();
  for (const auto& [l, n] : expected) {
    EXPECT_EQ(ld->layers[static_cast<size_t>(l)].vertices.size(), n) << "layer " << l;
  }
  expect_consistent(*ld, mesh->num_vertices());
  RecordProperty("decomposition_ms", std::to_string(ms));
  std::printf("bigarm (%zu vertices, %zu faces), 3 layers: %.2f ms\n", mesh->num_vertices(),
              mesh->faces.size(), ms);
}

}  // namespace
}  // namespace famc
