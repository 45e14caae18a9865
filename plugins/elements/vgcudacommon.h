/* What the CUDA elements share (built only with CUDA): the GstCudaContext
 * at start, with the errors a user can act on, and a mapped frame as the
 * CUDA stages take it. */
#pragma once

#include <gst/cuda/gstcudacontext.h>
#include <gst/video/video.h>

#include "cuda_binarize.h"

namespace vgst {

/* Loads libcuda and finds (or shares, through gst.cuda.context) the device's
 * context. On failure posts an element error naming `cpu_twin` (what to use
 * instead) and returns false. */
bool cuda_start (GstElement * element, gint device_id, GstCudaContext ** context,
    const char *cpu_twin);

/* The frame as a HostFrame: packed RGB-family formats as they are, GRAY8 and
 * (when `luma_only`) the luma plane of I420/NV12. False for the rest. */
bool cuda_host_frame (GstVideoFrame * frame, bool luma_only, vg::cuda::HostFrame & out);

}  // namespace vgst
