#include <gtest/gtest.h>

#include "molten/core/error.h"

using molten::FileLocation;
using molten::InputError;

TEST(InputError, FormatsFileLineColumnAndQuotedText) {
  const InputError e(FileLocation{"grid.csv", 12, 7}, "not a number", "abc");
  EXPECT_STREQ(e.what(), "grid.csv:12:7: not a number (got 'abc')");
}

TEST(InputError, OmitsUnknownParts) {
  EXPECT_STREQ(InputError(FileLocation{"f.csv", 0, 0}, "empty file").what(), "f.csv: empty file");
  EXPECT_STREQ(InputError(FileLocation{"f.csv", 3, 0}, "bad").what(), "f.csv:3: bad");
}

TEST(InputError, QuotedTextStaysOnOneLineAndIsShortened) {
  const std::string longText(100, 'x');
  const std::string message = InputError(FileLocation{"f", 1, 1}, "bad", longText + "\n").what();
  EXPECT_EQ(message.find('\n'), std::string::npos);
  EXPECT_NE(message.find("..."), std::string::npos);
  EXPECT_LT(message.size(), 80u);
}
