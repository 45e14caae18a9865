// vglandingdetector: the five landing stages in one bin,
//   vgbinarize ! vgellipsefinder ! vgsegmentfinder ! vglinejoiner ! vgpatternmatcher
// with the properties one usually tunes proxied from the stage that owns them
// (same name, range, default and blurb).
#include "elements.h"

GST_DEBUG_CATEGORY_STATIC (gst_vg_landing_detector_debug);
#define GST_CAT_DEFAULT gst_vg_landing_detector_debug

#define GST_TYPE_VG_LANDING_DETECTOR (gst_vg_landing_detector_get_type ())
G_DECLARE_FINAL_TYPE (GstVgLandingDetector, gst_vg_landing_detector, GST,
    VG_LANDING_DETECTOR, GstBin)

/* The stages in order, and the properties proxied from each. */
static const char *const kStages[] = {
  "vgbinarize", "vgellipsefinder", "vgsegmentfinder", "vglinejoiner", "vgpatternmatcher",
};
constexpr int kNStages = G_N_ELEMENTS (kStages);

struct Proxy {
  int stage;
  const char *property;
};
static const Proxy kProxies[] = {
  {0, "method"}, {0, "threshold"}, {0, "invert"}, {0, "blur-size"},
  {1, "min-radius"}, {1, "max-radius"},
  {2, "scope"},
  {4, "patterns"}, {4, "min-score"},
};

struct _GstVgLandingDetector {
  GstBin parent;

  GstElement *stages[kNStages];  /* owned by the bin */
};

G_DEFINE_TYPE_WITH_CODE (GstVgLandingDetector, gst_vg_landing_detector, GST_TYPE_BIN,
    GST_DEBUG_CATEGORY_INIT (gst_vg_landing_detector_debug, "vglandingdetector", 0,
        "vguide landing detector bin"));
GST_ELEMENT_REGISTER_DEFINE (vglandingdetector, "vglandingdetector", GST_RANK_NONE,
    GST_TYPE_VG_LANDING_DETECTOR);

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE ("sink",
    GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS_ANY);
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE ("src",
    GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS_ANY);

/* Property ids are 1 + the index in kProxies. */
static void
gst_vg_landing_detector_set_property (GObject * object, guint prop_id,
    const GValue * value, GParamSpec * pspec)
{
  auto *self = GST_VG_LANDING_DETECTOR (object);
  if (prop_id < 1 || prop_id > G_N_ELEMENTS (kProxies)) {
    G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
    return;
  }
  const Proxy & p = kProxies[prop_id - 1];
  g_object_set_property (G_OBJECT (self->stages[p.stage]), p.property, value);
}

static void
gst_vg_landing_detector_get_property (GObject * object, guint prop_id, GValue * value,
    GParamSpec * pspec)
{
  auto *self = GST_VG_LANDING_DETECTOR (object);
  if (prop_id < 1 || prop_id > G_N_ELEMENTS (kProxies)) {
    G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
    return;
  }
  const Proxy & p = kProxies[prop_id - 1];
  g_object_get_property (G_OBJECT (self->stages[p.stage]), p.property, value);
}

/* A copy of a stage's pspec (name, range, default, blurb) for the bin. An
 * override pspec would redirect to it, but GLib leaves redirected properties
 * out of g_object_class_list_properties, so gst-inspect would not show them. */
