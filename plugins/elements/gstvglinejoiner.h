/* vglinejoiner's type, for its CUDA twin (gstvgcudalinejoiner.cpp), which
 * derives from it: the same properties and meta, with the join made by a
 * hook. */
#pragma once

#include "gstvganalyzer.h"
#include "vgcommon.h"

#include "vision/line_joiner.h"

#include <string>
#include <vector>

G_BEGIN_DECLS

#define GST_TYPE_VG_LINE_JOINER (gst_vg_line_joiner_get_type ())
G_DECLARE_FINAL_TYPE (GstVgLineJoiner, gst_vg_line_joiner, GST, VG_LINE_JOINER, GstVgAnalyzer)

/* Stands in for vg::LineJoiner(params).run (upstream's segments and
 * ellipses, gray): this frame's lines and intersections into `out`, or, the
 * hook having left them pending on `meta` (vg_analysis_meta_set_pending:
 * still on their way from a GPU), `pending` set. False with `error` set:
 * the frame fails with it. */
typedef gboolean (*GstVgJoinFunc) (GstVgLineJoiner * self, const vg::JoinParams & params,
    const vgst::Analysis & upstream, const cv::Mat & gray, VgAnalysisMeta * meta, vg::JoinResult & out,
    bool & pending, std::string & error);

struct _GstVgLineJoiner {
  GstVgAnalyzer parent;

  vg::JoinParams settings;  /* under the object lock */
  GstVgJoinFunc join_func;  /* NULL: the CPU (vg::LineJoiner) */
  guint64 frames_taken;     /* under the object lock: joins taken from the segment stage (vgdecision.h) */
};

/* Set by a subclass's instance init. */
void gst_vg_line_joiner_set_join_func (GstVgLineJoiner * self, GstVgJoinFunc func);

G_END_DECLS
