// The internals of the spreading detector's steps 3–4 (spreading_detector.hpp), exposed for tests
// and for the weight learner (spreading_training.hpp): the spreading graph, the vision-based
// spreading on it and the chromatic planes of the colour term. Not a stable API.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "sylva/core/multispectral_image.hpp"
#include "sylva/vegetation/spreading_detector.hpp"

namespace sylva::vegetation::detail {

// The spreading graph (nodes with features, CSR adjacency), as the vision-based step sees it.
struct SpreadingGraph {
  int nodes = 0;
  int dims = 0;                    // chromatic dimensions
  std::vector<float> colour;       // nodes x dims, node means of the chromatic coordinates
  std::vector<float> texture;      // T_R per node
  std::vector<int> offset;         // CSR: neighbours of n are adj[offset[n] .. offset[n+1])
  std::vector<int> adj;
  double dissimilarity(int i, int j, const SpreadingParams& p) const;  // D_ij of eq. 6.17
};
SpreadingGraph buildSpreadingGraph(const SpreadingInputs& in, const SpreadingParams& p);

// Steps 3–4 on the graph: tree = nodes already in sVeg. Returns 1 for the tree and every joined
// node. ζ starts at the tree size. Exposed for tests and for training.
std::vector<unsigned char> visionSpread(const SpreadingGraph& g, const std::vector<unsigned char>& tree,
                                        const SpreadingParams& p, double spreadScale);

// The chromatic planes of the colour term (normalised units): (O1, O2) of eq. 6.2, or the Helmert
// contrasts h_k = (Σ_{m<k} b_m − k·b_k)/√(k(k+1)) of the visible bands present + nir (red+nir:
// one plane (R − N)/√2). Either way an equal shift of every band used leaves them unchanged.
std::vector<cv::Mat> spreadingChroma(const MultispectralImage& image, const SpreadingParams& p);

}  // namespace sylva::vegetation::detail
