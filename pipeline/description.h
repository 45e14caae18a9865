// The description model: what a YAML file (or a --set on the command line)
// says a pipeline is, before anything is created. A description is a flat
// list of elements and the links between them; chains, tee branches and the
// `source:` shorthand are all expanded into this form by the loader, so
// validation, building and printing each handle one shape.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace vguide {

// Where something was written. line and column are 1-based; line 0 means the
// location is a whole file or a command-line argument rather than a position.
struct Location {
  std::string file;
  int line = 0;
  int column = 0;
};

struct Diagnostic {
  Location where;
  std::string message;
};

// "FILE:LINE:COLUMN: message", or "FILE: message" without a position.
std::string format_diagnostic(const Diagnostic& diagnostic);

struct PropertySetting {
  std::string name;
  std::string value;  // text, converted by the property's own type later
  Location where;     // of the value (of the key for an unknown property)
  Location key_where;
};

struct ElementDescription {
  std::string factory;
  std::string name;  // always set once loaded: the user's or a generated one
  bool named_by_user = false;
  std::vector<PropertySetting> properties;
  Location where;
  // A capsfilter that the loader made from a `caps:` key or a source
  // shorthand; printed as a bare caps string in gst-launch syntax.
  bool is_caps_shorthand = false;
  // decodebin from a `file:` source: only its video pads are linked, audio
  // and other streams are left unlinked.
  bool link_video_pads_only = false;
};

struct LinkDescription {
  std::string from;
  std::string from_pad;  // empty: any compatible pad
  std::string to;
  std::string to_pad;    // may name a request pad template such as sink_%u
  Location where;
};

struct PipelineDescription {
  std::string file;
  std::vector<ElementDescription> elements;
  std::vector<LinkDescription> links;
  // A `launch:` file holds a gst-launch string instead of elements.
  std::optional<std::string> launch;
  Location launch_where;

  const ElementDescription* find(const std::string& name) const;
  ElementDescription* find(const std::string& name);
};

// Applies `--set NAME.PROPERTY=VALUE` overrides; problems are returned.
std::vector<Diagnostic> apply_overrides(PipelineDescription& description,
                                        const std::vector<std::string>& overrides);

}  // namespace vguide
