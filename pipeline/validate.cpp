#include "validate.h"

#include "gst_ptr.h"
#include "property_value.h"
#include "yaml_loader.h"

#include <algorithm>
#include <map>
#include <tuple>

namespace vguide {

namespace {

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string join(const std::vector<std::string>& items) {
  std::string joined;
  for (const auto& item : items) joined += (joined.empty() ? "" : ", ") + item;
  return joined;
}

using ClassPtr = std::unique_ptr<GObjectClass, GTypeClassUnref>;

ClassPtr element_class(GstElementFactory* factory) {
  auto* loaded = GST_ELEMENT_FACTORY(gst_plugin_feature_load(GST_PLUGIN_FEATURE(factory)));
  if (!loaded) return nullptr;
  const GType type = gst_element_factory_get_element_type(loaded);
  gst_object_unref(loaded);
  if (type == G_TYPE_INVALID) return nullptr;
  return ClassPtr(static_cast<GObjectClass*>(g_type_class_ref(type)));
}

bool is_settable(GParamSpec* property) {
  return (property->flags & G_PARAM_WRITABLE) && !(property->flags & G_PARAM_CONSTRUCT_ONLY) &&
         g_strcmp0(property->name, "name") != 0 && g_strcmp0(property->name, "parent") != 0;
}

// Whether a pad name as written in a link ("src", "sink_0", "sink_%u")
// belongs to a pad template ("src", "sink_%u").
bool pad_matches_template(const std::string& pad, const std::string& name_template) {
  if (pad == name_template) return true;
  const auto percent = name_template.find('%');
  return percent != std::string::npos && pad.size() > percent &&
         pad.compare(0, percent, name_template, 0, percent) == 0;
}

// What one end of a link can carry: a caps per matching pad template.
struct LinkEnd {
  std::vector<CapsPtr> caps;
  std::vector<std::string> pad_names;  // all templates of that direction, for messages
};

class Validator {
 public:
  explicit Validator(const PipelineDescription& description) : description_(description) {}

  std::vector<Diagnostic> run() {
    if (description_.launch) {
      check_launch();
      return std::move(problems_);
    }
    for (const auto& element : description_.elements) check_element(element);
    for (const auto& link : description_.links) check_link(link);
    return std::move(problems_);
  }

 private:
  void report(const Location& where, std::string message) {
    problems_.push_back({where, std::move(message)});
  }

  void check_launch() {
    ParseContextPtr context(gst_parse_context_new());
    GError* raw_error = nullptr;
    ElementPtr parsed = adopt(gst_parse_launch_full(description_.launch->c_str(), context.get(),
                                                     GST_PARSE_FLAG_FATAL_ERRORS, &raw_error));
    ErrorPtr error(raw_error);
    if (error) report(description_.launch_where, std::string("launch: ") + error->message);
  }

  GstElementFactory* factory_of(const ElementDescription& element) {
    auto found = factories_.find(element.factory);
    if (found != factories_.end()) return found->second.get();
    FactoryPtr factory(gst_element_factory_find(element.factory.c_str()));
    return factories_.emplace(element.factory, std::move(factory)).first->second.get();
  }

  void check_element(const ElementDescription& element) {
    GstElementFactory* factory = factory_of(element);
    if (!factory) {
      const auto close = closest_factory_names(element.factory);
      report(element.where, "no element '" + element.factory + "'" +
                                (close.empty() ? std::string("; see gst-inspect-1.0 for what is installed")
                                               : "; did you mean " + join(close) + "?"));
      return;
    }
    ClassPtr klass = element_class(factory);
    if (!klass) {
      report(element.where, "the plugin of '" + element.factory + "' does not load");
      return;
    }
    for (const auto& setting : element.properties) {
      GParamSpec* property = g_object_class_find_property(klass.get(), setting.name.c_str());
      if (!property || !is_settable(property)) {
        const std::string why = property ? "cannot be set on " : "is not a property of ";
        report(setting.key_where, "'" + setting.name + "' " + why + element.factory +
                                      "; its properties are: " + join(writable_properties(factory)));
        continue;
      }
      Value value;
      const std::string problem = value_from_text(property, setting.value, value);
      if (!problem.empty()) report(setting.where, problem);
      if (element.factory == "capsfilter" && setting.name == "caps" && problem.empty()) {
        capsfilter_caps_[element.name] =
            CapsPtr(gst_caps_copy(static_cast<const GstCaps*>(g_value_get_boxed(value.get()))));
      }
    }
  }

  // The caps each pad template of `direction` (restricted to `pad` if named)
  // can carry; a capsfilter carries its caps property.
  LinkEnd link_end(const ElementDescription& element, GstPadDirection direction,
                   const std::string& pad) {
    LinkEnd end;
    GstElementFactory* factory = factory_of(element);
    for (const GList* item = gst_element_factory_get_static_pad_templates(factory); item;
         item = item->next) {
      auto* pad_template = static_cast<GstStaticPadTemplate*>(item->data);
      if (pad_template->direction != direction) continue;
      end.pad_names.push_back(pad_template->name_template);
      if (!pad.empty() && !pad_matches_template(pad, pad_template->name_template)) continue;
      auto filter = capsfilter_caps_.find(element.name);
      end.caps.push_back(filter != capsfilter_caps_.end()
                             ? CapsPtr(gst_caps_ref(filter->second.get()))
                             : CapsPtr(gst_static_pad_template_get_caps(pad_template)));
    }
    return end;
  }

