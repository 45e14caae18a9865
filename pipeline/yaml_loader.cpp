#include "yaml_loader.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

namespace vguide {

namespace {

std::string trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  const auto last = text.find_last_not_of(" \t");
  return text.substr(first, last - first + 1);
}

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

bool has_key(const YAML::Node& map, const char* key) { return map.IsMap() && map[key]; }

// A chain link between two elements of the description, by index, made while
// loading; converted to names once every element has one.
struct IndexLink {
  size_t from;
  size_t to;
};

class Loader {
 public:
  Loader(std::string file, const Variables& variables) : variables_(variables) {
    result_.description.file = std::move(file);
  }

  LoadResult load(const std::string& text) {
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::ParserException& error) {
      report(at(error.mark), "YAML syntax error: " + error.msg);
      return std::move(result_);
    }
    load_top_level(root);
    name_elements();
    return std::move(result_);
  }

 private:
  Location at(const YAML::Mark& mark) const {
    return {result_.description.file, mark.line + 1, mark.column + 1};
  }
  Location at(const YAML::Node& node) const { return at(node.Mark()); }
  void report(const Location& where, std::string message) {
    result_.problems.push_back({where, std::move(message)});
  }

  // The text of a scalar with its variables substituted; nullopt (with a
  // problem reported) when the node is not a scalar or a variable is unset.
  std::optional<std::string> text_of(const YAML::Node& node, const std::string& what) {
    if (!node.IsScalar()) {
      report(at(node), what + " must be a single value, not a " + kind_of(node));
      return std::nullopt;
    }
    Substitution substituted = substitute_variables(node.Scalar(), variables_);
    if (!substituted.error.empty()) {
      report(at(node), substituted.error);
      return std::nullopt;
    }
    return substituted.text;
  }

  static std::string kind_of(const YAML::Node& node) {
    switch (node.Type()) {
      case YAML::NodeType::Map: return "map";
      case YAML::NodeType::Sequence: return "list";
      case YAML::NodeType::Scalar: return "value";
      default: return "empty value";
    }
  }

  void check_keys(const YAML::Node& map, const std::set<std::string>& allowed,
                  const std::string& what) {
    for (const auto& entry : map) {
      const std::string key = entry.first.Scalar();
      if (!allowed.count(key)) {
        std::string list;
        for (const auto& name : allowed) list += (list.empty() ? "" : ", ") + name;
        report(at(entry.first), "unknown key '" + key + "' in " + what + "; expected one of: " + list);
      }
    }
  }

  void load_top_level(const YAML::Node& root) {
    if (root.IsNull()) {
      report({result_.description.file}, "the file is empty; expected pipeline:, links: or launch:");
      return;
    }
    if (!root.IsMap()) {
      report(at(root), "the top level must be a map with pipeline:, elements:, links: or launch:, not a " +
                           kind_of(root));
      return;
    }
    check_keys(root, {"description", "source", "pipeline", "elements", "links", "launch"},
               "the top level");

    if (const YAML::Node launch = root["launch"]) {
      for (const char* other : {"source", "pipeline", "elements", "links"}) {
        if (root[other]) report(at(root[other]), std::string("launch: stands alone; remove ") + other + ":");
      }
      if (auto text = text_of(launch, "launch")) {
        result_.description.launch = *text;
        result_.description.launch_where = at(launch);
      }
      return;
    }
    if (!root["pipeline"] && !root["links"]) {
      report(at(root), "expected pipeline: (a chain of elements) or elements: with links:");
    }

    std::optional<size_t> tail;
    if (const YAML::Node source = root["source"]) {
      if (!root["pipeline"]) report(at(source), "source: feeds the pipeline: chain, which is missing");
      tail = load_source(source);
    }
    if (const YAML::Node chain = root["pipeline"]) load_chain(chain, tail, "pipeline");
    if (const YAML::Node elements = root["elements"]) {
      if (!elements.IsSequence()) {
        report(at(elements), "elements: must be a list of element entries, not a " + kind_of(elements));
      } else {
        for (const auto& entry : elements) load_entry(entry, std::nullopt);
      }
    }
    if (const YAML::Node links = root["links"]) load_links(links);
  }

  // --- elements -----------------------------------------------------------

  size_t add_element(const std::string& factory, const Location& where) {
    ElementDescription element;
    element.factory = factory;
    element.where = where;
    result_.description.elements.push_back(std::move(element));
    return result_.description.elements.size() - 1;
  }
  ElementDescription& element(size_t index) { return result_.description.elements[index]; }

  void set_name(size_t index, const std::string& name, const Location& where) {
    if (name.empty() || name.find_first_of(". \t!") != std::string::npos) {
      report(where, "element name '" + name + "' must be non-empty without dots, spaces or '!'");
      return;
    }
    if (!user_names_.insert(name).second) {
      report(where, "the name '" + name + "' is used by another element");
      return;
    }
    element(index).name = name;
    element(index).named_by_user = true;
  }

