#include "tokenizer.h"

namespace molten::render {

Tokenizer::Tokenizer(std::string contents, std::string fileName)
    : contents_(std::move(contents)), fileName_(std::move(fileName)) {}

FileLocation Tokenizer::here() const {
  return {fileName_, line_, std::int64_t(pos_ - lineStart_) + 1};
}

std::optional<Token> Tokenizer::next() {
  const std::size_t n = contents_.size();
  while (pos_ < n) {
    const char c = contents_[pos_];
    if (c == '\n') {
      ++pos_;
      ++line_;
      lineStart_ = pos_;
    } else if (c == ' ' || c == '\t' || c == '\r') {
      ++pos_;
    } else if (c == '#') {
      while (pos_ < n && contents_[pos_] != '\n') ++pos_;
    } else {
      break;
    }
  }
  if (pos_ >= n) return std::nullopt;

  Token token;
  token.where = here();
  const char c = contents_[pos_];
  if (c == '"') {
    token.quoted = true;
    ++pos_;
    while (true) {
      if (pos_ >= n || contents_[pos_] == '\n')
        throw InputError(token.where, "unterminated string", contents_.substr(pos_ - 1, 20));
      char ch = contents_[pos_++];
      if (ch == '"') break;
      if (ch == '\\' && pos_ < n) {
        ch = contents_[pos_++];
        switch (ch) {
          case 'n':
            ch = '\n';
            break;
          case 't':
            ch = '\t';
            break;
          case 'b':
            ch = '\b';
            break;
          case 'f':
            ch = '\f';
            break;
          case 'r':
            ch = '\r';
            break;
          default:
            break;  // \\ \" \' stand for themselves
        }
      }
      token.text += ch;
    }
  } else if (c == '[' || c == ']') {
    token.text = c;
    ++pos_;
  } else {
    const std::size_t start = pos_;
    while (pos_ < n) {
      const char ch = contents_[pos_];
      if (ch == ' ' || ch == '\t' || ch == '\r' || ch == '\n' || ch == '"' || ch == '[' ||
          ch == ']' || ch == '#')
        break;
      ++pos_;
    }
    token.text = contents_.substr(start, pos_ - start);
  }
  return token;
}

}  // namespace molten::render
