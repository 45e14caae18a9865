// vglandingdetector: the five landing stages in one bin,
//   vgbinarize ! vgellipsefinder ! vgsegmentfinder ! vglinejoiner ! vgpatternmatcher
// with the properties one usually tunes proxied from the stage that owns them
// (same name, range, default and blurb). `device` picks the stages'
// variants: the CPU ones (cpu), the CUDA twins
// (vgcudabinarize, vgcudaellipsefinder, vgcudasegmentfinder, vgcudalinejoiner, vgcudapatternmatcher) (cuda), or those when a device
// answers (auto): every stage has its CUDA twin. `pipelined` puts a queue
// between every two stages, so each runs in a thread of its own.
#include "elements.h"
#include "gstvganalyzer.h"

#ifdef VGUIDE_HAVE_CUDA
#include "cuda_binarize.h"
#include <gst/cuda/gstcudaloader.h>
#endif

#include <string>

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
  {1, "min-radius"}, {1, "max-radius"}, {1, "small-ring-radius"},
  {2, "scope"}, {2, "frame-hough"}, {2, "share-decision"},
  {4, "patterns"}, {4, "min-score"},
};

typedef enum {
  GST_VG_DEVICE_CPU = 0,
  GST_VG_DEVICE_CUDA = 1,
  GST_VG_DEVICE_AUTO = 2,
} GstVgDevice;

static GType
gst_vg_device_get_type (void)
{
  static GType type = 0;
  static const GEnumValue values[] = {
    {GST_VG_DEVICE_CPU, "The CPU stages (OpenCV)", "cpu"},
    {GST_VG_DEVICE_CUDA, "The CUDA twins of the five stages (vgcudabinarize, vgcudaellipsefinder, vgcudasegmentfinder, vgcudalinejoiner, vgcudapatternmatcher); an error at "
          "start without a CUDA device or a CUDA build", "cuda"},
    {GST_VG_DEVICE_AUTO, "CUDA when a device answers, else the CPU; the log says which", "auto"},
    {0, nullptr, nullptr},
  };
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, g_enum_register_static ("GstVgDevice", values));
  return type;
}

struct _GstVgLandingDetector {
  GstBin parent;

  GstElement *stages[kNStages];  /* owned by the bin */
  /* A queue between stage i and i + 1 when pipelined (owned by the bin
   * then), else null. */
  GstElement *queues[kNStages - 1];
  GstVgDevice device;            /* under the object lock */
  gboolean pipelined;            /* under the object lock */
};

/* The device and pipelined properties' ids, after the proxies'. */
#define PROP_DEVICE (G_N_ELEMENTS (kProxies) + 1)
#define PROP_PIPELINED (G_N_ELEMENTS (kProxies) + 2)

/* Frames a queue between two stages holds when pipelined: enough to keep
 * the next stage's thread fed, few enough that a frame's detections are not
 * held back long. */
constexpr guint kPipelineQueueFrames = 2;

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
  if (prop_id == PROP_DEVICE) {
    GST_OBJECT_LOCK (self);
    self->device = GstVgDevice (g_value_get_enum (value));
    GST_OBJECT_UNLOCK (self);
    return;
  }
  if (prop_id == PROP_PIPELINED) {
    GST_OBJECT_LOCK (self);
    self->pipelined = g_value_get_boolean (value);
    GST_OBJECT_UNLOCK (self);
    return;
  }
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
  if (prop_id == PROP_DEVICE) {
    GST_OBJECT_LOCK (self);
    g_value_set_enum (value, self->device);
    GST_OBJECT_UNLOCK (self);
    return;
  }
  if (prop_id == PROP_PIPELINED) {
    GST_OBJECT_LOCK (self);
    g_value_set_boolean (value, self->pipelined);
    GST_OBJECT_UNLOCK (self);
    return;
  }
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

/* Replaces stage `index` by `factory`'s element, with every property the two
 * share carried over (the stage's own, not GstObject's or GstBaseTransform's).
 * Only in the NULL state. */
