// Error messages are printable: bytes quoted from a binary file are escaped, UTF-8 is kept.
#include <gtest/gtest.h>

#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/io/obj.hpp"
#include "pose6d/io/pcd.hpp"
#include "pose6d/io/ply.hpp"
#include "test_support.hpp"

using namespace pose6d;

TEST(ErrorText, BinaryBytesAreEscapedUtf8AndNewlinesKept) {
  EXPECT_EQ(printable_text("plain text"), "plain text");
  EXPECT_EQ(printable_text("two\nlines\tand a tab"), "two\nlines\tand a tab");
  EXPECT_EQ(printable_text("\x89PNG\r\n\x1a\n"), "\\x89PNG\\x0D\n\\x1A\n");
  EXPECT_EQ(printable_text(std::string("nul \0 byte", 10)), "nul \\x00 byte");
  EXPECT_EQ(printable_text("bell \x07 del \x7f"), "bell \\x07 del \\x7F");
  EXPECT_EQ(printable_text("caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x93\xB7"), "caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x93\xB7");
  // Broken sequences: a lone continuation byte, a cut sequence, an overlong '/', a surrogate.
  EXPECT_EQ(printable_text("\x80"), "\\x80");
  EXPECT_EQ(printable_text("\xE2\x82"), "\\xE2\\x82");
  EXPECT_EQ(printable_text("\xC0\xAF"), "\\xC0\\xAF");
  EXPECT_EQ(printable_text("\xED\xA0\x80"), "\\xED\\xA0\\x80");
  // Valid UTF-8 that a terminal would act on: C1 controls (CSI, NEL), bidi overrides, separators.
  EXPECT_EQ(printable_text("\xC2\x9B" "31m"), "\\xC2\\x9B31m");
  EXPECT_EQ(printable_text("\xC2\x85"), "\\xC2\\x85");
  EXPECT_EQ(printable_text("a\xE2\x80\xAE" "b"), "a\\xE2\\x80\\xAEb");
  EXPECT_EQ(printable_text("\xE2\x81\xA6\xE2\x80\xA8"), "\\xE2\\x81\\xA6\\xE2\\x80\\xA8");
  EXPECT_EQ(printable_text("\xC2\xA0\xC2\xB0"), "\xC2\xA0\xC2\xB0");  // no-break space, degree sign
  EXPECT_EQ(std::string(FormatError("f.pcd", "bad \x89").what()), "f.pcd: bad \\x89");
  EXPECT_EQ(std::string(InvalidArgument("x \x01").what()), "x \\x01");
}

// A PNG read as a PCD: its magic bytes are quoted in the error, escaped.
TEST(ErrorText, PngReadAsPcdQuotesItsMagicEscaped) {
  const std::string png("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16);
  const std::string message = test::message_of<FormatError>([&] { io::read_pcd_from_memory(png, "depth.pcd"); });
  test::expect_contains(message, "depth.pcd: line 1: unknown header keyword '\\x89PNG' (before any DATA line)");
  for (const char c : message) EXPECT_TRUE(c == '\n' || (c >= 0x20 && c < 0x7F)) << message;
}

TEST(ErrorText, LongValuesAreQuotedInPart) {
  EXPECT_EQ(quoted_excerpt("abc"), "'abc'");
  EXPECT_EQ(quoted_excerpt(std::string(64, 'x')), "'" + std::string(64, 'x') + "'");
  EXPECT_EQ(quoted_excerpt(std::string(100000, 'x'), 4), "'xxxx...' (100000 bytes)");
  // Not through a character: "é" is two bytes, the cut at byte 4 falls inside the second one.
  EXPECT_EQ(quoted_excerpt("abc\xC3\xA9\xC3\xA9", 4), "'abc...' (7 bytes)");
  // A 100 kB token in a PLY, an OBJ or a PCD gets a message of a line, not of 100 kB.
  const std::string big(100000, '3');
  const std::string ply = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                          "property float z\nend_header\n1 2 " + big + "x\n";
  const std::string obj = "v 1 2 " + big + "x\n";
  const std::string pcd = big + "3 x\n";
  for (const std::string& message : {test::message_of<FormatError>([&] { io::read_ply_mesh_from_memory(ply, "big.ply"); }),
                                      test::message_of<FormatError>([&] { io::read_obj_from_memory(obj, "big.obj"); })}) {
    EXPECT_LT(message.size(), 300u) << message.substr(0, 400);
    test::expect_contains(message, "3333...' (100001 bytes)");
  }
  // The PCD header reader quotes an unknown keyword's first 40 bytes.
  const std::string message = test::message_of<FormatError>([&] { io::read_pcd_from_memory(pcd, "big.pcd"); });
  EXPECT_LT(message.size(), 300u) << message.substr(0, 400);
  test::expect_contains(message, "unknown header keyword '" + std::string(40, '3') + "...' (100001 bytes)");
}
