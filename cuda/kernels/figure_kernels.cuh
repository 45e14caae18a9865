// The far-ring figure comparison's kernels: grid-stride loops over
// figure_ops.h, on a given stream; none synchronises.
#pragma once

#include <cuda_runtime.h>

#include "figure_ops.h"

namespace vg::cuda_kernels {

// patches[r * points + i] = ring r's sample at disc point i (xy: 2 floats a point).
void launch_figure_samples(const uint8_t* gray, int stride, int width, int height, const cuda_ops::FigureRing* rings,
                           int count, const float* xy, int points, float* patches, cudaStream_t stream);
// valid[r] = figure_normalise of ring r's patch (one thread a ring); rms[r]
// its spread, where `rms` is given.
void launch_figure_normalise(float* patches, int count, int points, float min_contrast, int* valid,
                             cudaStream_t stream, float* rms = nullptr);
// The blurred comparison's patches: valid[r] stays 1 where figure_unsymmetric
// of ring r's normalised patch leaves enough (one thread a ring).
struct FigureBands {
  const int* band;
  const float* offset;
  const double* spread;
  int bands;
  double plane_norm;
  float min_share;
};
void launch_figure_unsymmetric(float* patches, int count, int points, const float* xy, FigureBands bands,
                               const float* rms, float min_contrast, int* valid, cudaStream_t stream);
// As launch_figure_correlations, with the four-lane sum (figure_correlation4).
void launch_figure_correlations4(const float* patches, const int* valid, int count, int points, const float* bank,
                                 int templates, float* correlations, cudaStream_t stream);
// correlations[r * templates + k] = ring r's patch with template k (0 where
// the ring is not valid).
void launch_figure_correlations(const float* patches, const int* valid, int count, int points, const float* bank,
                                int templates, float* correlations, cudaStream_t stream);

}  // namespace vg::cuda_kernels
