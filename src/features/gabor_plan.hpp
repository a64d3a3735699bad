// Internal pieces of the separable Gabor bank (src/features/gabor_*.cpp, texture_regions.cpp,
// unstructured_*.cpp, hwogf.cpp); not installed. Contract of the public API: texture.hpp.
#pragma once

#include <vector>

#include "sylva/features/texture.hpp"

namespace sylva::features::detail {

// Fixed partitions: results never depend on the thread count. The bank works on tiles (the row
// passes recompute 2r halo rows per tile, so tall tiles; narrow enough that a tile's buffers
// stay in L2); per-pixel region steps use row strips.
constexpr int kTileRows = 64;
constexpr int kTileCols = 128;  // a multiple of kWidthMultiple

// One orientation (or conjugate pair of orientations) at one scale.
//   kind Row0: φ = 0 — complex row factor, real (Gaussian) column factor.
//   kind Pair: φ_n and φ_m = 180° - φ_n — shared column factor, conjugate row factors.
//   kind Col90: φ = 90° — real (Gaussian) row factor (shared by all scales), complex column.
enum class GroupKind { Row0, Pair, Col90 };

struct Group {
  GroupKind kind = GroupKind::Pair;
  int n = 0, m = -1;
  std::vector<float> hxRe, hxIm, hyRe, hyIm;
  // Zero-mean correction (before e^{iψ}): G -= c·(I ⋆ envelope), c = Σg / Σenvelope; c of the
  // partner m is conj(c) of n.
  float cRe = 0.f, cIm = 0.f;
};

struct GaborPlan {
  int r = 0, taps = 0, scales = 0, orientations = 0;
  std::vector<float> gauss;
  std::vector<std::vector<Group>> groups;  // [scale][group]
  float cosPsi = 0.f, sinPsi = 0.f;
  bool zeroMean = false;
};

// The separable factorisation of the bank (the same kernels as makeGaborKernels), built once per
// GaborBank (its constructor) and shared by every call.
GaborPlan makeGaborPlan(const GaborBankParams& p);

}  // namespace sylva::features::detail
