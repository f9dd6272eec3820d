#pragma once
// Errors that say where they came from: file, line and column, what is wrong, and the text at fault.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace molten {

struct FileLocation {
  std::string file;
  std::int64_t line = 0;    // 1-based; 0 when the error concerns the whole file
  std::int64_t column = 0;  // 1-based; 0 when unknown

  std::string str() const;  // "file:line:column", omitting what is unknown
};

// A bad input: the user can fix it. Tools exit with code 2 and print what().
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message);
  InputError(const FileLocation& where, std::string_view what, std::string_view got = {});

  const FileLocation& where() const { return where_; }

 private:
  FileLocation where_;
};

// A wrong command line. Tools exit with code 1 and point to --help.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Shortens text quoted in an error message to something that fits on one line.
std::string quoteForMessage(std::string_view text, std::size_t maxLength = 40);

}  // namespace molten
