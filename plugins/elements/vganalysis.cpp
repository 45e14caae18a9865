// The analysis meta as vision types (vgcommon.h's Analysis, read_analysis,
// add_*): what the stages read and write, apart from the element code, so a
// test can go through the meta as the elements do without the plugin.
#include "vgcommon.h"

#include <algorithm>

namespace vgst {

gint Analysis::region_id(int region) const {
  if (region < 0 || size_t(region) >= ellipse_ids.size()) return VG_ID_NONE;
  return ellipse_ids[size_t(region)];
}

int Analysis::region_index(gint id) const {
  auto it = std::find(ellipse_ids.begin(), ellipse_ids.end(), id);
  return id == VG_ID_NONE || it == ellipse_ids.end() ? vg::kFrameRegion
                                                     : int(it - ellipse_ids.begin());
}

void read_ellipses(const VgAnalysisMeta* meta, std::vector<vg::Ellipse>& ellipses, std::vector<gint>* ids) {
  ellipses.clear();
  if (ids) ids->clear();
  for (guint i = 0; i < vg_analysis_meta_n_ellipses(meta); ++i) {
    const VgEllipse* e = vg_analysis_meta_get_ellipse(meta, i);
    vg::Ellipse v;
    v.center = {e->cx, e->cy};
    v.axes = {e->width, e->height};
    v.angle_deg = e->angle_deg;
    v.inner_radius = e->inner_radius;
    ellipses.push_back(v);
    if (ids) ids->push_back(e->id);
  }
}

Analysis read_analysis(const VgAnalysisMeta* meta) {
  Analysis a;
  read_ellipses(meta, a.ellipses, &a.ellipse_ids);
  for (guint i = 0; i < vg_analysis_meta_n_segments(meta); ++i) {
    const VgSegment* s = vg_analysis_meta_get_segment(meta, i);
    a.segments.push_back({{s->x0, s->y0}, {s->x1, s->y1}, a.region_index(s->parent)});
  }
  for (guint i = 0; i < vg_analysis_meta_n_lines(meta); ++i) {
    const VgLine* l = vg_analysis_meta_get_line(meta, i);
    a.lines.push_back(vg::JoinedLine::from_ends({l->x0, l->y0}, {l->x1, l->y1}, a.region_index(l->parent)));
    a.line_ids.push_back(l->id);
  }
  auto line_index = [&](gint id) {
    auto it = std::find(a.line_ids.begin(), a.line_ids.end(), id);
    return it == a.line_ids.end() ? -1 : int(it - a.line_ids.begin());
  };
  for (guint i = 0; i < vg_analysis_meta_n_intersections(meta); ++i) {
    const VgIntersection* x = vg_analysis_meta_get_intersection(meta, i);
    vg::Intersection v;
    v.point = {x->x, x->y};
    v.line_a = line_index(x->parent);
    v.line_b = line_index(x->line_b);
    v.region = a.region_index(x->region);
    v.angle_deg = x->angle_deg;
    a.intersections.push_back(v);
    a.intersection_ids.push_back(x->id);
  }
  return a;
}

std::vector<gint> add_ellipses(VgAnalysisMeta* meta, const std::vector<vg::Ellipse>& ellipses) {
  std::vector<gint> ids;
  for (const vg::Ellipse& e : ellipses) {
    VgEllipse v{};
    v.parent = VG_ID_NONE;
    v.cx = e.center.x;
    v.cy = e.center.y;
    v.width = e.axes.width;
    v.height = e.axes.height;
    v.angle_deg = e.angle_deg;
    v.inner_radius = e.inner_radius;
    ids.push_back(vg_analysis_meta_add_ellipse(meta, &v));
  }
  return ids;
}

void add_segments(VgAnalysisMeta* meta, const Analysis& upstream,
                  const std::vector<vg::Segment>& segments) {
  for (const vg::Segment& s : segments) {
    VgSegment v{};
    v.parent = upstream.region_id(s.region);
    v.x0 = s.a.x;
    v.y0 = s.a.y;
    v.x1 = s.b.x;
    v.y1 = s.b.y;
    vg_analysis_meta_add_segment(meta, &v);
  }
}

void add_joined(VgAnalysisMeta* meta, const Analysis& upstream, const vg::JoinResult& joined) {
  std::vector<gint> line_ids;
  for (const vg::JoinedLine& l : joined.lines) {
    VgLine v{};
    v.parent = upstream.region_id(l.region);
    const cv::Point2f a = l.end0(), b = l.end1();
    v.x0 = a.x;
    v.y0 = a.y;
    v.x1 = b.x;
    v.y1 = b.y;
    v.n_segments = gint(l.segments.size());
    line_ids.push_back(vg_analysis_meta_add_line(meta, &v));
  }
  auto line_id = [&](int index) {
    return index >= 0 && size_t(index) < line_ids.size() ? line_ids[size_t(index)] : VG_ID_NONE;
  };
  for (const vg::Intersection& x : joined.intersections) {
    VgIntersection v{};
    v.parent = line_id(x.line_a);
    v.line_b = line_id(x.line_b);
    v.region = upstream.region_id(x.region);
    v.x = x.point.x;
    v.y = x.point.y;
    v.angle_deg = x.angle_deg;
    vg_analysis_meta_add_intersection(meta, &v);
  }
}

}  // namespace vgst
