#include "csv_fields.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <type_traits>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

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
        return fail(field.column,
                    "a quoted field is not closed on its line (fields may not span lines)");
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
  if (last > 0) std::memcpy(bigger.get(), bytes.get(), last);
  bytes = std::move(bigger);
  capacity = n;
}

ChunkReader::ChunkReader(const std::filesystem::path& path, std::uint64_t dataOffset)
    : path_(path.string()),
      fd_(::open(path.c_str(), O_RDONLY | O_CLOEXEC)),
      dataOffset_(dataOffset) {
  struct stat st {};
  if (fd_ < 0 || ::fstat(fd_, &st) != 0) {
    const int error = errno;
    if (fd_ >= 0) ::close(fd_);
    throw InputError(path_ + ": cannot open: " + std::strerror(error));
  }
  size_ = std::max<std::uint64_t>(std::uint64_t(st.st_size), dataOffset);
  next_ = dataOffset;
}

ChunkReader::~ChunkReader() { ::close(fd_); }

bool ChunkReader::next(Range& range) {
  if (next_ >= size_) return false;
  range = {next_, std::min<std::uint64_t>(next_ + kChunkBytes, size_)};
  next_ = range.end;
  return true;
}

std::size_t ChunkReader::readAt(std::uint64_t at, std::size_t n, TextBuffer& chunk) const {
  chunk.reserve(chunk.last + n);
  std::size_t got = 0;
  while (got < n) {
    const ssize_t r = ::pread(fd_, chunk.bytes.get() + chunk.last + got, n - got, off_t(at + got));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw InputError(path_ + ": cannot read: " + std::strerror(errno));
    if (r == 0) break;
    got += std::size_t(r);
  }
  chunk.last += got;
  return got;
}

void ChunkReader::read(const Range& range, TextBuffer& chunk) const {
  // From the byte before the range, which says whether a line starts at its first byte.
  const std::uint64_t from = range.begin > dataOffset_ ? range.begin - 1 : range.begin;
  chunk.first = chunk.last = 0;
  readAt(from, std::size_t(range.end - from), chunk);
  const std::size_t endIndex = std::size_t(range.end - from);  // index of range.end
  if (from < range.begin) {
    const void* nl = std::memchr(chunk.bytes.get(), '\n', endIndex - 1);
    if (!nl) {  // a line from an earlier range runs through this one
      chunk.last = 0;
      return;
    }
    chunk.first = std::size_t(static_cast<const char*>(nl) - chunk.bytes.get()) + 1;
  }
  // The last line runs to the first newline at or after the range's last byte.
  std::size_t scan = endIndex - 1;
  while (true) {
    const void* nl = std::memchr(chunk.bytes.get() + scan, '\n', chunk.last - scan);
    if (nl) {
      chunk.last = std::size_t(static_cast<const char*>(nl) - chunk.bytes.get()) + 1;
      return;
    }
    scan = chunk.last;
    if (readAt(from + chunk.last, 64u << 10, chunk) == 0) return;  // the end of the file
  }
}

}  // namespace molten::csv
