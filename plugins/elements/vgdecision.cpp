// The segment stage's fallback decision on the buffer (vgdecision.h).
#include "vgdecision.h"

#include <gst/video/video.h>

namespace vgst {
namespace {

struct DecisionMeta {
  GstMeta meta;
  std::shared_ptr<const StageDecision>* decision;  // on the heap: the meta's memory is GStreamer's
};

GType decision_meta_api_type() {
  static GType type = 0;
  // Made on the frame's pixels: a conversion, a scale, a flip or a crop drops it.
  static const gchar* tags[] = {GST_META_TAG_VIDEO_STR, GST_META_TAG_VIDEO_COLORSPACE_STR, GST_META_TAG_VIDEO_SIZE_STR,
                                GST_META_TAG_VIDEO_ORIENTATION_STR, nullptr};
  if (g_once_init_enter(&type)) g_once_init_leave(&type, gst_meta_api_type_register("VgStageDecisionMetaAPI", tags));
  return type;
}

gboolean decision_meta_init(GstMeta* meta, gpointer, GstBuffer*) {
  reinterpret_cast<DecisionMeta*>(meta)->decision = new std::shared_ptr<const StageDecision>();
  return TRUE;
}

void decision_meta_free(GstMeta* meta, GstBuffer*) {
  auto* m = reinterpret_cast<DecisionMeta*>(meta);
  delete m->decision;
  m->decision = nullptr;
}

const GstMetaInfo* decision_meta_info();

gboolean decision_meta_transform(GstBuffer* dest, GstMeta* meta, GstBuffer*, GQuark type, gpointer) {
  // A copy holds the same pixels and the same analysis.
  if (!GST_META_TRANSFORM_IS_COPY(type)) return FALSE;
  if (gst_buffer_get_meta(dest, decision_meta_api_type())) return TRUE;
  auto* copy = reinterpret_cast<DecisionMeta*>(gst_buffer_add_meta(dest, decision_meta_info(), nullptr));
  if (!copy) return FALSE;
  *copy->decision = *reinterpret_cast<DecisionMeta*>(meta)->decision;
  return TRUE;
}

const GstMetaInfo* decision_meta_info() {
  static const GstMetaInfo* info = nullptr;
  if (g_once_init_enter(&info)) {
    const GstMetaInfo* i = gst_meta_register(decision_meta_api_type(), "VgStageDecisionMeta", sizeof(DecisionMeta),
                                             decision_meta_init, decision_meta_free, decision_meta_transform);
    g_once_init_leave(&info, i);
  }
  return info;
}

bool same(const vg::Ellipse& a, const vg::Ellipse& b) {
  return a.center == b.center && a.axes == b.axes && a.angle_deg == b.angle_deg && a.inner_radius == b.inner_radius &&
         a.area_error == b.area_error;
}
bool same(const vg::Segment& a, const vg::Segment& b) { return a.a == b.a && a.b == b.b && a.region == b.region; }
bool same(const vg::JoinedLine& a, const vg::JoinedLine& b) {
  return a.point == b.point && a.dir == b.dir && a.t0 == b.t0 && a.t1 == b.t1 && a.region == b.region &&
         a.segments == b.segments;
}
bool same(const vg::Intersection& a, const vg::Intersection& b) {
  return a.point == b.point && a.line_a == b.line_a && a.line_b == b.line_b && a.region == b.region &&
         a.angle_deg == b.angle_deg;
}
template <typename T>
bool same(const std::vector<T>& a, const std::vector<T>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (!same(a[i], b[i])) return false;
  return true;
}

}  // namespace

std::shared_ptr<const StageDecision> decide(const Analysis& upstream, const std::vector<vg::Segment>& segments,
                                            const cv::Mat& gray) {
  auto d = std::make_shared<StageDecision>();
  d->ellipses = upstream.ellipses;
  d->segments = segments;
  d->joined = vg::LineJoiner(d->join).run(segments, upstream.ellipses, gray);
  d->lines.reserve(d->joined.lines.size());
  for (const vg::JoinedLine& l : d->joined.lines) d->lines.push_back(vg::JoinedLine::from_ends(l.end0(), l.end1(), l.region));
  d->detections = vg::PatternMatcher(d->match).run(d->lines, d->joined.intersections, upstream.ellipses, gray);
  return d;
}

void attach_decision(GstBuffer* buffer, std::shared_ptr<const StageDecision> decision) {
  auto* m = reinterpret_cast<DecisionMeta*>(gst_buffer_get_meta(buffer, decision_meta_api_type()));
  if (!m) m = reinterpret_cast<DecisionMeta*>(gst_buffer_add_meta(buffer, decision_meta_info(), nullptr));
  if (m) *m->decision = std::move(decision);
}

std::shared_ptr<const StageDecision> decision_on(GstBuffer* buffer) {
  auto* m = reinterpret_cast<DecisionMeta*>(gst_buffer_get_meta(buffer, decision_meta_api_type()));
  return m ? *m->decision : nullptr;
}

void drop_decision(GstBuffer* buffer) {
  if (GstMeta* m = gst_buffer_get_meta(buffer, decision_meta_api_type())) gst_buffer_remove_meta(buffer, m);
}

std::shared_ptr<const StageDecision> join_to_take(GstBuffer* buffer, const Analysis& upstream,
                                                  const vg::JoinParams& params) {
  std::shared_ptr<const StageDecision> d = decision_on(buffer);
  if (!d || d->join != params || !upstream.lines.empty() || !upstream.intersections.empty() ||
      !same(upstream.ellipses, d->ellipses) || !same(upstream.segments, d->segments))
    return nullptr;
  return d;
}

std::shared_ptr<const StageDecision> detections_to_take(GstBuffer* buffer, const Analysis& upstream,
                                                        const vg::MatchParams& params) {
  std::shared_ptr<const StageDecision> d = decision_on(buffer);
  if (!d || d->match != params || !same(upstream.ellipses, d->ellipses) || !same(upstream.lines, d->lines) ||
      !same(upstream.intersections, d->joined.intersections))
    return nullptr;
  return d;
}

}  // namespace vgst
