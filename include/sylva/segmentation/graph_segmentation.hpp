// Felzenszwalb–Huttenlocher graph segmentation (Felzenszwalb & Huttenlocher 2004, IJCV 59(2);
// dissertation §8.2.1, used for superpixels in §2.5.1.3, §5.2, ch. 6 and for range images in ch. 8).
//
// Contract
// - The algorithm (the paper's names): edges are processed by non-decreasing weight w; an edge
//   joining components C1 != C2 merges them when w <= Int(C1) + τ(C1) and w <= Int(C2) + τ(C2),
//   with Int(C) the largest weight of C's minimum spanning tree (0 for a single vertex) and
//   τ(C) = k / |C|. Afterwards components smaller than minSize are merged along the remaining
//   edges, again in weight order (the paper's post-processing: an edge merges its two components
//   when EITHER is smaller than minSize; the dissertation's pseudo-code says "and", its prose and
//   the original code say "or" — we follow the original).
// - k has the unit "edge weight × vertices": larger k gives larger segments. minSize is in vertices
//   (pixels); 0 or 1 disables the post-merge.
// - Ties in weight are broken by edge order (generic graphs: input order; image grids: raster
//   order of the edge's first pixel, then direction right, down, down-right, down-left), so results
//   are deterministic and identical for any thread count.
// - Output labels are dense, numbered in raster (vertex) order of each region's first pixel, -1 for
//   invalid vertices. Invalid vertices have no edges at all, so nothing merges across them: two
//   valid areas separated by an invalid seam stay apart unless a valid edge (e.g. a diagonal one
//   with 8-connectivity) links them.
//
// Image graphs (segmentImage / segmentDepth / segmentRangeImage)
// - Pre-smoothing: each channel is convolved with a Gaussian of standard deviation sigma (pixels;
//   kernel half-width ceil(4 sigma), reflect-101 border; sigma = 0 disables). With a validity mask
//   the smoothing is normalised over valid pixels only, so invalid values never leak in.
// - Edge weight: Euclidean distance between the smoothed channel vectors of the two pixels
//   (colour/multispectral), or |r_i - r_j| for single-band depth/range images (eq. 8.1). Diagonal
//   edges use the same distance (not divided by sqrt 2), as in the paper's 8-neighbour grid.
// - Connectivity 4 (right, down) or 8 (plus both diagonals).
// - Quantisation: the fast path turns every weight into an integer key = round(w / step) and
//   merges with the quantised weight key * step. The automatic step is k / (8 N) (N = pixels of
//   the segmented level): no component can have τ(C) = k/|C| below k/N, so the rounding error
//   (<= step/2 = min τ / 16) never breaks the chains of small weight increments along which F&H
//   components grow. (A step that ignores k is not harmless: rounding 8-bit colour weights to
//   1/150 grey level changed 123 segments into 144 on CWFID 002 at k = 300.) Keys are capped at
//   2^30, so for extreme value ranges the step grows to range / 2^30. Sorting is a stable LSD
//   radix sort with 11-bit digits (2 passes for 8-bit colour at the defaults).
// - Pyramid: pyramidLevels = L > 0 first reduces the image L times with cv::pyrDown (5x5
//   Gaussian, then every second pixel), segments there, and brings the labels back to full size
//   by nearest sampling (full pixel (x, y) takes the label of pyramid pixel (x >> L, y >> L)).
//   k and minSize are stated in full-resolution pixels and divided by 4^L for the reduced level
//   (minSize rounded up), so τ(C) measures |C| in the same unit at every level. Size, bbox and
//   mean are recomputed at full size; full-size invalid pixels stay -1.
// - Segmentation::mean is the per-channel mean of the *unsmoothed* input over the region, in the
//   input's units (channel order as given; for MultispectralImage the order of `bands`).
//
// Complexity: O(N) memory and O(N + levels) time for image grids with N pixels (plus the near-
// linear union-find); O(M log M) for generic graphs with M edges. A Workspace keeps the buffers
// between calls so repeated frames allocate nothing; a Workspace must not be shared by threads.
#pragma once

#include <opencv2/core.hpp>

#include <memory>
#include <vector>

#include "sylva/core/band.hpp"
#include "sylva/core/multispectral_image.hpp"
#include "sylva/core/param_table.hpp"
#include "sylva/core/segmentation.hpp"

