#include "cuda_match.h"

#include "device_buffer.cuh"
#include "kernels/match_kernels.cuh"

#include <cstring>

namespace vg::cuda {

namespace ops = cuda_ops;

struct CudaLineRules::DeviceState {
  StreamHandle stream;  // its own, or its element's (use_stream)
  DeviceBuffer frame, input, scratch, answers;
  HostBuffer staging, back;
  Downloads down{back};
};

CudaLineRules::CudaLineRules() = default;
CudaLineRules::~CudaLineRules() = default;

bool CudaLineRules::run(const MatchPack& pack, const uint8_t* gray, int stride, const uint8_t* device_gray,
                        std::vector<ops::MatchAnswer>& answers, std::string& error) {
  return launch(pack, nullptr, gray, stride, device_gray, answers, error);
}

bool CudaLineRules::run_joined(const MatchPack& pack, const JoinedOnDevice& joined, const uint8_t* gray, int stride,
                               const uint8_t* device_gray, std::vector<ops::MatchAnswer>& answers,
                               std::string& error) {
  if (!joined.header || !joined.lines || !joined.crossings || !joined.ready || joined.max_lines < 0) {
    error = "no joined lines on the device";
    return false;
  }
  return launch(pack, &joined, gray, stride, device_gray, answers, error);
}

bool CudaLineRules::launch(const MatchPack& pack, const JoinedOnDevice* joined, const uint8_t* gray, int stride,
                           const uint8_t* device_gray, std::vector<ops::MatchAnswer>& answers, std::string& error) {
  const size_t regions = pack.regions.size();
  answers.assign(regions, ops::MatchAnswer{});
  const int width = pack.settings.width, height = pack.settings.height;
  if (!device_gray && (!gray || width <= 0 || height <= 0)) {
    error = "no frame to check the figures on";
    return false;
  }
  if (!start_state(state_, shared_stream_, "vgpatternmatcher", error)) return false;
  if (regions == 0) return true;
  DeviceState& s = *state_;
  // The joiner's lines are made here on the device (room for as many as it
  // may give), else they go up with the regions.
  const size_t line_count = joined ? static_cast<size_t>(joined->max_lines) : pack.lines.size();
  const size_t crossing_count = joined ? static_cast<size_t>(ops::kMaxJoinCrossings) : pack.crossings.size();
  const size_t lines_bytes = sizeof(ops::MatchLine) * line_count;
  const size_t crossings_bytes = sizeof(ops::MatchCrossing) * crossing_count;
  const size_t regions_bytes = sizeof(ops::MatchRegion) * regions;
  const size_t counts_bytes = joined ? 4 * sizeof(int) : 0;
  const size_t input_bytes = lines_bytes + crossings_bytes + regions_bytes + counts_bytes;
  const size_t upload_bytes = joined ? regions_bytes : input_bytes;
  const size_t frame_bytes = device_gray ? 0 : static_cast<size_t>(width) * height;
  if (!reserve_all({std::pair{&s.frame, frame_bytes}, std::pair{&s.input, input_bytes},
                    std::pair{&s.scratch, sizeof(ops::MatchScratch) * regions},
                    std::pair{&s.answers, sizeof(ops::MatchAnswer) * regions}}, error))
    return false;
  if (cudaError_t err = s.staging.reserve(upload_bytes); err != cudaSuccess) {
    error = cuda_error("cudaMallocHost", err);
    return false;
  }
  char* input = s.input.as<char>();
  char* staged = s.staging.as<char>();
  char* regions_at = input + lines_bytes + crossings_bytes;
  if (joined) {
    std::memcpy(staged, pack.regions.data(), regions_bytes);
    cudaMemcpyAsync(regions_at, s.staging.ptr, regions_bytes, cudaMemcpyHostToDevice, s.stream);
  } else {
    if (lines_bytes) std::memcpy(staged, pack.lines.data(), lines_bytes);
    if (crossings_bytes) std::memcpy(staged + lines_bytes, pack.crossings.data(), crossings_bytes);
    std::memcpy(staged + lines_bytes + crossings_bytes, pack.regions.data(), regions_bytes);
    cudaMemcpyAsync(input, s.staging.ptr, input_bytes, cudaMemcpyHostToDevice, s.stream);
  }
  const uint8_t* frame = device_frame(device_gray, gray, stride, width, height, s.frame, s.stream);
  ops::MatchWork w{reinterpret_cast<const ops::MatchLine*>(input),
                   reinterpret_cast<const ops::MatchCrossing*>(input + lines_bytes),
                   reinterpret_cast<const ops::MatchRegion*>(regions_at),
                   pack.settings,
                   frame,
                   width,
                   s.scratch.as<ops::MatchScratch>(),
                   s.answers.as<ops::MatchAnswer>()};
  if (joined) {
    // The joiner's work first, waited for on the device, not the host.
    if (cudaError_t err = cudaStreamWaitEvent(s.stream, static_cast<cudaEvent_t>(joined->ready), 0);
        err != cudaSuccess) {
      (void)cudaGetLastError();
      error = cuda_error("cudaStreamWaitEvent (the joiner's lines)", err);
      cudaStreamSynchronize(s.stream);
      return false;
    }
    int* counts = reinterpret_cast<int*>(regions_at + regions_bytes);
    const ops::HandoffWork h{joined->header,
                             joined->lines,
                             joined->crossings,
                             joined->max_lines,
                             joined->frame_slot,
                             reinterpret_cast<ops::MatchLine*>(input),
                             reinterpret_cast<ops::MatchCrossing*>(input + lines_bytes),
                             counts};
    cuda_kernels::launch_handoff(h, s.stream);
    w.counts = counts;
  }
  cuda_kernels::launch_line_rules(w, s.stream);
  s.down.add(answers.data(), s.answers.ptr, sizeof(ops::MatchAnswer) * regions);
  return s.down.wait(s.stream, "line rule kernel", error);
}

void* CudaLineRules::stream(std::string& error) { return stage_stream(state_, shared_stream_, "vgpatternmatcher", error); }

void CudaLineRules::use_stream(void* stream) { share_stage_stream(state_, shared_stream_, stream); }

}  // namespace vg::cuda