  void add_property(size_t index, const std::string& name, const std::string& value,
                    const Location& key_where, const Location& value_where) {
    element(index).properties.push_back({name, value, value_where, key_where});
  }

  size_t add_caps_filter(const std::string& caps, const Location& where) {
    const size_t filter = add_element("capsfilter", where);
    element(filter).is_caps_shorthand = true;
    add_property(filter, "caps", caps, where, where);
    return filter;
  }

  void link(std::optional<size_t> from, size_t to) {
    if (from) index_links_.push_back({*from, to});
  }

  // A list of entries, each linked to the one before; `upstream` feeds the
  // first. Returns the last element (nullopt if the chain ends in a tee).
  std::optional<size_t> load_chain(const YAML::Node& chain, std::optional<size_t> upstream,
                                   const std::string& what) {
    if (!chain.IsSequence() || chain.size() == 0) {
      report(at(chain), what + ": must be a non-empty list of elements, not a " +
                            (chain.IsSequence() ? std::string("empty list") : kind_of(chain)));
      return std::nullopt;
    }
    bool after_tee = false;
    for (const auto& entry : chain) {
      if (after_tee) {
        report(at(entry), "nothing can follow a tee in a chain; put it in one of the tee's branches");
        return std::nullopt;
      }
      after_tee = has_key(entry, "tee");
      upstream = load_entry(entry, upstream);
    }
    return after_tee ? std::nullopt : upstream;
  }

  // One entry of a chain: "factory", {element: ...} or {tee: ...}.
  // Returns the element that the next entry links from.
  std::optional<size_t> load_entry(const YAML::Node& entry, std::optional<size_t> upstream) {
    if (entry.IsScalar()) {
      auto factory = text_of(entry, "an element");
      if (!factory) return upstream;
      const size_t index = add_element(*factory, at(entry));
      link(upstream, index);
      return index;
    }
    if (has_key(entry, "tee")) {
      if (entry.size() != 1) report(at(entry), "a tee entry holds only tee: {name:, branches:}");
      load_tee(entry["tee"], upstream);
      return std::nullopt;
    }
    if (has_key(entry, "element")) return load_element_map(entry, upstream);
    report(at(entry), "an element entry is a factory name or a map with element: (or tee:), not a " +
                          kind_of(entry));
    return upstream;
  }

  std::optional<size_t> load_element_map(const YAML::Node& map, std::optional<size_t> upstream) {
    check_keys(map, {"element", "name", "properties", "caps"}, "an element entry");
    auto factory = text_of(map["element"], "element");
    if (!factory) return upstream;
    const size_t index = add_element(*factory, at(map["element"]));
    if (const YAML::Node name = map["name"]) {
      if (auto text = text_of(name, "name")) set_name(index, *text, at(name));
    }
    if (const YAML::Node properties = map["properties"]) load_properties(index, properties);
    link(upstream, index);
    if (const YAML::Node caps = map["caps"]) {
      if (auto text = text_of(caps, "caps")) {
        const size_t filter = add_caps_filter(*text, at(caps));
        link(index, filter);
        return filter;
      }
    }
    return index;
  }

  void load_properties(size_t index, const YAML::Node& properties) {
    if (properties.IsNull()) return;
    if (!properties.IsMap()) {
      report(at(properties), "properties: must be a map of NAME: VALUE, not a " + kind_of(properties));
      return;
    }
    for (const auto& entry : properties) {
      const std::string name = entry.first.Scalar();
      if (name == "name") {
        report(at(entry.first), "set the element's name with name: beside element:, not as a property");
        continue;
      }
      if (auto value = text_of(entry.second, "property '" + name + "'")) {
        add_property(index, name, *value, at(entry.first), at(entry.second));
      }
    }
  }

  // tee: {name: t, properties: {...}, branches: {NAME: [chain] | {when:, pipeline:}}}
  void load_tee(const YAML::Node& tee, std::optional<size_t> upstream) {
    const size_t index = add_element("tee", at(tee));
    link(upstream, index);
    if (tee.IsNull()) {
      report(at(tee), "a tee needs branches:");
      return;
    }
    if (!tee.IsMap()) {
      report(at(tee), "tee: must be a map with name: and branches:, not a " + kind_of(tee));
      return;
    }
    check_keys(tee, {"name", "properties", "branches"}, "a tee");
    std::string tee_name = "tee";
    if (const YAML::Node name = tee["name"]) {
      if (auto text = text_of(name, "name")) {
        set_name(index, *text, at(name));
        tee_name = *text;
      }
    }
    if (const YAML::Node properties = tee["properties"]) load_properties(index, properties);
    const YAML::Node branches = tee["branches"];
    if (!branches || !branches.IsMap() || branches.size() == 0) {
      report(at(branches ? branches : tee), "a tee needs branches: a map of NAME: [elements...]");
      return;
    }
    for (const auto& entry : branches) load_branch(index, tee_name, entry.first, entry.second);
  }

