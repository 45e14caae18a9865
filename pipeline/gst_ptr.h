// Owning pointers for what GStreamer and GLib hand out, so that no error path
// can miss an unref.
#pragma once

#include <gst/gst.h>

#include <memory>
#include <string>

namespace vguide {

struct GstObjectUnref {
  void operator()(gpointer object) const { gst_object_unref(object); }
};
struct GstCapsUnref {
  void operator()(GstCaps* caps) const { gst_caps_unref(caps); }
};
struct GstMessageUnref {
  void operator()(GstMessage* message) const { gst_message_unref(message); }
};
struct GErrorFree {
  void operator()(GError* error) const { g_error_free(error); }
};
struct GFree {
  void operator()(gpointer memory) const { g_free(memory); }
};
struct GTypeClassUnref {
  void operator()(gpointer klass) const { g_type_class_unref(klass); }
};
struct GstParseContextFree {
  void operator()(GstParseContext* context) const { gst_parse_context_free(context); }
};
struct GstIteratorFree {
  void operator()(GstIterator* iterator) const { gst_iterator_free(iterator); }
};

using ElementPtr = std::unique_ptr<GstElement, GstObjectUnref>;
using PadPtr = std::unique_ptr<GstPad, GstObjectUnref>;
using BusPtr = std::unique_ptr<GstBus, GstObjectUnref>;
using FactoryPtr = std::unique_ptr<GstElementFactory, GstObjectUnref>;
using CapsPtr = std::unique_ptr<GstCaps, GstCapsUnref>;
using MessagePtr = std::unique_ptr<GstMessage, GstMessageUnref>;
using ErrorPtr = std::unique_ptr<GError, GErrorFree>;
using CharPtr = std::unique_ptr<gchar, GFree>;
using ParseContextPtr = std::unique_ptr<GstParseContext, GstParseContextFree>;
using IteratorPtr = std::unique_ptr<GstIterator, GstIteratorFree>;

// Takes ownership of a newly made element, which GStreamer hands out with a
// floating reference.
inline ElementPtr adopt(GstElement* element) {
  return ElementPtr(element ? GST_ELEMENT(gst_object_ref_sink(element)) : nullptr);
}

// A GValue that unsets itself.
class Value {
 public:
  Value() = default;
  explicit Value(GType type) { g_value_init(&value_, type); }
  Value(const Value&) = delete;
  Value& operator=(const Value&) = delete;
  ~Value() {
    if (G_IS_VALUE(&value_)) g_value_unset(&value_);
  }
  GValue* get() { return &value_; }
  const GValue* get() const { return &value_; }

 private:
  GValue value_ = G_VALUE_INIT;
};

// The text GLib returns as a newly allocated string, as std::string.
inline std::string take_string(gchar* text) {
  CharPtr owned(text);
  return owned ? std::string(owned.get()) : std::string();
}

}  // namespace vguide