static bool
swap_stage (GstVgLandingDetector * self, int index, const char *factory)
{
  GstElement *old = self->stages[index];
  GstElement *fresh = gst_element_factory_make (factory, nullptr);
  if (!fresh) return false;
  guint n = 0;
  GParamSpec **specs = g_object_class_list_properties (G_OBJECT_GET_CLASS (old), &n);
  for (guint i = 0; i < n; ++i) {
    GParamSpec *p = specs[i];
    if (!g_type_is_a (p->owner_type, GST_TYPE_VG_ANALYZER) || p->owner_type == GST_TYPE_VG_ANALYZER
        || !(p->flags & G_PARAM_READABLE) || !(p->flags & G_PARAM_WRITABLE))
      continue;
    GParamSpec *q = g_object_class_find_property (G_OBJECT_GET_CLASS (fresh), p->name);
    if (!q || q->value_type != p->value_type || !(q->flags & G_PARAM_WRITABLE)) continue;
    GValue v = G_VALUE_INIT;
    g_value_init (&v, p->value_type);
    g_object_get_property (G_OBJECT (old), p->name, &v);
    if (!g_param_value_validate (q, &v))  /* in the new one's range too */
      g_object_set_property (G_OBJECT (fresh), p->name, &v);
    g_value_unset (&v);
  }
  g_free (specs);

  GstElement *before = index > 0 ? self->stages[index - 1] : nullptr;
  GstElement *after = index + 1 < kNStages ? self->stages[index + 1] : nullptr;
  GstPad *ghost = gst_element_get_static_pad (GST_ELEMENT (self), index == 0 ? "sink" : "src");
  const bool ghosted = index == 0 || index == kNStages - 1;
  if (before) gst_element_unlink (before, old);
  if (after) gst_element_unlink (old, after);
  if (ghosted) gst_ghost_pad_set_target (GST_GHOST_PAD (ghost), nullptr);
  gst_bin_remove (GST_BIN (self), old);
  gst_bin_add (GST_BIN (self), fresh);
  if (before) gst_element_link (before, fresh);
  if (after) gst_element_link (fresh, after);
  if (ghosted) {
    GstPad *target = gst_element_get_static_pad (fresh, index == 0 ? "sink" : "src");
    gst_ghost_pad_set_target (GST_GHOST_PAD (ghost), target);
    gst_object_unref (target);
  }
  if (ghost) gst_object_unref (ghost);
  self->stages[index] = fresh;
  return true;
}

/* Puts a queue between every two stages (`on`), or links them directly.
 * Only in the NULL state. False when a queue cannot be made or linked. */
static bool
set_queues (GstVgLandingDetector * self, bool on)
{
  for (int i = 0; i + 1 < kNStages; ++i) {
    GstElement *a = self->stages[i], *b = self->stages[i + 1];
    if ((self->queues[i] != nullptr) == on)
      continue;
    if (on) {
      GstElement *q = gst_element_factory_make ("queue", nullptr);
      if (!q)
        return false;
      /* Bounded by frames alone: a 4K frame is larger than queue's
       * default byte bound, and nothing is ever dropped. */
      g_object_set (q, "max-size-buffers", kPipelineQueueFrames, "max-size-bytes", 0u, "max-size-time",
          guint64 (0), nullptr);
      gst_element_unlink (a, b);
      gst_bin_add (GST_BIN (self), q);
      self->queues[i] = q;
      if (!gst_element_link_many (a, q, b, nullptr))
        return false;
    } else {
      gst_element_unlink_many (a, self->queues[i], b, nullptr);
      gst_bin_remove (GST_BIN (self), self->queues[i]);
      self->queues[i] = nullptr;
      if (!gst_element_link (a, b))
        return false;
    }
  }
  return true;
}

/* The stages that have a CUDA twin: their index, CPU and CUDA factories. */
struct Twin {
  int stage;
  const char *cpu, *cuda;
};
static const Twin kTwins[] = {
  {0, "vgbinarize", "vgcudabinarize"},
  {1, "vgellipsefinder", "vgcudaellipsefinder"},
  {2, "vgsegmentfinder", "vgcudasegmentfinder"},
  {3, "vglinejoiner", "vgcudalinejoiner"},
  {4, "vgpatternmatcher", "vgcudapatternmatcher"},
};

/* Whether `device` asks for the CUDA twins; false with `why` set when it
 * asks for them and they cannot be had. */
static bool
use_cuda (GstVgLandingDetector * self, GstVgDevice device, bool & cuda, std::string & why)
{
#ifdef VGUIDE_HAVE_CUDA
  std::string problem = vg::cuda::device_problem ();
  if (problem.empty () && !gst_cuda_load_library ())
    problem = "libcuda could not be loaded: use vgbinarize or device=cpu";
#else
  const std::string problem = "this vguide was built without CUDA (no nvcc, or -Dcuda=disabled): use device=cpu";
#endif
  cuda = false;
  switch (device) {
    case GST_VG_DEVICE_CPU:
      return true;
    case GST_VG_DEVICE_CUDA:
      if (!problem.empty ()) {
        why = problem;
        return false;
      }
      cuda = true;
      return true;
    case GST_VG_DEVICE_AUTO:
      cuda = problem.empty ();
      if (cuda)
        GST_INFO_OBJECT (self, "device=auto: a CUDA device answers, using the CUDA twins (vgcudabinarize, vgcudaellipsefinder, vgcudasegmentfinder, vgcudalinejoiner, vgcudapatternmatcher)");
      else
        GST_INFO_OBJECT (self, "device=auto: %s; using the CPU stages", problem.c_str ());
      return true;
  }
  return true;
}

