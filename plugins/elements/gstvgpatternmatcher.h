/* vgpatternmatcher's type, for its CUDA twin (gstvgcudapatternmatcher.cpp),
 * which derives from it: the same properties and meta, with the far rings'
 * figure comparison made by a hook. */
#pragma once

#include "gstvganalyzer.h"

#include "vision/pattern_matcher.h"

#include <string>
#include <vector>

G_BEGIN_DECLS

#define GST_TYPE_VG_PATTERN_MATCHER (gst_vg_pattern_matcher_get_type ())
G_DECLARE_FINAL_TYPE (GstVgPatternMatcher, gst_vg_pattern_matcher, GST, VG_PATTERN_MATCHER,
    GstVgAnalyzer)

/* Prepares, for this frame's `gray`, `ellipses`, `lines` and
 * `intersections`, the functions that stand in for vg::match_figure
 * (`figure`), vg::match_blurred_figure (`blurred`) and
 * vg::line_rule_detections (`rules`); one left empty: the CPU's. False with
 * `error` set: the frame fails with it. */
typedef gboolean (*GstVgFigureFunc) (GstVgPatternMatcher * self, const vg::MatchParams & params,
    const cv::Mat & gray, const std::vector<vg::Ellipse> & ellipses, const std::vector<vg::JoinedLine> & lines,
    const std::vector<vg::Intersection> & intersections, vg::FigureFunc & figure, vg::FigureFunc & blurred,
    vg::RulesFunc & rules, std::string & error);

/* Called first, before the meta's entries are read (reading them adds a
 * stage's pending ones: vg_analysis_meta_set_pending): a GPU's work on
 * what is still on the GPU queued and waited for, so that reading them
 * then waits for nothing. False with `error` set: the frame fails with it. */
typedef gboolean (*GstVgMatchLaunchFunc) (GstVgPatternMatcher * self, const vg::MatchParams & params,
    const cv::Mat & gray, const VgAnalysisMeta * meta, std::string & error);

struct _GstVgPatternMatcher {
  GstVgAnalyzer parent;

  vg::MatchParams settings;  /* under the object lock */
  GstVgMatchLaunchFunc launch_func;  /* NULL: none */
  guint64 frames_taken;  /* under the object lock: detections taken from the segment stage (vgdecision.h) */
  GstVgFigureFunc figure_func;  /* NULL: the CPU (vg::match_figure) */
};

/* Set by a subclass's instance init. */
void gst_vg_pattern_matcher_set_figure_func (GstVgPatternMatcher * self, GstVgFigureFunc func);
void gst_vg_pattern_matcher_set_launch_func (GstVgPatternMatcher * self, GstVgMatchLaunchFunc func);

G_END_DECLS
