#include "property_value.h"

namespace vguide {

namespace {

std::string enum_nicks(GType type) {
  auto* klass = static_cast<GEnumClass*>(g_type_class_ref(type));
  std::string nicks;
  for (guint i = 0; i < klass->n_values; ++i) {
    nicks += (i ? ", " : "") + std::string(klass->values[i].value_nick) + " (" +
             std::to_string(klass->values[i].value) + ")";
  }
  g_type_class_unref(klass);
  return nicks;
}

std::string flags_nicks(GType type) {
  auto* klass = static_cast<GFlagsClass*>(g_type_class_ref(type));
  std::string nicks;
  for (guint i = 0; i < klass->n_values; ++i) {
    nicks += (i ? ", " : "") + std::string(klass->values[i].value_nick);
  }
  g_type_class_unref(klass);
  return nicks;
}

template <typename Spec>
std::string range(const char* kind, GParamSpec* property) {
  auto* spec = reinterpret_cast<Spec*>(property);
  return std::string(kind) + " from " + std::to_string(spec->minimum) + " to " +
         std::to_string(spec->maximum);
}

}  // namespace

std::string describe_allowed_values(GParamSpec* property) {
  const GType type = G_PARAM_SPEC_VALUE_TYPE(property);
  if (G_IS_PARAM_SPEC_INT(property)) return range<GParamSpecInt>("an integer", property);
  if (G_IS_PARAM_SPEC_UINT(property)) return range<GParamSpecUInt>("an integer", property);
  if (G_IS_PARAM_SPEC_INT64(property)) return range<GParamSpecInt64>("an integer", property);
  if (G_IS_PARAM_SPEC_UINT64(property)) return range<GParamSpecUInt64>("an integer", property);
  if (G_IS_PARAM_SPEC_LONG(property)) return range<GParamSpecLong>("an integer", property);
  if (G_IS_PARAM_SPEC_ULONG(property)) return range<GParamSpecULong>("an integer", property);
  if (G_IS_PARAM_SPEC_FLOAT(property)) return range<GParamSpecFloat>("a number", property);
  if (G_IS_PARAM_SPEC_DOUBLE(property)) return range<GParamSpecDouble>("a number", property);
  if (G_IS_PARAM_SPEC_BOOLEAN(property)) return "true or false";
  if (G_TYPE_IS_ENUM(type)) return "one of: " + enum_nicks(type);
  if (G_TYPE_IS_FLAGS(type)) return "flags joined with '+', from: " + flags_nicks(type);
  if (type == GST_TYPE_FRACTION) return "a fraction such as 30/1";
  if (type == GST_TYPE_CAPS) return "caps such as video/x-raw,format=GRAY8";
  return std::string("a value of type ") + g_type_name(type);
}

std::string value_from_text(GParamSpec* property, const std::string& text, Value& value) {
  const GType type = G_PARAM_SPEC_VALUE_TYPE(property);
  g_value_init(value.get(), type);
  if (type == G_TYPE_STRING) {
    // Taken as written: gst_value_deserialize would unquote and unescape.
    g_value_set_string(value.get(), text.c_str());
    return {};
  }
  const bool text_form_exists = G_TYPE_IS_ENUM(type) || G_TYPE_IS_FLAGS(type) ||
                                G_TYPE_IS_FUNDAMENTAL(type) || type == GST_TYPE_FRACTION ||
                                type == GST_TYPE_CAPS || type == GST_TYPE_STRUCTURE;
  if (!text_form_exists) {
    return std::string("property '") + property->name + "' holds a " + g_type_name(type) +
           ", which cannot be written as text";
  }
  if (text.empty() || !gst_value_deserialize(value.get(), text.c_str())) {
    return "'" + text + "' is not a valid value for '" + property->name + "': expected " +
           describe_allowed_values(property);
  }
  // g_param_value_validate clamps a value that does not fit and says so.
  Value checked(type);
  g_value_copy(value.get(), checked.get());
  if (g_param_value_validate(property, checked.get())) {
    return "'" + text + "' is out of range for '" + property->name + "': expected " +
           describe_allowed_values(property);
  }
  return {};
}

}  // namespace vguide