  void load_branch(size_t tee, const std::string& tee_name, const YAML::Node& key,
                   const YAML::Node& branch) {
    const std::string branch_name = key.Scalar();
    YAML::Node chain = branch;
    if (branch.IsMap()) {
      check_keys(branch, {"when", "pipeline"}, "a branch");
      if (const YAML::Node when = branch["when"]) {
        auto condition = text_of(when, "when");
        if (!condition) return;
        if (!is_true(*condition)) return;  // the branch is switched off
      }
      chain = branch["pipeline"];
      if (!chain) {
        report(at(branch), "branch '" + branch_name + "' needs pipeline: [elements...]");
        return;
      }
    }
    // Each branch gets its own queue so that one slow branch does not stall
    // the others (a tee pushes to all branches from one thread).
    std::optional<size_t> head = tee;
    const bool starts_with_queue =
        chain.IsSequence() && chain.size() > 0 &&
        ((chain[0].IsScalar() && chain[0].Scalar() == "queue") ||
         (has_key(chain[0], "element") && chain[0]["element"].IsScalar() &&
          chain[0]["element"].Scalar() == "queue"));
    if (!starts_with_queue) {
      const size_t queue = add_element("queue", at(key));
      set_name(queue, tee_name + "_" + branch_name, at(key));
      link(tee, queue);
      head = queue;
    }
    load_chain(chain, head, "branch '" + branch_name + "'");
  }

  // A `when:` value: false when empty, or false/no/off/0 in any case.
  static bool is_true(const std::string& condition) {
    const std::string value = lower(trim(condition));
    return !(value.empty() || value == "false" || value == "no" || value == "off" || value == "0");
  }

  // --- source shorthand ---------------------------------------------------

  std::optional<size_t> load_source(const YAML::Node& source) {
    if (source.IsScalar()) {
      auto path = text_of(source, "source");
      if (!path) return std::nullopt;
      if (path->find('%') != std::string::npos) return add_images_source(*path, source, YAML::Node());
      if (path->rfind("/dev/video", 0) == 0) return add_camera_source(*path, source);
      return add_file_source(*path, source);
    }
    if (!source.IsMap()) {
      report(at(source), "source: must be a path or a map with file:, camera:, images: or test:");
      return std::nullopt;
    }
    check_keys(source, {"file", "camera", "images", "test", "framerate", "start-index"}, "source:");
    int kinds = 0;
    for (const char* kind : {"file", "camera", "images", "test"}) kinds += source[kind] ? 1 : 0;
    if (kinds != 1) {
      report(at(source), "source: needs exactly one of file:, camera:, images: or test:");
      return std::nullopt;
    }
    for (const char* option : {"framerate", "start-index"}) {
      if (source[option] && !source["images"]) {
        report(at(source[option]), std::string(option) + ": applies only to an images: source");
      }
    }
    if (const YAML::Node file = source["file"]) {
      auto path = text_of(file, "file");
      if (!path) return std::nullopt;
      return add_file_source(*path, file);
    }
    if (const YAML::Node camera = source["camera"]) {
      auto device = text_of(camera, "camera");
      if (!device) return std::nullopt;
      return add_camera_source(*device, camera);
    }
    if (const YAML::Node images = source["images"]) {
      auto pattern = text_of(images, "images");
      return pattern ? add_images_source(*pattern, images, source) : std::nullopt;
    }
    return add_test_source(source["test"]);
  }

  // filesrc ! decodebin; decodebin's audio pads are left unlinked.
  size_t add_file_source(const std::string& path, const YAML::Node& node) {
    const size_t file = add_element("filesrc", at(node));
    add_property(file, "location", path, at(node), at(node));
    const size_t decoder = add_element("decodebin", at(node));
    element(decoder).link_video_pads_only = true;
    link(file, decoder);
    return decoder;
  }

  size_t add_camera_source(const std::string& device, const YAML::Node& node) {
    const size_t camera = add_element("v4l2src", at(node));
    add_property(camera, "device", device, at(node), at(node));
    return camera;
  }

