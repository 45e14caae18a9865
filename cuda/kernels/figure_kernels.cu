#include "figure_kernels.cuh"
#include "launch.cuh"

namespace vg::cuda_kernels {
namespace {

#define VG_FIGURE_LOOP(i, count)                                                         \
  for (long i = blockIdx.x * static_cast<long>(blockDim.x) + threadIdx.x; i < (count); \
       i += static_cast<long>(gridDim.x) * blockDim.x)

__global__ void samples_kernel(const uint8_t* gray, int stride, int width, int height, const cuda_ops::FigureRing* rings,
                               int count, const float* xy, int points, float* patches) {
  VG_FIGURE_LOOP(k, static_cast<long>(count) * points) {
    const long r = k / points, i = k % points;
    patches[k] = cuda_ops::figure_sample(gray, stride, width, height, rings[r], xy[2 * i], xy[2 * i + 1]);
  }
}

__global__ void normalise_kernel(float* patches, int count, int points, float min_contrast, int* valid, float* rms) {
  VG_FIGURE_LOOP(r, count) {
    valid[r] = cuda_ops::figure_normalise(patches + r * points, points, min_contrast, rms ? rms + r : nullptr) ? 1 : 0;
  }
}

__global__ void unsymmetric_kernel(float* patches, int count, int points, const float* xy, FigureBands b,
                                   const float* rms, float min_contrast, int* valid) {
  VG_FIGURE_LOOP(r, count) {
    if (!valid[r]) continue;
    valid[r] = cuda_ops::figure_unsymmetric(patches + r * points, points, b.band, b.offset, b.spread, b.bands, xy,
                                            b.plane_norm, rms[r], b.min_share, min_contrast)
                   ? 1
                   : 0;
  }
}

__global__ void correlations4_kernel(const float* patches, const int* valid, int count, int points, const float* bank,
                                     int templates, float* correlations) {
  VG_FIGURE_LOOP(k, static_cast<long>(count) * templates) {
    const long r = k / templates, t = k % templates;
    correlations[k] = valid[r] ? cuda_ops::figure_correlation4(patches + r * points, bank + t * points, points) : 0.f;
  }
}

__global__ void correlations_kernel(const float* patches, const int* valid, int count, int points, const float* bank,
                                    int templates, float* correlations) {
  VG_FIGURE_LOOP(k, static_cast<long>(count) * templates) {
    const long r = k / templates, t = k % templates;
    correlations[k] = valid[r] ? cuda_ops::figure_correlation(patches + r * points, bank + t * points, points) : 0.f;
  }
}

}  // namespace

void launch_figure_samples(const uint8_t* gray, int stride, int width, int height, const cuda_ops::FigureRing* rings,
                           int count, const float* xy, int points, float* patches, cudaStream_t stream) {
  VG_LAUNCH(samples_kernel, grid_for(static_cast<long>(count) * points), kBlock, 0, stream)(gray, stride, width, height,
                                                                                    rings, count, xy, points, patches);
}

void launch_figure_normalise(float* patches, int count, int points, float min_contrast, int* valid,
                             cudaStream_t stream, float* rms) {
  VG_LAUNCH(normalise_kernel, grid_for(count), kBlock, 0, stream)(patches, count, points, min_contrast, valid, rms);
}

void launch_figure_unsymmetric(float* patches, int count, int points, const float* xy, FigureBands bands,
                               const float* rms, float min_contrast, int* valid, cudaStream_t stream) {
  VG_LAUNCH(unsymmetric_kernel, grid_for(count), kBlock, 0, stream)(patches, count, points, xy, bands, rms, min_contrast,
                                                              valid);
}

void launch_figure_correlations4(const float* patches, const int* valid, int count, int points, const float* bank,
                                 int templates, float* correlations, cudaStream_t stream) {
  VG_LAUNCH(correlations4_kernel, grid_for(static_cast<long>(count) * templates), kBlock, 0, stream)(
      patches, valid, count, points, bank, templates, correlations);
}

void launch_figure_correlations(const float* patches, const int* valid, int count, int points, const float* bank,
                                int templates, float* correlations, cudaStream_t stream) {
  VG_LAUNCH(correlations_kernel, grid_for(static_cast<long>(count) * templates), kBlock, 0, stream)(
      patches, valid, count, points, bank, templates, correlations);
}

}  // namespace vg::cuda_kernels
