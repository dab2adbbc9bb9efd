// Syntax check of a JSON text that reports where it broke: line, column and
// the JSON pointer of the value being read (nlohmann's SAX interface).
#pragma once

#include <string>

namespace trc {

// Arrays and objects nested deeper than this are refused: the parsers and
// walks that read the text after this check recurse once per level.
constexpr int kMaxJsonDepth = 128;

// Throws InputError(file, "/pointer (line L, column C)", what) on a syntax
// error or a number that overflows (JSON has no NaN or Inf), or a nesting
// deeper than kMaxJsonDepth. Iterative: safe on any input.
void check_json_syntax(const std::string& text, const std::string& file);

}  // namespace trc
