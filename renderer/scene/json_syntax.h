// Syntax check of a JSON text that reports where it broke: line, column and
// the JSON pointer of the value being read (nlohmann's SAX interface).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace trc {

// Arrays and objects nested deeper than this are refused: the parsers and
// walks that read the text after this check recurse once per level.
constexpr int kMaxJsonDepth = 128;

// Throws InputError(file, "/pointer (line L, column C)", what) on a syntax
// error or a number that overflows (JSON has no NaN or Inf), or a nesting
// deeper than kMaxJsonDepth. Iterative: safe on any input.
// An integer that fits an int32 (readers take ints: 4294967296 must not wrap to 0).
bool is_int32(const nlohmann::json& v);

void check_json_syntax(const std::string& text, const std::string& file);

}  // namespace trc
