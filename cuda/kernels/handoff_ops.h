// One thread's work for the hand-off of the joined lines from the line
// joiner to the pattern matcher on the device (match_kernels.cu, run by
// cuda_match.h's run_joined), for the device and the host: the joiner's
// answer (line_ops.h's JoinHeader, JoinLine, JoinCrossing, where
// cuda_join.h's launch left it) made into the matcher's input (match_ops.h's
// MatchLine, MatchCrossing) where it lies, as line_plan.h's unpack_join and
// match_plan.h's pack_match make it on the host from the meta: the live
// lines by index, each from its ends as the meta keeps it, a line of the
// frame's slot in the frame's region, and the intersections in
// the CPU's (a, b) order (the device found them in any order: each is put
// at its rank). The counts are read on the device, so nothing waits for
// the joiner on the host (tests/cuda/test_handoff_grid.cpp checks the
// hand-off against the host's unpack, meta and pack, to the bit). It
// assumes the joiner's lines are the meta's only ones (the element hands
// off only then).
#pragma once

#include "line_ops.h"
#include "match_ops.h"

namespace vg::cuda_ops {

struct HandoffWork {
  const JoinHeader* header;
  const JoinLine* lines;          // [max_lines], the live ones first, by index
  const JoinCrossing* crossings;  // [kMaxJoinCrossings], in any order
  int max_lines;                  // the joiner's segments (no more lines than that)
  int frame_slot;                 // the joiner's slot of the whole frame
  MatchLine* out_lines;           // [max_lines]
  MatchCrossing* out_crossings;   // [kMaxJoinCrossings]
  int* counts;                    // [2]: the lines and the intersections, for the rules (MatchWork::counts)
};

// The counts the matcher takes: what the joiner found, within what it kept
// (more than that and the host's unpack refuses the frame: the matcher then
// rules on the host's lines instead).
VG_HD inline int handoff_lines(const HandoffWork& w) {
  const int n = w.header->lines;
  return n < 0 ? 0 : n > w.max_lines ? w.max_lines : n;
}
VG_HD inline int handoff_crossings(const HandoffWork& w) {
  const int n = w.header->crossings;
  return n < 0 ? 0 : n > kMaxJoinCrossings ? kMaxJoinCrossings : n;
}

// Thread 0 writes the counts.
VG_HD inline void handoff_counts_at(const HandoffWork& w, int i) {
  if (i != 0) return;
  w.counts[0] = handoff_lines(w);
  w.counts[1] = handoff_crossings(w);
}

// Line k (a thread a line slot), as the matcher reads it from the meta
// (vgst::read_analysis): from its ends (JoinedLine::end0, end1), its
// direction their difference over its length (cv::norm), from 0 to that
// length.
VG_HD inline void handoff_line_at(const HandoffWork& w, int k) {
  if (k >= handoff_lines(w)) return;
  const JoinLine& l = w.lines[k];
  const P2 a = p2(l.px + l.t0 * l.dx, l.py + l.t0 * l.dy), b = p2(l.px + l.t1 * l.dx, l.py + l.t1 * l.dy);
  const P2 d = b - a;
  const float len = norm2(d);
  const P2 dir = len > 0 ? d / len : p2(1.f, 0.f);
  w.out_lines[k] = MatchLine{a.x, a.y, dir.x, dir.y, 0.f, len, l.region == w.frame_slot ? -1 : l.region};
}

// Intersection i, at its rank among the intersections by (a, b) (a thread
// an intersection; each pair of lines crosses once, so the ranks are
// distinct).
VG_HD inline void handoff_crossing_at(const HandoffWork& w, int i) {
  const int n = handoff_crossings(w);
  if (i >= n) return;
  const JoinCrossing& c = w.crossings[i];
  int rank = 0;
  for (int j = 0; j < n; ++j) {
    const JoinCrossing& o = w.crossings[j];
    rank += o.a < c.a || (o.a == c.a && o.b < c.b);
  }
  w.out_crossings[rank] = MatchCrossing{c.x, c.y, c.a, c.b, c.region == w.frame_slot ? -1 : c.region};
}

}  // namespace vg::cuda_ops
