// Text for HTML and SVG pages (the bench and farm reports).
#pragma once

#include <string>

namespace trc {

// & < > " as entities: safe in element text and in double-quoted attributes.
inline std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s)
    o += c == '<'   ? "&lt;"
         : c == '>' ? "&gt;"
         : c == '&' ? "&amp;"
         : c == '"' ? "&quot;"
                    : std::string(1, c);
  return o;
}

}  // namespace trc
