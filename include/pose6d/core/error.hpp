#pragma once
// Typed exceptions of pose6d. Bad input is reported by throwing one of these with a message that
// names the input (a file path, a parameter) and what is wrong with it. Results that a caller is
// expected to test for ("no plane found", "too few points") are never exceptions.
#include <stdexcept>
#include <string>
#include <string_view>

namespace pose6d {

// `text` safe to print to a terminal or a log: valid UTF-8, newlines and tabs as they are; every
// other control character (C0 and C1), the bidirectional overrides and isolates and the line and
// paragraph separators, and every byte that is not part of a valid UTF-8 sequence as \xNN (one per
// byte). A backslash stays as it is. Messages
// quote what they found in a file (a PNG's magic bytes read as a PCD keyword), which must not
// reach a terminal raw.
std::string printable_text(std::string_view text);

// A value found in a file, for a message: 'value' in single quotes, or its first `max_bytes` bytes
// (less, so as not to cut a UTF-8 character) and its size when it is longer ('3333...' (100000
// bytes)), so that a megabyte token does not become a megabyte message.
std::string quoted_excerpt(std::string_view value, std::size_t max_bytes = 64);

// Base of every pose6d exception; catch this to handle any of them. The message is printable_text.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(printable_text(what)) {}
};

// A file or folder is missing, unreadable or unwritable.
class IoError : public Error {
 public:
  IoError(const std::string& path, const std::string& what) : Error(path + ": " + what) {}
};

// A file was read but its content is malformed (truncated, wrong type, bad syntax).
class FormatError : public Error {
 public:
  FormatError(const std::string& path, const std::string& what) : Error(path + ": " + what) {}
};

// A value given to a function is out of its domain (zero focal length, negative size, NaN, ...).
class InvalidArgument : public Error {
 public:
  explicit InvalidArgument(const std::string& what) : Error(what) {}
};

}  // namespace pose6d
