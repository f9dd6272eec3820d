#pragma once
// CSV text: lines split into fields (RFC 4180 double quotes), comments, delimiter detection,
// numbers in fields, and the chunk reader that hands the row parsers runs of whole lines.

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace molten::csv {

struct Field {
  std::string_view text;  // trimmed; of a quoted field the text inside, a doubled "" still doubled
  std::size_t column = 0;  // 1-based byte column where the field starts in its line
  bool quoted = false;
};

struct QuoteError {
  std::size_t column = 0;
  std::string what;
};

// Splits one line (stripped of its comment and CR) into fields. Delimiter ' ' means runs of
// blanks; any other delimiter separates fields one by one, so "a,,b" has an empty middle field.
// A field that starts with '"' runs to the closing quote ("" inside is one quote) and may hold
// delimiters; it must end on its line.
class FieldSplitter {
 public:
  FieldSplitter(std::string_view line, char delimiter) : line_(line), delimiter_(delimiter) {}

  // The next field; false at the end of the line or at a malformed quoted field (see error()).
  bool next(Field& field);
  const std::optional<QuoteError>& error() const { return error_; }

 private:
  bool fail(std::size_t column, std::string what);

  std::string_view line_;
  char delimiter_;
  std::size_t pos_ = 0;
  bool done_ = false;
  std::optional<QuoteError> error_;
};

bool isBlank(char c);
std::string_view trimBlanks(std::string_view s);
bool isBlankLine(std::string_view line);

// Strips a trailing CR and a '#' comment (outside quotes); what is left may be blank.
std::string_view stripLine(std::string_view line);

// A field's text as the file means it: quotes undone ("" -> ", and a whole field in single
// quotes unquoted, as some exporters write header names).
std::string fieldValue(const Field& field);
std::string_view withoutSingleQuotes(std::string_view s);

// The first of tab, comma, semicolon found outside quotes in the header, else ' ' (blanks).
char detectDelimiter(std::string_view header);

// Whole-field numbers: an optional '+', C syntax, nothing else. `decimalComma`: ',' is the
// decimal separator (1,5) and '.' is refused, so that "1.234,5" cannot pass as a number.
bool parseDouble(std::string_view s, bool decimalComma, double& out);
bool parseFloat(std::string_view s, bool decimalComma, float& out);

// A growable byte buffer holding text at [first, last), pooled so that its pages are faulted in
// once, not once per chunk.
struct TextBuffer {
  std::unique_ptr<char[]> bytes;
  std::size_t capacity = 0, first = 0, last = 0;

  std::string_view text() const { return {bytes.get() + first, last - first}; }
  void reserve(std::size_t n);
};

// Cuts the data of a file (from an offset) into byte ranges handed out in file order; each range
// owns the lines that start in it, and any thread may read them, so reading and parsing run in
// parallel while a serial stage only hands out ranges.
class ChunkReader {
 public:
  static constexpr std::size_t kChunkBytes = 2u << 20;  // small enough to keep memory flat

  ChunkReader(const std::filesystem::path& path, std::uint64_t dataOffset);
  ~ChunkReader();
  ChunkReader(const ChunkReader&) = delete;
  ChunkReader& operator=(const ChunkReader&) = delete;

  struct Range {
    std::uint64_t begin = 0, end = 0;
  };
  // The next range in file order; false past the end of the file.
  bool next(Range& range);

  // Reads into `chunk` the whole lines that start in `range` (none when a line spans it), the
  // last one up to its newline or the end of the file. Thread-safe.
  void read(const Range& range, TextBuffer& chunk) const;

 private:
  // Reads [at, at + n) to chunk.bytes + chunk.last; returns the bytes read (0 at the end).
  std::size_t readAt(std::uint64_t at, std::size_t n, TextBuffer& chunk) const;

  std::string path_;
  int fd_;
  std::uint64_t dataOffset_, size_, next_;
};

}  // namespace molten::csv
