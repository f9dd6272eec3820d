#pragma once
// A small streaming JSON writer for the tools' statistics files: objects and arrays laid out
// one member per line (indented two spaces a level) or on one line, strings escaped, doubles with
// the digits the caller asks for, and non-finite numbers written as null.

#include <cstdint>
#include <ostream>
#include <string_view>
#include <vector>

namespace molten {

class JsonWriter {
 public:
  enum class Layout { Lines, OneLine };
  enum class Notation { Fixed, General };  // printf's %f and %g

  explicit JsonWriter(std::ostream& out) : out_(out) {}

  // The top-level value ends with a newline once its container is closed.
  JsonWriter& beginObject(Layout layout = Layout::Lines);
  JsonWriter& endObject();
  JsonWriter& beginArray(Layout layout = Layout::Lines);
  JsonWriter& endArray();
  // The name of the next value inside an object.
  JsonWriter& key(std::string_view name);

  JsonWriter& value(std::string_view text);
  JsonWriter& value(const char* text) { return value(std::string_view(text)); }
  JsonWriter& value(bool b);
  JsonWriter& value(int n) { return value(std::int64_t(n)); }
  JsonWriter& value(std::int64_t n);
  JsonWriter& value(std::uint64_t n);
  // `digits`: after the point (Fixed) or significant (General).
  JsonWriter& value(double x, Notation notation = Notation::General, int digits = 17);

 private:
  struct Level {
    Layout layout;
    char close;
    int members = 0;
  };
  void beforeValue();
  JsonWriter& begin(char open, char close, Layout layout);
  JsonWriter& end(char close);

  std::ostream& out_;
  std::vector<Level> levels_;
  bool afterKey_ = false;
};

}  // namespace molten
