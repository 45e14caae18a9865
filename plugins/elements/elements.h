// The elements of the vguide plugin, registered by plugin.cpp.
#pragma once

#include <gst/gst.h>

G_BEGIN_DECLS

GST_ELEMENT_REGISTER_DECLARE (vgbinarize);
GST_ELEMENT_REGISTER_DECLARE (vgellipsefinder);
GST_ELEMENT_REGISTER_DECLARE (vgsegmentfinder);
GST_ELEMENT_REGISTER_DECLARE (vglinejoiner);
GST_ELEMENT_REGISTER_DECLARE (vgpatternmatcher);
GST_ELEMENT_REGISTER_DECLARE (vgoverlay);
GST_ELEMENT_REGISTER_DECLARE (vgdetectionsink);
GST_ELEMENT_REGISTER_DECLARE (vglandingdetector);
GST_ELEMENT_REGISTER_DECLARE (vgposeestimator);
GST_ELEMENT_REGISTER_DECLARE (vgmavlinksink);
GST_ELEMENT_REGISTER_DECLARE (vglanefinder);
GST_ELEMENT_REGISTER_DECLARE (vgundistort);
#ifdef VGUIDE_HAVE_CUDA
GST_ELEMENT_REGISTER_DECLARE (vgcudabinarize);
GST_ELEMENT_REGISTER_DECLARE (vgcudalanefinder);
GST_ELEMENT_REGISTER_DECLARE (vgcudasegmentfinder);
GST_ELEMENT_REGISTER_DECLARE (vgcudaellipsefinder);
GST_ELEMENT_REGISTER_DECLARE (vgcudalinejoiner);
GST_ELEMENT_REGISTER_DECLARE (vgcudapatternmatcher);
#endif

/* Enum and flags types the elements share (the bin proxies them). */
GType gst_vg_threshold_method_get_type (void);
GType gst_vg_segment_scope_get_type (void);
GType gst_vg_pattern_flags_get_type (void);
GType gst_vg_binarize_mode_get_type (void);
#define GST_TYPE_VG_THRESHOLD_METHOD (gst_vg_threshold_method_get_type ())
#define GST_TYPE_VG_SEGMENT_SCOPE (gst_vg_segment_scope_get_type ())
GType gst_vg_frame_hough_get_type (void);
#define GST_TYPE_VG_FRAME_HOUGH (gst_vg_frame_hough_get_type ())
#define GST_TYPE_VG_PATTERN_FLAGS (gst_vg_pattern_flags_get_type ())
#define GST_TYPE_VG_BINARIZE_MODE (gst_vg_binarize_mode_get_type ())

/* What the mask is of: the landing pattern's ink (default), or lane paint. */
typedef enum {
  GST_VG_BINARIZE_MODE_LANDING = 0,
  GST_VG_BINARIZE_MODE_LANES = 1,
} GstVgBinarizeMode;

typedef enum {
  GST_VG_PATTERN_CROSS = 1 << 0,
  GST_VG_PATTERN_TRIANGLES = 1 << 1,
} GstVgPatternFlags;

G_END_DECLS