static GParamSpec *
copy_pspec (GParamSpec * p)
{
  const char *name = g_param_spec_get_name (p), *nick = g_param_spec_get_nick (p);
  const char *blurb = g_param_spec_get_blurb (p);
  const GParamFlags flags = GParamFlags ((p->flags & ~G_PARAM_STATIC_STRINGS) |
      G_PARAM_STATIC_NAME);
  if (G_IS_PARAM_SPEC_INT (p)) {
    auto *q = G_PARAM_SPEC_INT (p);
    return g_param_spec_int (name, nick, blurb, q->minimum, q->maximum, q->default_value,
        flags);
  }
  if (G_IS_PARAM_SPEC_FLOAT (p)) {
    auto *q = G_PARAM_SPEC_FLOAT (p);
    return g_param_spec_float (name, nick, blurb, q->minimum, q->maximum, q->default_value,
        flags);
  }
  if (G_IS_PARAM_SPEC_DOUBLE (p)) {
    auto *q = G_PARAM_SPEC_DOUBLE (p);
    return g_param_spec_double (name, nick, blurb, q->minimum, q->maximum, q->default_value,
        flags);
  }
  if (G_IS_PARAM_SPEC_BOOLEAN (p))
    return g_param_spec_boolean (name, nick, blurb, G_PARAM_SPEC_BOOLEAN (p)->default_value,
        flags);
  if (G_IS_PARAM_SPEC_ENUM (p))
    return g_param_spec_enum (name, nick, blurb, p->value_type,
        G_PARAM_SPEC_ENUM (p)->default_value, flags);
  if (G_IS_PARAM_SPEC_FLAGS (p))
    return g_param_spec_flags (name, nick, blurb, p->value_type,
        G_PARAM_SPEC_FLAGS (p)->default_value, flags);
  g_assert_not_reached ();
  return nullptr;
}

static void
gst_vg_landing_detector_class_init (GstVgLandingDetectorClass * klass)
{
  auto *gobject_class = G_OBJECT_CLASS (klass);
  auto *element_class = GST_ELEMENT_CLASS (klass);

  gobject_class->set_property = gst_vg_landing_detector_set_property;
  gobject_class->get_property = gst_vg_landing_detector_get_property;

  /* Each proxy is a copy of the stage's own pspec. */
  for (guint i = 0; i < G_N_ELEMENTS (kProxies); ++i) {
    GstElementFactory *factory = gst_element_factory_find (kStages[kProxies[i].stage]);
    g_assert (factory != nullptr);
    GType type = gst_element_factory_get_element_type (factory);
    if (type == G_TYPE_INVALID) {
      /* Not loaded yet: loading the feature gives the type. */
      auto *loaded = GST_ELEMENT_FACTORY (gst_plugin_feature_load (GST_PLUGIN_FEATURE (factory)));
      type = gst_element_factory_get_element_type (loaded);
      gst_object_unref (loaded);
    }
    gst_object_unref (factory);
    auto *stage_class = static_cast<GObjectClass *> (g_type_class_ref (type));
    GParamSpec *target = g_object_class_find_property (stage_class, kProxies[i].property);
    g_assert (target != nullptr);
    g_object_class_install_property (gobject_class, i + 1,
        copy_pspec (target));
    g_type_class_unref (stage_class);
  }

  gst_element_class_add_static_pad_template (element_class, &sink_template);
  gst_element_class_add_static_pad_template (element_class, &src_template);
  gst_element_class_set_static_metadata (element_class, "vguide landing detector",
      "Filter/Analyzer/Video",
      "Finds the landing patterns: vgbinarize ! vgellipsefinder ! vgsegmentfinder ! "
      "vglinejoiner ! vgpatternmatcher in one bin", "vguide");
}

static void
gst_vg_landing_detector_init (GstVgLandingDetector * self)
{
  for (int i = 0; i < kNStages; ++i) {
    self->stages[i] = gst_element_factory_make (kStages[i], nullptr);
    g_assert (self->stages[i] != nullptr);
    gst_bin_add (GST_BIN (self), self->stages[i]);
    if (i > 0)
      gst_element_link (self->stages[i - 1], self->stages[i]);
  }

  GstPad *sink = gst_element_get_static_pad (self->stages[0], "sink");
  GstPad *src = gst_element_get_static_pad (self->stages[kNStages - 1], "src");
  gst_element_add_pad (GST_ELEMENT (self), gst_ghost_pad_new_from_template ("sink", sink,
          gst_static_pad_template_get (&sink_template)));
  gst_element_add_pad (GST_ELEMENT (self), gst_ghost_pad_new_from_template ("src", src,
          gst_static_pad_template_get (&src_template)));
  gst_object_unref (sink);
  gst_object_unref (src);
}
