// Text -> a property's value, by the property's own GParamSpec type, the way
// gst_util_set_object_arg does it, but with a message when it does not fit.
#pragma once

#include "gst_ptr.h"

#include <string>

namespace vguide {

// Fills `value` (initialised here to the property's type) from `text`.
// Returns an empty string on success, else why the text does not fit:
// an unknown enum nick, a number out of range, caps that do not parse...
std::string value_from_text(GParamSpec* property, const std::string& text, Value& value);

// "an integer from 0 to 100", "one of: ball, snow, ..." for messages.
std::string describe_allowed_values(GParamSpec* property);

}  // namespace vguide
