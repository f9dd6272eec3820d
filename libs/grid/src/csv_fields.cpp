#include "csv_fields.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <type_traits>

#include "molten/core/error.h"

namespace molten::csv {

bool isBlank(char c) { return c == ' ' || c == '\t'; }

std::string_view trimBlanks(std::string_view s) {
  while (!s.empty() && isBlank(s.front())) s.remove_prefix(1);
  while (!s.empty() && isBlank(s.back())) s.remove_suffix(1);
  return s;
}

bool isBlankLine(std::string_view line) { return trimBlanks(line).empty(); }

std::string_view stripLine(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  bool inQuotes = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (line[i] == '"') inQuotes = !inQuotes;  // a doubled quote toggles twice
    if (line[i] == '#' && !inQuotes) return line.substr(0, i);
  }
  return line;
}

bool FieldSplitter::fail(std::size_t column, std::string what) {
  error_ = QuoteError{column, std::move(what)};
  done_ = true;
  return false;
}

bool FieldSplitter::next(Field& field) {
  if (done_) return false;
  const bool blanks = delimiter_ == ' ';
  while (pos_ < line_.size() && isBlank(line_[pos_])) ++pos_;
  if (blanks && pos_ >= line_.size()) {
    done_ = true;
    return false;
  }
  field.column = pos_ + 1;
  field.quoted = pos_ < line_.size() && line_[pos_] == '"';
  if (field.quoted) {
    std::size_t close = pos_ + 1;
    while (true) {
      close = line_.find('"', close);
      if (close == std::string_view::npos) {
        return fail(field.column, "a quoted field is not closed on its line (fields may not span lines)");
      }
      if (close + 1 < line_.size() && line_[close + 1] == '"') {
        close += 2;
        continue;
      }
      break;
    }
    field.text = line_.substr(pos_ + 1, close - pos_ - 1);
    pos_ = close + 1;
    while (pos_ < line_.size() && isBlank(line_[pos_])) ++pos_;
    if (pos_ < line_.size() && (blanks ? pos_ == close + 1 : line_[pos_] != delimiter_)) {
      return fail(pos_ + 1, "text after the closing quote of a quoted field");
    }
  } else {
    const std::size_t stop =
        blanks ? line_.find_first_of(" \t", pos_) : line_.find(delimiter_, pos_);
    const std::size_t end = std::min(stop, line_.size());
    field.text = trimBlanks(line_.substr(pos_, end - pos_));
    pos_ = end;
  }
  if (pos_ >= line_.size()) done_ = true;
  else if (!blanks) ++pos_;  // past the delimiter: an empty last field follows "a,"
  return true;
}

std::string_view withoutSingleQuotes(std::string_view s) {
  if (s.size() >= 2 && s.front() == '\'' && s.back() == '\'') s = s.substr(1, s.size() - 2);
  return s;
}

std::string fieldValue(const Field& field) {
  if (!field.quoted) return std::string(withoutSingleQuotes(field.text));
  std::string out;
  for (std::size_t i = 0; i < field.text.size(); ++i) {
    out += field.text[i];
    if (field.text[i] == '"') ++i;  // "" stands for one quote
  }
  return out;
}

char detectDelimiter(std::string_view header) {
  bool seen[3] = {false, false, false};
  bool inQuotes = false;
  for (char c : header) {
    if (c == '"') inQuotes = !inQuotes;
    if (inQuotes) continue;
    seen[0] |= c == '\t';
    seen[1] |= c == ',';
    seen[2] |= c == ';';
  }
  return seen[0] ? '\t' : seen[1] ? ',' : seen[2] ? ';' : ' ';
}

namespace {

// `s` with its decimal commas made points, in `buffer`; empty when it cannot be a number.
std::string_view pointDecimals(std::string_view s, char (&buffer)[64]) {
  if (s.size() >= sizeof buffer || s.find('.') != std::string_view::npos) return {};
  for (std::size_t i = 0; i < s.size(); ++i) buffer[i] = s[i] == ',' ? '.' : s[i];
  return {buffer, s.size()};
}

template <typename T>
bool parseWhole(std::string_view s, bool decimalComma, T& out) {
  s = withoutSingleQuotes(s);
  char buffer[64];
  if (decimalComma) s = pointDecimals(s, buffer);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  if constexpr (std::is_same_v<T, float>) {
    if (ec == std::errc::result_out_of_range) {  // subnormal or huge: let the finiteness check speak
      double d;
      if (!parseWhole(s, false, d)) return false;
      out = float(d);
      return true;
    }
  }
  return ec == std::errc() && end == s.data() + s.size() && !s.empty();
}

}  // namespace

bool parseDouble(std::string_view s, bool decimalComma, double& out) {
  return parseWhole(s, decimalComma, out);
}

bool parseFloat(std::string_view s, bool decimalComma, float& out) {
  return parseWhole(s, decimalComma, out);
}

void TextBuffer::reserve(std::size_t n) {
  if (n <= capacity) return;
  auto bigger = std::make_unique_for_overwrite<char[]>(n);
  if (size > 0) std::memcpy(bigger.get(), bytes.get(), size);
  bytes = std::move(bigger);
  capacity = n;
}

ChunkReader::ChunkReader(const std::filesystem::path& path, std::uint64_t dataOffset)
    : file_(std::fopen(path.c_str(), "rb")) {
  if (!file_) throw InputError(path.string() + ": cannot open: " + std::strerror(errno));
  std::fseek(file_, long(dataOffset), SEEK_SET);
}

ChunkReader::~ChunkReader() { std::fclose(file_); }

bool ChunkReader::next(TextBuffer& chunk) {
  chunk.size = 0;
  chunk.reserve(kChunkBytes + carry_.size());
  std::memcpy(chunk.bytes.get(), carry_.data(), carry_.size());
  chunk.size = carry_.size();
  carry_.clear();
  while (!eof_) {
    chunk.reserve(chunk.size + kChunkBytes);
    const std::size_t got = std::fread(chunk.bytes.get() + chunk.size, 1, kChunkBytes, file_);
    chunk.size += got;
    if (got < kChunkBytes) eof_ = true;
    const std::string_view text = chunk.text();
    const auto nl = text.rfind('\n');
    if (eof_ || nl == std::string_view::npos) continue;  // a line longer than a chunk: read on
    carry_.assign(text.substr(nl + 1));
    chunk.size = nl + 1;
    break;
  }
  return chunk.size > 0;
}

}  // namespace molten::csv
