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

namespace {

// The pack's regions are the ones its settings count (launch sizes by the settings).
bool counts_hold(const MatchPack& pack, std::string& error) {
  if (pack.settings.regions == static_cast<int>(pack.regions.size())) return true;
  error = "the rules' region count is not their regions'";
  return false;
}

}  // namespace

bool CudaLineRules::run(const MatchPack& pack, const uint8_t* gray, int stride, const uint8_t* device_gray,
                        std::vector<ops::MatchAnswer>& answers, std::string& error) {
  answers.assign(pack.regions.size(), ops::MatchAnswer{});
  if (!counts_hold(pack, error)) return false;
  return launch(pack.settings, &pack, nullptr, nullptr, gray, stride, device_gray, answers.data(), false, error);
}

bool CudaLineRules::run_joined(const MatchPack& pack, const JoinedOnDevice& joined, const uint8_t* gray, int stride,
                               const uint8_t* device_gray, std::vector<ops::MatchAnswer>& answers,
                               std::string& error) {
  answers.assign(pack.regions.size(), ops::MatchAnswer{});
  if (!counts_hold(pack, error)) return false;
  if (!joined.header || !joined.lines || !joined.crossings || !joined.ready || joined.max_lines < 0) {
    error = "no joined lines on the device";
    return false;
  }
  return launch(pack.settings, &pack, &joined, nullptr, gray, stride, device_gray, answers.data(), false, error);
}

bool CudaLineRules::queue_joined(const ops::MatchSettings& settings, const JoinedOnDevice& joined,
                                 const ops::MatchRegion* device_regions, const uint8_t* device_gray,
                                 ops::MatchAnswer* answers_back, std::string& error) {
  if (!joined.header || !joined.lines || !joined.crossings || !joined.ready || joined.max_lines < 0 ||
      !device_regions || !device_gray || !answers_back || settings.regions <= 0) {
    error = "no joined lines, regions or frame on the device";
    return false;
  }
  return launch(settings, nullptr, &joined, device_regions, nullptr, 0, device_gray, answers_back, true, error);
}

bool CudaLineRules::launch(const ops::MatchSettings& settings, const MatchPack* pack, const JoinedOnDevice* joined,
                           const ops::MatchRegion* device_regions, const uint8_t* gray, int stride,
                           const uint8_t* device_gray, ops::MatchAnswer* answers, bool queued, std::string& error) {
  const size_t regions = static_cast<size_t>(settings.regions > 0 ? settings.regions : 0);
  const int width = settings.width, height = settings.height;
  if (!device_gray && (!gray || width <= 0 || height <= 0)) {
    error = "no frame to check the figures on";
    return false;
  }
  if (!start_state(state_, shared_stream_, "vgpatternmatcher", error)) return false;
  if (regions == 0) return true;
  DeviceState& s = *state_;
  // The joiner's lines are made here on the device (room for as many as it
  // may give), else they go up with the regions; regions made on the device
  // are read where they lie.
  const size_t line_count = joined ? static_cast<size_t>(joined->max_lines) : pack->lines.size();
  const size_t crossing_count = joined ? static_cast<size_t>(ops::kMaxJoinCrossings) : pack->crossings.size();
  const size_t lines_bytes = sizeof(ops::MatchLine) * line_count;
  const size_t crossings_bytes = sizeof(ops::MatchCrossing) * crossing_count;
  const size_t regions_bytes = device_regions ? 0 : sizeof(ops::MatchRegion) * regions;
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
    if (regions_bytes) {
      std::memcpy(staged, pack->regions.data(), regions_bytes);
      cudaMemcpyAsync(regions_at, s.staging.ptr, regions_bytes, cudaMemcpyHostToDevice, s.stream);
    }
  } else {
    if (lines_bytes) std::memcpy(staged, pack->lines.data(), lines_bytes);
    if (crossings_bytes) std::memcpy(staged + lines_bytes, pack->crossings.data(), crossings_bytes);
    std::memcpy(staged + lines_bytes + crossings_bytes, pack->regions.data(), regions_bytes);
    cudaMemcpyAsync(input, s.staging.ptr, input_bytes, cudaMemcpyHostToDevice, s.stream);
  }
  const uint8_t* frame = device_frame(device_gray, gray, stride, width, height, s.frame, s.stream);
  ops::MatchWork w{reinterpret_cast<const ops::MatchLine*>(input),
                   reinterpret_cast<const ops::MatchCrossing*>(input + lines_bytes),
                   device_regions ? device_regions : reinterpret_cast<const ops::MatchRegion*>(regions_at),
                   settings,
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
  if (queued) {
    // Into the caller's page-locked memory when the stream gets there.
    cudaMemcpyAsync(answers, s.answers.ptr, sizeof(ops::MatchAnswer) * regions, cudaMemcpyDeviceToHost, s.stream);
    if (cudaError_t err = cudaGetLastError(); err != cudaSuccess) {
      error = cuda_error("line rule kernel", err);
      cudaStreamSynchronize(s.stream);
      return false;
    }
    return true;
  }
  s.down.add(answers, s.answers.ptr, sizeof(ops::MatchAnswer) * regions);
  return s.down.wait(s.stream, "line rule kernel", error);
}

void* CudaLineRules::stream(std::string& error) { return stage_stream(state_, shared_stream_, "vgpatternmatcher", error); }

void CudaLineRules::use_stream(void* stream) { share_stage_stream(state_, shared_stream_, stream); }

}  // namespace vg::cuda