namespace sylva::segmentation {

// One undirected edge between vertices a and b with dissimilarity w (finite).
struct Edge {
  int a = 0;
  int b = 0;
  float w = 0.0f;
};

// The merge parameters of the paper (no smoothing: generic graphs have no image to smooth).
struct GraphParams {
  double k = 300.0;  // τ(C) = k / |C|
  int minSize = 100;
  void validate() const;  // throws sylva::Error("segmentation.k" / "segmentation.minSize", ...)
};

// Image-grid parameters. Defaults: F&H's / OpenCV's sigma 0.5, the k 300 and minSize 100.
struct ImageParams {
  double sigma = 0.5;       // Gaussian pre-smoothing, pixels (0 = none)
  double k = 300.0;         // τ(C) = k / |C|, in full-resolution pixels
  int minSize = 100;        // full-resolution pixels
  int connectivity = 4;     // 4 or 8
  int pyramidLevels = 0;    // 0 = segment at full size
  double weightStep = 0.0;  // fixed-point step of the edge weight; 0 = automatic k / (8 N)
  void validate() const;    // throws sylva::Error("segmentation.<field>", ...)
  static const ParamTable<ImageParams>& table();  // core/param_table.hpp: ranges, JSON, --set, docs
};

// Organised lidar range images (rows = rings/beams, columns = azimuth steps). The fields of
// ImageParams with range defaults:
// - k = 150, minSize = 100: dissertation §8.2.1 ("c should be set at about 150 and the minimum size
//   at about 100" for scans of 10^4..10^5 points). The thesis does not state its range unit; k is
//   in the unit of the range image you pass (for metres, values of about 0.5..5 are a better start).
// - sigma = 0: smoothing across rings blurs real range jumps.
struct RangeImageParams : ImageParams {
  RangeImageParams() {
    sigma = 0.0;
    k = 150.0;
  }
  // Full 360° scans: also join the last column to the first (azimuth wrap-around). With a pyramid
  // the reduction itself uses reflected borders; only the edges wrap.
  bool wrapColumns = false;
};

namespace detail {
struct WorkspaceBuffers;  // src/segmentation/graph_segmentation.cpp
}  // namespace detail

// Reusable buffers (smoothed planes, edge levels, sort buckets, union-find arrays).
class Workspace {
 public:
  Workspace();
  ~Workspace();
  Workspace(Workspace&&) noexcept;
  Workspace& operator=(Workspace&&) noexcept;
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;

  // The buffers themselves (opaque; defined in graph_segmentation.cpp).
  detail::WorkspaceBuffers& buffers() { return *buffers_; }

 private:
  std::unique_ptr<detail::WorkspaceBuffers> buffers_;
};

// Result of a generic-graph segmentation: one label per vertex (dense, ordered by each region's
// smallest vertex index, -1 for invalid vertices) and the region sizes.
struct GraphLabels {
  std::vector<int> labels;
  int count = 0;
  std::vector<int> size;
};

// Generic graph: vertexCount vertices, any edge list (edges are copied and stably sorted by w).
// `valid` (optional, vertexCount entries, non-zero = valid) excludes vertices: they get -1 and
// every edge touching them is ignored. Throws sylva::Error("edges", ...) for endpoints out of range
// or non-finite weights.
GraphLabels segmentGraph(int vertexCount, const std::vector<Edge>& edges, const GraphParams& params,
                         const std::vector<unsigned char>& valid = {});

// The edge list of an image grid, as the fast path sees it before quantisation: weights are the
// Euclidean distance over all channels of `image` (CV_32F, 1..4 channels, already smoothed),
// vertices are raster indices y * cols + x, edges touching pixels with valid == 0 are skipped.
// Useful to run segmentGraph on exactly the same graph (e.g. to check the quantisation).
std::vector<Edge> buildGridEdges(const cv::Mat& image, int connectivity, const cv::Mat& valid = {},
                                 bool wrapColumns = false);

// Colour / multispectral images: CV_8U, CV_16U or CV_32F with 1..4 channels, distances over all
// channels in the image's units. `valid` optional CV_8UC1 (non-zero = valid). NaN values are
// treated as invalid.
Segmentation segmentImage(const cv::Mat& image, const ImageParams& params,
                          const cv::Mat& valid = {}, Workspace* workspace = nullptr);

// The chosen bands of a MultispectralImage (source units), using its validMask().
Segmentation segmentImage(const MultispectralImage& image, const std::vector<Band>& bands,
                          const ImageParams& params, Workspace* workspace = nullptr);

// Single-band float images such as depth or disparity maps: edge weight |d_i - d_j|. Pixels with
// valid == 0 (optional mask) or a non-finite value get -1 and never merge.
Segmentation segmentDepth(const cv::Mat& depth, const cv::Mat& valid, const ImageParams& params,
                          Workspace* workspace = nullptr);

// Organised lidar range images (CV_32FC1 range per beam/azimuth cell). Cells with valid == 0, a
// non-finite range or range <= 0 (the "no return" value of most drivers) get -1.
Segmentation segmentRangeImage(const cv::Mat& range, const cv::Mat& valid,
                               const RangeImageParams& params, Workspace* workspace = nullptr);

}  // namespace sylva::segmentation
