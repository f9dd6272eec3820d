#include "molten/core/error.h"

namespace molten {

std::string FileLocation::str() const {
  std::string s = file;
  if (line > 0) {
    s += ":" + std::to_string(line);
    if (column > 0) s += ":" + std::to_string(column);
  }
  return s;
}

namespace {
std::string formatMessage(const FileLocation& where, std::string_view what, std::string_view got) {
  std::string s = where.str();
  if (!s.empty()) s += ": ";
  s += what;
  if (!got.empty()) s += " (got '" + quoteForMessage(got) + "')";
  return s;
}
}  // namespace

InputError::InputError(const std::string& message) : std::runtime_error(message) {}

InputError::InputError(const FileLocation& where, std::string_view what, std::string_view got)
    : std::runtime_error(formatMessage(where, what, got)), where_(where) {}

std::string quoteForMessage(std::string_view text, std::size_t maxLength) {
  std::string s;
  for (char c : text.substr(0, maxLength)) {
    if (c == '\n' || c == '\r' || c == '\t') s += ' ';
    else s += c;
  }
  if (text.size() > maxLength) s += "...";
  return s;
}

}  // namespace molten
