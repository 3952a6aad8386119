// Motion-based segmentation of an animation segment into K vertex clusters for the FAMC
// skinning model (spec §2.2): each cluster's motion is one affine transform per frame, so
// the clusters are chosen to make sum_v sum_f |A_k(f) x0c(v) + t_k(f) - y_f(v)|^2 small
// (after Mamou, Zaharia, Prêteux, "A skinning approach for dynamic 3D mesh compression",
// CAVW 2006).
//
// Inputs shared by every function here:
//   x0c  the centred static positions (frame 0 minus its barycentre, as the decoder has
//        them), V vertices;
//   y    the targets, float, frame-major: y[(f * V + v) * 3 + c] = x_f(v)[c] - g_f[c] for
//        the segment's frames f = 1..F stored at f - 1 (g_f = the decoded global motion).
// Float because that is what animations and the decoder hold; all sums are done in double.
#pragma once

#include <cstdint>
#include <future>
#include <map>
#include <mutex>
#include <tuple>
#include <vector>

#include "codec/mesh/static_mesh.h"
#include "codec/status.h"

namespace famc::encoder {

// One least-squares affine transform, rows (a b c tx), (d e f ty), (g h i tz), the layout of
// decoder::Affine.
struct AffineFit {
  double m[12];
};

// fits[f * K + k] for frame f = 0..F-1 (segment frame f + 1) and cluster k: the least-squares
// transform mapping the cluster's x0c onto its y_f. The linear part is regularised very
// slightly towards the identity, which only matters where the cluster is degenerate (fewer
// than 4 non-coplanar vertices): there A keeps the identity along the missing directions.
StatusOr<std::vector<AffineFit>> fit_cluster_affines(const std::vector<Vec3f>& x0c, const float* y,
                                                     int frames, const std::vector<int32_t>& labels,
                                                     int clusters);

// sum over vertices and frames of |A_k(f) x0c + t_k(f) - y_f|^2, k = labels[v]; per-vertex
// terms in `per_vertex` when it is not null.
double motion_residual_energy(const std::vector<Vec3f>& x0c, const float* y, int frames,
                              const std::vector<int32_t>& labels, int clusters,
                              const std::vector<AffineFit>& fits,
                              std::vector<double>* per_vertex = nullptr);

// The method: k-means++ (fixed seed) and a few k-means iterations on the vertex trajectories
// give spatially coherent initial clusters; Lloyd iterations then fit every cluster's
// transforms and move every vertex to the cluster that predicts it best (all clusters for
// the first two iterations, then only the clusters of its mesh and index neighbours, which
// is where the borders move and much cheaper). Lloyd stalls in local minima, so swaps follow:
// split the cluster with the largest energy in two, dissolve the cluster that costs least to
// remove, run Lloyd again, keep the result if the energy dropped. Last, label smoothing.
struct SegmentationOptions {
  // Lloyd iterations; they stop earlier once at most `min_changes_fraction` of the vertices
  // move.
  int max_iterations = 30;
  double min_changes_fraction = 0.0005;
  // Trajectory k-means iterations that build the initial clusters.
  int init_iterations = 8;
  // At most this many split-and-dissolve swaps; one is tried when the split's gain exceeds
  // `swap_threshold` times the dissolution's estimated cost (the estimate leaves out the
  // refit, so it is pessimistic), and kept only if Lloyd then ends with a lower energy.
  int max_swaps = 16;
  double swap_threshold = 0.5;
  // Label smoothing: a vertex takes the label most of its mesh neighbours have, or the
  // label of both its index neighbours (the partition is run-length coded in vertex order),
  // when that costs at most `smoothing_tolerance` times the mean per-vertex energy more.
  // 0 turns smoothing off.
  double smoothing_tolerance = 0.05;
  // Seeds the k-means++ initialisation (a fixed generator, so results are reproducible).
  uint64_t seed = 0x9E3779B97F4A7C15ull;
  // Threads for the per-vertex and per-frame steps: the same labels on any number.
  int threads = 1;
};

// A label in [0, K) per vertex; every cluster non-empty; deterministic. Fails on
// inconsistent input (sizes, K outside [1, V], frames < 1, face indices out of range).
StatusOr<std::vector<int32_t>> segment_by_motion(const std::vector<Vec3f>& x0c, const float* y,
                                                 int frames, const std::vector<Face>& faces,
                                                 int clusters,
                                                 const SegmentationOptions& options = {});

// Where a shorter search (fewer Lloyd iterations and swaps, the same other options) stood, for
// a longer one from the same start to go on from: both take the same steps until the shorter
// one's limits cut a step short, and the state there is the same bit for bit.
struct SegmentationCheckpoint {
  int clusters = 0;
  SegmentationOptions options;  // the shorter search's
  // After the first Lloyd run's iterations (before its last fit): `lloyd_iterations` of
  // them, and whether it stopped as converged (else at its limit).
  std::vector<int32_t> lloyd_labels;
  int lloyd_iterations = 0;
  bool lloyd_converged = false;
  // When it converged: after the first `swaps` swaps (each one's Lloyd run converged), and
  // whether the swaps stopped there for good.
  std::vector<int32_t> labels;
  std::vector<AffineFit> fits;
  double energy = 0;
  int swaps = 0;
  bool swaps_final = false;
};

// segment_by_motion of one segment's motion, shared by the models of that segment that ask for
// the same count (the automatic choice and a fixed count, designed on two threads): the
// first to ask computes it, the others wait for its result. Every call on one memo must pass
// the same x0c, y, frames and faces.
class SegmentationMemo {
 public:
  // `from`: where a shorter search of the same inputs stood (may be null).
  StatusOr<std::vector<int32_t>> segment(const std::vector<Vec3f>& x0c, const float* y, int frames,
                                         const std::vector<Face>& faces, int clusters,
                                         const SegmentationOptions& options = {},
                                         const SegmentationCheckpoint* from = nullptr);

