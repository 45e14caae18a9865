#include "build.h"

#include "property_value.h"

#include <map>
#include <set>

namespace vguide {

namespace {

// A link made when the upstream element adds its pad (decodebin, demuxers).
struct DelayedLink {
  GstElement* to;  // owned by the pipeline, which outlives the signal
  std::string from_pad;
  std::string to_pad;
  bool video_pads_only;
  bool linked = false;
};

bool is_video_pad(GstPad* pad) {
  CapsPtr caps(gst_pad_get_current_caps(pad));
  if (!caps) caps.reset(gst_pad_query_caps(pad, nullptr));
  if (!caps || gst_caps_is_empty(caps.get()) || gst_caps_is_any(caps.get())) return false;
  const gchar* media = gst_structure_get_name(gst_caps_get_structure(caps.get(), 0));
  return g_str_has_prefix(media, "video/");
}

void on_pad_added(GstElement* from, GstPad* pad, gpointer data) {
  auto* link = static_cast<DelayedLink*>(data);
  if (GST_PAD_DIRECTION(pad) != GST_PAD_SRC) return;
  if (!link->from_pad.empty() && link->from_pad != GST_PAD_NAME(pad)) return;
  if (link->video_pads_only) {
    // Audio, subtitles and any second video stream stay unlinked on purpose.
    if (link->linked || !is_video_pad(pad)) return;
    if (!gst_element_link_pads(from, GST_PAD_NAME(pad), link->to,
                               link->to_pad.empty() ? nullptr : link->to_pad.c_str())) {
      GST_ELEMENT_ERROR(from, CORE, NEGOTIATION,
                        ("cannot link the video stream of %s to %s", GST_ELEMENT_NAME(from),
                         GST_ELEMENT_NAME(link->to)),
                        (nullptr));
      return;
    }
    link->linked = true;
    return;
  }
  // As gst-launch does: a pad that does not fit (an audio pad offered to a
  // video element) is left for the next one.
  if (gst_element_link_pads(from, GST_PAD_NAME(pad), link->to,
                            link->to_pad.empty() ? nullptr : link->to_pad.c_str())) {
    link->linked = true;
  }
}

bool has_sometimes_source_pads(GstElement* element) {
  GstElementClass* klass = GST_ELEMENT_GET_CLASS(element);
  for (GList* item = gst_element_class_get_pad_template_list(klass); item; item = item->next) {
    auto* pad_template = static_cast<GstPadTemplate*>(item->data);
    if (GST_PAD_TEMPLATE_DIRECTION(pad_template) == GST_PAD_SRC &&
        GST_PAD_TEMPLATE_PRESENCE(pad_template) == GST_PAD_SOMETIMES) {
      return true;
    }
  }
  return false;
}

void delay_link(GstElement* from, GstElement* to, const LinkDescription& description,
                bool video_pads_only) {
  auto* link = new DelayedLink{to, description.from_pad, description.to_pad, video_pads_only};
  g_signal_connect_data(from, "pad-added", G_CALLBACK(on_pad_added), link,
                        [](gpointer data, GClosure*) { delete static_cast<DelayedLink*>(data); },
                        GConnectFlags(0));
}

std::string set_properties(GstElement* element, const ElementDescription& description) {
  for (const auto& setting : description.properties) {
    GParamSpec* property =
        g_object_class_find_property(G_OBJECT_GET_CLASS(element), setting.name.c_str());
    if (!property) return description.name + ": no property '" + setting.name + "'";
    Value value;
    const std::string problem = value_from_text(property, setting.value, value);
    if (!problem.empty()) return description.name + ": " + problem;
    g_object_set_property(G_OBJECT(element), setting.name.c_str(), value.get());
  }
  return {};
}

// Wraps what gst_parse_launch returned in a pipeline when it is not one.
ElementPtr as_pipeline(ElementPtr element) {
  if (GST_IS_PIPELINE(element.get())) return element;
  ElementPtr pipeline = adopt(gst_pipeline_new(nullptr));
  gst_bin_add(GST_BIN(pipeline.get()), element.get());
  return pipeline;
}

}  // namespace

BuildResult parse_launch(const std::string& launch) {
  BuildResult result;
  ParseContextPtr context(gst_parse_context_new());
  GError* raw_error = nullptr;
  ElementPtr parsed = adopt(gst_parse_launch_full(launch.c_str(), context.get(),
                                                   GST_PARSE_FLAG_FATAL_ERRORS, &raw_error));
  ErrorPtr error(raw_error);
  if (error || !parsed) {
    result.error = error ? error->message : "the launch string gave no pipeline";
    return result;
  }
  result.pipeline = as_pipeline(std::move(parsed));
  return result;
}

BuildResult build_pipeline(const PipelineDescription& description) {
  if (description.launch) return parse_launch(*description.launch);
  BuildResult result;
  ElementPtr pipeline = adopt(gst_pipeline_new(nullptr));
  std::map<std::string, GstElement*> elements;  // owned by the pipeline
  for (const auto& element_description : description.elements) {
    GstElement* element = gst_element_factory_make(element_description.factory.c_str(),
                                                   element_description.name.c_str());
    if (!element) {
      result.error = "cannot create " + element_description.factory;
      return result;
    }
    gst_bin_add(GST_BIN(pipeline.get()), element);
    result.error = set_properties(element, element_description);
    if (!result.error.empty()) return result;
    elements[element_description.name] = element;
  }
  for (const auto& link : description.links) {
    GstElement* from = elements.at(link.from);
    GstElement* to = elements.at(link.to);
    const bool video_only = description.find(link.from)->link_video_pads_only;
    if (video_only) {
      delay_link(from, to, link, true);
      continue;
    }
    const char* from_pad = link.from_pad.empty() ? nullptr : link.from_pad.c_str();
    const char* to_pad = link.to_pad.empty() ? nullptr : link.to_pad.c_str();
    if (gst_element_link_pads(from, from_pad, to, to_pad)) continue;
    if (has_sometimes_source_pads(from)) {
      delay_link(from, to, link, false);
      continue;
    }
    result.error = "cannot link " + link.from + (from_pad ? "." + link.from_pad : "") + " to " +
                   link.to + (to_pad ? "." + link.to_pad : "");
    return result;
  }
  result.pipeline = std::move(pipeline);
  return result;
}

// --- printing ---------------------------------------------------------------

namespace {

std::string quoted_if_needed(const std::string& value) {
  const bool plain = !value.empty() && value.find_first_not_of(
                                           "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                           "0123456789_-+./:%") == std::string::npos;
  if (plain) return value;
  std::string quoted = "\"";
  for (char c : value) {
    if (c == '"' || c == '\\') quoted += '\\';
    quoted += c;
  }
  return quoted + "\"";
}

class LaunchPrinter {
 public:
  explicit LaunchPrinter(const PipelineDescription& description) : description_(description) {
    for (size_t i = 0; i < description.links.size(); ++i) {
      incoming_[description.links[i].to].push_back(i);
    }
    // A link continues a chain ("a ! b") when it names no pads and is the
    // only way into its target; every other link is written by name.
    for (size_t i = 0; i < description.links.size(); ++i) {
      const auto& link = description.links[i];
      if (!link.from_pad.empty() || !link.to_pad.empty()) continue;
      if (incoming_[link.to].size() != 1 || next_.count(link.from)) continue;
      next_[link.from] = i;
      chained_.insert(i);
    }
    for (size_t i = 0; i < description.links.size(); ++i) {
      if (chained_.count(i)) continue;
      needs_name_.insert(description.links[i].from);
      needs_name_.insert(description.links[i].to);
    }
  }

  std::string print() {
    std::string text;
    for (const auto& element : description_.elements) {
      if (printed_.count(element.name) || is_chain_target(element.name)) continue;
      text += (text.empty() ? "" : "  ") + print_chain(element.name);
    }
    // What is left: links between elements already written, and cycles.
    for (size_t i = 0; i < description_.links.size(); ++i) {
      if (chained_.count(i) || written_links_.count(i)) continue;
      const auto& link = description_.links[i];
      text += "  " + link.from + "." + link.from_pad + " ! " + link.to + "." + link.to_pad;
    }
    return text;
  }

 private:
  bool is_chain_target(const std::string& name) const {
    for (size_t i : chained_) {
      if (description_.links[i].to == name) return true;
    }
    return false;
  }

  std::string print_chain(const std::string& head) {
    std::string text;
    // A chain fed by one named link is written after it: "t. ! queue ! ...".
    const auto in = incoming_.find(head);
    if (in != incoming_.end() && in->second.size() == 1 && description_.links[in->second[0]].to_pad.empty()) {
      const auto& link = description_.links[in->second[0]];
      text += link.from + "." + link.from_pad + " ! ";
      written_links_.insert(in->second[0]);
    }
    std::string name = head;
    while (true) {
      const ElementDescription& element = *description_.find(name);
      printed_.insert(name);
      const bool chained_in = is_chain_target(name);
      auto next = next_.find(name);
      const bool chained_out = next != next_.end();
      // gst-launch takes caps between two '!' only unquoted, so caps with
      // spaces or quotes are written as a capsfilter.
      const bool bare_caps = chained_in && chained_out && element.is_caps_shorthand &&
                             element.properties.size() == 1 && !needs_name(element) &&
                             element.properties[0].value.find_first_of(" \t\"'!") == std::string::npos;
      text += bare_caps ? element.properties[0].value : print_element(element);
      if (!chained_out) return text;
      name = description_.links[next->second].to;
      if (printed_.count(name)) return text;  // a cycle; its last link is written by name
      text += " ! ";
    }
  }

  bool needs_name(const ElementDescription& element) const {
    return element.named_by_user || needs_name_.count(element.name);
  }

  std::string print_element(const ElementDescription& element) const {
    std::string text = element.factory;
    if (needs_name(element)) text += " name=" + quoted_if_needed(element.name);
    for (const auto& setting : element.properties) {
      text += " " + setting.name + "=" + quoted_if_needed(setting.value);
    }
    return text;
  }

  const PipelineDescription& description_;
  std::map<std::string, std::vector<size_t>> incoming_;
  std::map<std::string, size_t> next_;
  std::set<size_t> chained_;
  std::set<std::string> needs_name_;
  std::set<std::string> printed_;
  std::set<size_t> written_links_;
};

}  // namespace

std::string to_launch_string(const PipelineDescription& description) {
  if (description.launch) return *description.launch;
  return LaunchPrinter(description).print();
}

}  // namespace vguide
