#include "variables.h"

#include <cctype>
#include <cstdlib>

namespace vguide {

std::optional<std::string> Variables::lookup(const std::string& name) const {
  if (auto found = values.find(name); found != values.end()) return found->second;
  if (use_environment) {
    if (const char* value = std::getenv(name.c_str())) return std::string(value);
  }
  return std::nullopt;
}

namespace {

bool is_name_start(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool is_name_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

}  // namespace

Substitution substitute_variables(const std::string& text, const Variables& variables) {
  Substitution result;
  size_t i = 0;
  while (i < text.size()) {
    if (text.compare(i, 2, "$$") == 0) {
      result.text += '$';
      i += 2;
      continue;
    }
    if (text.compare(i, 2, "${") != 0) {
      result.text += text[i++];
      continue;
    }
    const size_t close = text.find('}', i);
    if (close == std::string::npos) {
      result.error = "unterminated variable reference '" + text.substr(i) + "'";
      return result;
    }
    const std::string inside = text.substr(i + 2, close - i - 2);
    size_t name_end = 0;
    while (name_end < inside.size() && is_name_char(inside[name_end])) ++name_end;
    const std::string name = inside.substr(0, name_end);
    const std::string rest = inside.substr(name_end);
    if (name.empty() || !is_name_start(name[0]) || (!rest.empty() && rest.compare(0, 2, ":-") != 0)) {
      result.error = "bad variable reference '${" + inside + "}': expected ${NAME} or ${NAME:-default}";
      return result;
    }
    const std::optional<std::string> value = variables.lookup(name);
    if (!rest.empty()) {
      result.text += value ? *value : rest.substr(2);
    } else if (value) {
      result.text += *value;
    } else {
      result.error = "variable '" + name + "' is not set (use --var " + name +
                     "=VALUE, set it in the environment, or write ${" + name + ":-default})";
      return result;
    }
    i = close + 1;
  }
  return result;
}

}  // namespace vguide