 private:
  using Key = std::tuple<int, int, double, int, int, double, double, uint64_t>;
  std::mutex mu_;
  std::map<Key, std::shared_future<StatusOr<std::vector<int32_t>>>> done_;
};

// `--clusters auto`. The cost of a segmentation is estimated in bits as
//   residual: per vertex, 3F * max(0, 0.5 log2(2 pi e sigma_v^2 / step^2)), sigma_v^2 the
//             vertex's mean squared residual per coordinate (high-rate entropy of a Gaussian
//             quantised with `residual_step`; temporal transforms make the real cost lower,
//             but alike for every K);
//   motion:   12 control-point coordinates per cluster and frame at
//             `bits_per_control_coordinate` each;
//   partition: per run of equal labels in vertex order, nBinaryBits(K-1) bypass bits plus
//             the UEG2 bins of its length.
// K grows 1, 2, 4, ... up to `max_clusters` (and V) while the estimate drops; the K with the
// lowest estimate wins. Animation weights are not counted: they refine any K.
struct ClusterCountOptions {
  int max_clusters = 64;
  // Quantisation step of the coordinate residuals; <= 0: the x0c bounding-box diagonal / 2^12.
  double residual_step = 0.0;
  double bits_per_control_coordinate = 4.0;
  SegmentationOptions segmentation;
  // Up to 2: the trials of K and 2K side by side (the choice is the same: the second is only
  // looked at when the first improved).
  int threads = 1;
  // The final segmentation of the count chosen through this memo (null: computed here).
  SegmentationMemo* memo = nullptr;
};

struct ClusterCountTrial {
  int clusters = 0;
  double energy = 0.0;  // motion_residual_energy of the segmentation
  double residual_bits = 0.0, motion_bits = 0.0, partition_bits = 0.0;
  double total_bits() const { return residual_bits + motion_bits + partition_bits; }
};

struct ClusterChoice {
  int clusters = 0;
  std::vector<int32_t> labels;            // segment_by_motion for `clusters`
  std::vector<ClusterCountTrial> trials;  // every K tried, in order
};

StatusOr<ClusterChoice> choose_cluster_count(const std::vector<Vec3f>& x0c, const float* y,
                                             int frames, const std::vector<Face>& faces,
                                             const ClusterCountOptions& options = {});

}  // namespace famc::encoder