  void check_link(const LinkDescription& link) {
    const ElementDescription* from = description_.find(link.from);
    const ElementDescription* to = description_.find(link.to);
    for (const auto& [name, found] : {std::pair{link.from, from}, std::pair{link.to, to}}) {
      if (!found) report(link.where, "no element named '" + name + "'" + known_names_hint(name));
    }
    if (!from || !to || !factory_of(*from) || !factory_of(*to)) return;

    const LinkEnd out = link_end(*from, GST_PAD_SRC, link.from_pad);
    const LinkEnd in = link_end(*to, GST_PAD_SINK, link.to_pad);
    if (!check_end(link, *from, out, link.from_pad, "output") ||
        !check_end(link, *to, in, link.to_pad, "input")) {
      return;
    }
    if (out.caps.empty() || in.caps.empty()) return;  // an element without templates: unknown
    for (const auto& source_caps : out.caps) {
      for (const auto& sink_caps : in.caps) {
        if (gst_caps_can_intersect(source_caps.get(), sink_caps.get())) return;
      }
    }
    report(link.where, "cannot link " + from->name + " (" + from->factory + ") to " + to->name +
                           " (" + to->factory + "): " + from->name + " produces " +
                           caps_text(out) + " but " + to->name + " accepts " + caps_text(in));
  }

  bool check_end(const LinkDescription& link, const ElementDescription& element, const LinkEnd& end,
                 const std::string& pad, const char* what) {
    if (end.pad_names.empty()) {
      // No templates at all: nothing to check; no templates of this
      // direction while the other has some: the element has no such side.
      const bool has_templates = gst_element_factory_get_num_pad_templates(factory_of(element)) > 0;
      if (has_templates) {
        report(link.where, element.name + " (" + element.factory + ") has no " + what + " pads");
        return false;
      }
      return true;
    }
    if (!pad.empty() && end.caps.empty()) {
      report(link.where, element.name + " (" + element.factory + ") has no " + what + " pad '" +
                             pad + "'; its " + what + " pads are: " + join(end.pad_names));
      return false;
    }
    return true;
  }

  static std::string caps_text(const LinkEnd& end) {
    std::string text;
    for (const auto& caps : end.caps) {
      std::string one = take_string(gst_caps_to_string(caps.get()));
      if (one.size() > 80) one = one.substr(0, 77) + "...";
      text += (text.empty() ? "" : " or ") + one;
    }
    return text;
  }

  std::string known_names_hint(const std::string& name) const {
    std::vector<std::pair<size_t, std::string>> scored;
    for (const auto& element : description_.elements) {
      scored.emplace_back(edit_distance(name, element.name), element.name);
    }
    std::sort(scored.begin(), scored.end());
    std::vector<std::string> names;
    for (const auto& [distance, known] : scored) {
      if (names.size() < 3) names.push_back(known);
    }
    return names.empty() ? "" : "; the closest names are: " + join(names);
  }

  const PipelineDescription& description_;
  std::vector<Diagnostic> problems_;
  std::map<std::string, FactoryPtr> factories_;
  std::map<std::string, CapsPtr> capsfilter_caps_;
};

}  // namespace

std::vector<std::string> closest_factory_names(const std::string& name) {
  GList* features = gst_registry_get_feature_list(gst_registry_get(), GST_TYPE_ELEMENT_FACTORY);
  std::vector<std::pair<size_t, std::string>> scored;
  for (GList* item = features; item; item = item->next) {
    const std::string candidate = gst_plugin_feature_get_name(GST_PLUGIN_FEATURE(item->data));
    scored.emplace_back(edit_distance(name, candidate), candidate);
  }
  gst_plugin_feature_list_free(features);
  std::sort(scored.begin(), scored.end());
  // Beyond about a third of the name, a "suggestion" is just another word.
  const size_t limit = std::max<size_t>(2, name.size() / 3);
  std::vector<std::string> closest;
  for (const auto& [distance, candidate] : scored) {
    if (distance > limit || closest.size() == 3) break;
    closest.push_back(candidate);
  }
  return closest;
}

std::vector<std::string> writable_properties(GstElementFactory* factory) {
  std::vector<std::string> names;
  ClassPtr klass = element_class(factory);
  if (!klass) return names;
  guint count = 0;
  GParamSpec** properties = g_object_class_list_properties(klass.get(), &count);
  for (guint i = 0; i < count; ++i) {
    if (is_settable(properties[i])) names.push_back(properties[i]->name);
  }
  g_free(properties);
  return names;
}

std::vector<Diagnostic> validate(const PipelineDescription& description) {
  return Validator(description).run();
}

CheckedDescription load_and_validate(const std::string& path, const Variables& variables,
                                     const std::vector<std::string>& overrides) {
  LoadResult loaded = load_pipeline_file(path, variables);
  CheckedDescription checked{std::move(loaded.description), std::move(loaded.problems)};
  const bool syntax_error = !checked.problems.empty() && checked.description.elements.empty() &&
                            !checked.description.launch;
  if (syntax_error) return checked;
  for (auto& problem : apply_overrides(checked.description, overrides)) {
    checked.problems.push_back(std::move(problem));
  }
  for (auto& problem : validate(checked.description)) checked.problems.push_back(std::move(problem));
  std::stable_sort(checked.problems.begin(), checked.problems.end(),
                   [](const Diagnostic& a, const Diagnostic& b) {
                     return std::tie(a.where.line, a.where.column) < std::tie(b.where.line, b.where.column);
                   });
  return checked;
}

}  // namespace vguide
