#include "molten/core/json_writer.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace molten {

void JsonWriter::beforeValue() {
  if (afterKey_) {
    afterKey_ = false;
    return;
  }
  if (levels_.empty()) return;
  Level& level = levels_.back();
  if (level.members++ > 0) out_ << ',';
  if (level.layout == Layout::Lines)
    out_ << '\n' << std::string(2 * levels_.size(), ' ');
  else if (level.members > 1)
    out_ << ' ';
}

JsonWriter& JsonWriter::begin(char open, char close, Layout layout) {
  beforeValue();
  out_ << open;
  levels_.push_back({layout, close});
  return *this;
}

JsonWriter& JsonWriter::end(char close) {
  if (levels_.empty() || levels_.back().close != close || afterKey_)
    throw std::logic_error(std::string("JsonWriter: unbalanced '") + close + "'");
  const Level level = levels_.back();
  levels_.pop_back();
  if (level.layout == Layout::Lines && level.members > 0)
    out_ << '\n' << std::string(2 * levels_.size(), ' ');
  out_ << close;
  if (levels_.empty()) out_ << '\n';
  return *this;
}

JsonWriter& JsonWriter::beginObject(Layout layout) { return begin('{', '}', layout); }
JsonWriter& JsonWriter::endObject() { return end('}'); }
JsonWriter& JsonWriter::beginArray(Layout layout) { return begin('[', ']', layout); }
JsonWriter& JsonWriter::endArray() { return end(']'); }

JsonWriter& JsonWriter::key(std::string_view name) {
  if (levels_.empty() || levels_.back().close != '}' || afterKey_)
    throw std::logic_error("JsonWriter: a key outside an object");
  value(name);
  out_ << ": ";
  afterKey_ = true;
  return *this;
}

JsonWriter& JsonWriter::value(std::string_view text) {
  beforeValue();
  out_ << '"';
  for (const char c : text) {
    switch (c) {
      case '"':
        out_ << "\\\"";
        break;
      case '\\':
        out_ << "\\\\";
        break;
      case '\n':
        out_ << "\\n";
        break;
      case '\t':
        out_ << "\\t";
        break;
      case '\r':
        out_ << "\\r";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char escaped[8];
          std::snprintf(escaped, sizeof escaped, "\\u%04x", unsigned(c));
          out_ << escaped;
        } else {
          out_ << c;
        }
    }
  }
  out_ << '"';
  return *this;
}

JsonWriter& JsonWriter::value(bool b) {
  beforeValue();
  out_ << (b ? "true" : "false");
  return *this;
}

JsonWriter& JsonWriter::value(std::int64_t n) {
  beforeValue();
  out_ << n;
  return *this;
}

JsonWriter& JsonWriter::value(std::uint64_t n) {
  beforeValue();
  out_ << n;
  return *this;
}

JsonWriter& JsonWriter::value(double x, Notation notation, int digits) {
  beforeValue();
  if (!std::isfinite(x)) {
    out_ << "null";
    return *this;
  }
  const auto print = [&](char* buffer, std::size_t size) {
    return notation == Notation::Fixed ? std::snprintf(buffer, size, "%.*f", digits, x)
                                       : std::snprintf(buffer, size, "%.*g", digits, x);
  };
  // Sized first: %f of a large number has hundreds of digits.
  std::string text(std::size_t(print(nullptr, 0)), '\0');
  print(text.data(), text.size() + 1);
  out_ << text;
  return *this;
}

}  // namespace molten
