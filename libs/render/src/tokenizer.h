#pragma once
// pbrt-v4 scene tokens: quoted strings, brackets, numbers and bare words, '#' comments to the end
// of the line. Every token remembers its file, line and column for error messages.

#include <memory>
#include <optional>
#include <string>

#include "molten/core/error.h"

namespace molten::render {

struct Token {
  std::string text;  // without quotes; escapes resolved
  FileLocation where;
  bool quoted = false;
  bool is(const char* s) const { return !quoted && text == s; }
};

class Tokenizer {
 public:
  // `fileName` is what error messages show; `contents` is the whole file.
  Tokenizer(std::string contents, std::string fileName);
  std::optional<Token> next();
  const std::string& fileName() const { return fileName_; }

 private:
  FileLocation here() const;
  std::string contents_;
  std::string fileName_;
  std::size_t pos_ = 0;
  std::int64_t line_ = 1;
  std::size_t lineStart_ = 0;
};

}  // namespace molten::render