  // multifilesrc ! pngdec|jpegdec, the decoder chosen by the extension.
  std::optional<size_t> add_images_source(const std::string& pattern, const YAML::Node& node,
                                          const YAML::Node& options) {
    const std::string extension = lower(pattern.substr(std::min(pattern.size(), pattern.rfind('.'))));
    std::string media_type;
    std::string decoder_factory;
    if (extension == ".png") {
      media_type = "image/png";
      decoder_factory = "pngdec";
    } else if (extension == ".jpg" || extension == ".jpeg") {
      media_type = "image/jpeg";
      decoder_factory = "jpegdec";
    } else {
      report(at(node), "cannot tell the image format of '" + pattern +
                           "': use .png, .jpg or .jpeg, or write the elements yourself");
      return std::nullopt;
    }
    std::string framerate = "30/1";
    if (options && options["framerate"]) {
      if (auto text = text_of(options["framerate"], "framerate")) framerate = *text;
    }
    const size_t files = add_element("multifilesrc", at(node));
    add_property(files, "location", pattern, at(node), at(node));
    if (options && options["start-index"]) {
      if (auto text = text_of(options["start-index"], "start-index")) {
        const Location where = at(options["start-index"]);
        add_property(files, "start-index", *text, where, where);
      }
    }
    add_property(files, "caps", media_type + ",framerate=" + framerate, at(node), at(node));
    const size_t decoder = add_element(decoder_factory, at(node));
    link(files, decoder);
    return decoder;
  }

  // videotestsrc with its properties; width, height and framerate become caps.
  size_t add_test_source(const YAML::Node& test) {
    const size_t source = add_element("videotestsrc", at(test));
    if (test.IsNull()) return source;
    if (!test.IsMap()) {
      report(at(test), "test: must be a map of videotestsrc properties (and width, height, framerate)");
      return source;
    }
    std::string caps;
    for (const auto& entry : test) {
      const std::string key = entry.first.Scalar();
      auto value = text_of(entry.second, key);
      if (!value) continue;
      if (key == "width" || key == "height" || key == "framerate") {
        const std::string type = key == "framerate" ? "(fraction)" : "(int)";
        caps += "," + key + "=" + type + *value;
      } else {
        add_property(source, key, *value, at(entry.first), at(entry.second));
      }
    }
    if (caps.empty()) return source;
    const size_t filter = add_caps_filter("video/x-raw" + caps, at(test));
    link(source, filter);
    return filter;
  }

  // --- links --------------------------------------------------------------

  // "A.pad -> B.pad" or "A -> B".
  void load_links(const YAML::Node& links) {
    if (!links.IsSequence()) {
      report(at(links), "links: must be a list of 'A.pad -> B.pad' strings, not a " + kind_of(links));
      return;
    }
    for (const auto& entry : links) {
      auto text = text_of(entry, "a link");
      if (!text) continue;
      const auto arrow = text->find("->");
      if (arrow == std::string::npos) {
        report(at(entry), "a link is written 'A -> B' or 'A.pad -> B.pad', not '" + *text + "'");
        continue;
      }
      LinkDescription link;
      link.where = at(entry);
      split_end(trim(text->substr(0, arrow)), link.from, link.from_pad);
      split_end(trim(text->substr(arrow + 2)), link.to, link.to_pad);
      if (link.from.empty() || link.to.empty()) {
        report(at(entry), "a link needs an element name on both sides of '->'");
        continue;
      }
      result_.description.links.push_back(std::move(link));
    }
  }

  static void split_end(const std::string& end, std::string& name, std::string& pad) {
    const auto dot = end.find('.');
    name = end.substr(0, dot);
    pad = dot == std::string::npos ? "" : end.substr(dot + 1);
  }

  // Unnamed elements get FACTORY + a number, skipping the user's names, then
  // chain links are written by name in front of the explicit links.
  void name_elements() {
    std::map<std::string, int> next_number;
    for (auto& element : result_.description.elements) {
      if (!element.name.empty()) continue;
      std::string name;
      do {
        name = element.factory + std::to_string(next_number[element.factory]++);
      } while (user_names_.count(name));
      element.name = name;
    }
    std::vector<LinkDescription> links;
    for (const auto& link : index_links_) {
      const auto& from = element(link.from);
      const auto& to = element(link.to);
      links.push_back({from.name, "", to.name, "", to.where});
    }
    links.insert(links.end(), result_.description.links.begin(), result_.description.links.end());
    result_.description.links = std::move(links);
  }

  const Variables& variables_;
  LoadResult result_;
  std::vector<IndexLink> index_links_;
  std::set<std::string> user_names_;
};

}  // namespace

LoadResult load_pipeline_text(const std::string& text, const std::string& file,
                              const Variables& variables) {
  return Loader(file, variables).load(text);
}

LoadResult load_pipeline_file(const std::string& path, const Variables& variables) {
  std::ifstream in(path);
  if (!in) {
    LoadResult result;
    result.description.file = path;
    Diagnostic unreadable;
    unreadable.where.file = path;
    unreadable.message = "cannot read the file";
    result.problems.push_back(unreadable);
    return result;
  }
  std::stringstream text;
  text << in.rdbuf();
  return load_pipeline_text(text.str(), path, variables);
}

}  // namespace vguide
