// The host's way from the joiner's answer to the matcher's input, for the
// hand-off's tests: the answer unpacked (line_plan.h), written to the
// analysis meta as vglinejoiner writes it, read back as vgpatternmatcher
// reads it (vganalysis.cpp) and packed (match_plan.h).
#pragma once

#include "line_plan.h"
#include "match_plan.h"
#include "vgcommon.h"

#include <gst/gst.h>

#include <vector>

namespace vg::cuda {

// The host's way: unpacked, into the meta, read back, packed.
inline bool host_way(const JoinPack& pack, const JoinBack& back, const std::vector<vg::Ellipse>& ellipses,
              cv::Size size, const vg::MatchParams& mp, MatchPack& out) {
  vg::JoinResult joined;
  if (!unpack_join(pack, back, joined)) return false;
  GstBuffer* buffer = gst_buffer_new();
  VgAnalysisMeta* meta = vg_analysis_meta_get_or_add(buffer);
  vgst::add_ellipses(meta, ellipses);
  vgst::add_joined(meta, vgst::read_analysis(meta), joined);
  const vgst::Analysis read = vgst::read_analysis(meta);
  pack_match(read.lines, read.intersections, read.ellipses, size, mp, out);
  gst_buffer_unref(buffer);
  return true;
}


}  // namespace vg::cuda
