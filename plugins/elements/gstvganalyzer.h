// GstVgAnalyzer: the base of the in-place landing stages. It takes the
// formats in VG_VIDEO_FORMATS, refuses others with a message naming them,
// refuses frames under 16x16, maps each frame (read-only unless the subclass
// draws; not at all when it reads no pixels) and hands it with the buffer's
// analysis meta to `analyze`.
#pragma once

#include <gst/video/gstvideofilter.h>
#include <vguide/vgmeta.h>

G_BEGIN_DECLS

#define GST_TYPE_VG_ANALYZER (gst_vg_analyzer_get_type ())
G_DECLARE_DERIVABLE_TYPE (GstVgAnalyzer, gst_vg_analyzer, GST, VG_ANALYZER, GstVideoFilter)

struct _GstVgAnalyzerClass {
  GstVideoFilterClass parent_class;

  /* TRUE for elements that draw on the frame (the overlay). */
  gboolean writes_pixels;
  /* TRUE for elements that read the meta and the frame's size alone
   * (vgposeestimator): the frame is not mapped (its planes' pointers are
   * null in `analyze`), so it may lie in any memory, and a frame in CUDA
   * memory passes with nothing copied down. */
  gboolean reads_no_pixels;

  /* Extra flags to map this buffer with (a CUDA twin's GST_MAP_CUDA, for a
   * frame in CUDA memory it reads where it is), or 0: the frame is mapped
   * for the CPU. NULL: always 0. */
  GstMapFlags (*device_map_flags) (GstVgAnalyzer * self, GstBuffer * buffer);
  /* For a frame mapped on the device: a memory holding its gray image
   * (width*height bytes, rows packed) whose mapping for reading gives the
   * host its pixels (transfer full), asked for only when the element reads
   * the gray on the host (gst_vg_analyzer_gray), or NULL: the frame is then
   * mapped for the CPU at that point (all its planes copied down). NULL
   * hook: the same. */
  GstMemory *(*host_gray) (GstVgAnalyzer * self, GstBuffer * buffer);

  /* One frame; `meta` is the buffer's analysis (added if it had none). */
  GstFlowReturn (*analyze) (GstVgAnalyzer * self, GstVideoFrame * frame,
      VgAnalysisMeta * meta);
};

G_END_DECLS

#ifdef __cplusplus
#include <opencv2/core.hpp>

/* The frame's gray image: the luma plane itself for GRAY8, I420 and NV12, a
 * conversion (into storage the analyzer keeps between frames) otherwise.
 * For a frame mapped on the device, the host's copy of its gray (the
 * class's host_gray, or the frame mapped for the CPU), made on the first
 * call during `analyze` and kept until it ends: nothing is copied down for
 * an element that never asks. When it cannot be had, a blank image, and
 * the frame then fails with an element error. */
cv::Mat gst_vg_analyzer_gray (GstVgAnalyzer * self, const GstVideoFrame * frame);
/* The buffer of the frame being analysed (transfer none), for the hooks the
 * CUDA twins give their CPU elements; nullptr outside analyze. */
GstBuffer *gst_vg_analyzer_current_buffer (GstVgAnalyzer * self);
/* During analyze: whether the frame was mapped on the device
 * (device_map_flags): its planes are then device pointers. */
bool gst_vg_analyzer_frame_on_device (GstVgAnalyzer * self);
/* For the CUDA twins' class_init (and vgposeestimator's, which maps no
 * pixels): sink and src templates that take the formats in system memory
 * and in CUDA memory (memory:CUDAMemory, from cudaupload or a decoder),
 * system memory first. */
void gst_vg_analyzer_class_add_device_templates (GstElementClass * klass);
/* The part of the frame to search: the meta's search region (a tracker's
 * request, see vg_analysis_meta_get_search_region) clipped to the frame, or
 * the whole frame. */
cv::Rect gst_vg_analyzer_search_region (const VgAnalysisMeta * meta, cv::Size frame);
#endif
