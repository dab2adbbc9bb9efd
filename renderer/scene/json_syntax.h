// Syntax check of a JSON text that reports where it broke: line, column and
// the JSON pointer of the value being read (nlohmann's SAX interface).
#pragma once

#include <string>

namespace trc {

// Throws InputError(file, "/pointer (line L, column C)", what) on a syntax
// error or a number that overflows (JSON has no NaN or Inf).
void check_json_syntax(const std::string& text, const std::string& file);

}  // namespace trc
