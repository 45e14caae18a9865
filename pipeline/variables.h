// ${NAME} and ${NAME:-default} in YAML values.
#pragma once

#include <map>
#include <optional>
#include <string>

namespace vguide {

struct Variables {
  std::map<std::string, std::string> values;  // from --var NAME=VALUE
  bool use_environment = true;                // looked at after `values`

  std::optional<std::string> lookup(const std::string& name) const;
};

struct Substitution {
  std::string text;
  std::string error;  // empty when every variable was resolved
};

// Replaces every ${NAME} and ${NAME:-default}. The default is used only when
// NAME is unset: unlike the shell, a variable set to "" stays empty, so that
// `--var video=` can switch a recording off. ${NAME} with NAME unset is an
// error. "$$" stands for a literal "$". Defaults cannot hold variables.
Substitution substitute_variables(const std::string& text, const Variables& variables);

}  // namespace vguide