static GstStateChangeReturn
gst_vg_landing_detector_change_state (GstElement * element, GstStateChange transition)
{
  auto *self = GST_VG_LANDING_DETECTOR (element);
  if (transition == GST_STATE_CHANGE_NULL_TO_READY) {
    GST_OBJECT_LOCK (self);
    const GstVgDevice device = self->device;
    const bool pipelined = self->pipelined;
    GST_OBJECT_UNLOCK (self);
    std::string why;
    bool cuda = false;
    if (!use_cuda (self, device, cuda, why)) {
      GST_ELEMENT_ERROR (self, LIBRARY, INIT, ("%s: device=cuda: %s", GST_ELEMENT_NAME (self), why.c_str ()),
          (nullptr));
      return GST_STATE_CHANGE_FAILURE;
    }
    /* The stages linked directly while they are swapped; the queues after. */
    if (!set_queues (self, false)) {
      GST_ELEMENT_ERROR (self, CORE, NEGOTIATION, ("%s: the stages could not be linked", GST_ELEMENT_NAME (self)),
          (nullptr));
      return GST_STATE_CHANGE_FAILURE;
    }
    for (const Twin & twin : kTwins) {
      const char *factory = cuda ? twin.cuda : twin.cpu;
      GstElementFactory *current = gst_element_get_factory (self->stages[twin.stage]);
      if (g_strcmp0 (factory, GST_OBJECT_NAME (current)) != 0 && !swap_stage (self, twin.stage, factory)) {
        GST_ELEMENT_ERROR (self, CORE, MISSING_PLUGIN, ("%s: no element %s", GST_ELEMENT_NAME (self),
                factory), (nullptr));
        return GST_STATE_CHANGE_FAILURE;
      }
      GST_INFO_OBJECT (self, "stage %d: %s", twin.stage, factory);
    }
    if (!set_queues (self, pipelined)) {
      GST_ELEMENT_ERROR (self, CORE, MISSING_PLUGIN, ("%s: pipelined: no element queue, or it could not be "
              "linked (GStreamer's coreelements)", GST_ELEMENT_NAME (self)), (nullptr));
      return GST_STATE_CHANGE_FAILURE;
    }
    GST_INFO_OBJECT (self, "%s", pipelined ? "pipelined: a queue and a thread for each stage" : "one thread");
  }
  return GST_ELEMENT_CLASS (gst_vg_landing_detector_parent_class)->change_state (element, transition);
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

  g_object_class_install_property (gobject_class, PROP_DEVICE,
      g_param_spec_enum ("device", "Device",
          "Where the stages run: cpu, cuda (the five stages' CUDA twins, each with its part on "
          "the GPU; an error at start without a CUDA device), or auto (CUDA when a device "
          "answers, else the CPU, saying which in the log). Default cpu: the CUDA stages have "
          "not yet been checked on a GPU", gst_vg_device_get_type (), GST_VG_DEVICE_CPU,
          GParamFlags (G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY)));
  g_object_class_install_property (gobject_class, PROP_PIPELINED,
      g_param_spec_boolean ("pipelined", "Pipelined",
          "Each stage in a thread of its own, a queue of at most 2 frames between two stages, so "
          "that up to five frames are in work at once: more frames a second on a board with "
          "several cores (or a CPU and a GPU), each frame a little later. Every frame is still "
          "analysed and in order, with the same detections; a tracker's search region "
          "(vgposeestimator) reaches the first stage some frames later, and is moved on there by "
          "the target's motion. Taken at the next start (NULL to READY)",
          FALSE, GParamFlags (G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY)));
  gst_type_mark_as_plugin_api (gst_vg_device_get_type (), GstPluginAPIFlags (0));
  element_class->change_state = GST_DEBUG_FUNCPTR (gst_vg_landing_detector_change_state);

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
  self->device = GST_VG_DEVICE_CPU;
  self->pipelined = FALSE;
  for (int i = 0; i + 1 < kNStages; ++i)
    self->queues[i] = nullptr;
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
