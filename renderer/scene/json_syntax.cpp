#include "renderer/scene/json_syntax.h"

#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "renderer/core/error.h"

namespace trc {
namespace {

using Json = nlohmann::json;

// Tracks the pointer of the current value; every event succeeds, errors throw.
class PointerSax : public nlohmann::json_sax<Json> {
 public:
  PointerSax(const std::string& text, const std::string& file) : text_(text), file_(file) {}

  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override {
    stack_.push_back({false, 0, ""});
    return check_depth();
  }
  bool key(string_t& k) override {
    stack_.back().key = k;
    return true;
  }
  bool end_object() override { return end(); }
  bool start_array(std::size_t) override {
    stack_.push_back({true, 0, ""});
    return check_depth();
  }
  bool end_array() override { return end(); }

  bool parse_error(std::size_t position, const std::string& last_token,
                   const nlohmann::detail::exception& ex) override {
    size_t line = 1, col = 1;
    for (size_t i = 0; i + 1 < position && i < text_.size(); ++i) {
      if (text_[i] == '\n')
        line++, col = 1;
      else
        col++;
    }
    std::string what = ex.id == 406 ? "number '" + last_token + "' overflows (not finite)"
                                    : "malformed JSON near '" + last_token + "'";
    std::string ptr = pointer();
    throw InputError(file_,
                     (ptr.empty() ? "" : ptr + " ") + "(line " + std::to_string(line) +
                         ", column " + std::to_string(col) + ")",
                     what);
  }

 private:
  struct Level {
    bool array;
    size_t index;
    std::string key;
  };
  // Readers after this one (tinygltf's parser, recursive walks) recurse per level.
  bool check_depth() {
    if (stack_.size() <= size_t(kMaxJsonDepth)) return true;
    stack_.resize(size_t(kMaxJsonDepth));
    throw InputError(file_, pointer(),
                     "nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  }
  bool value() {
    if (!stack_.empty() && stack_.back().array) stack_.back().index++;
    return true;
  }
  bool end() {
    stack_.pop_back();
    return value();
  }
  std::string pointer() const {
    std::string p;
    for (const Level& l : stack_) {
      if (l.array)
        p += "/" + std::to_string(l.index);
      else if (!l.key.empty())
        p += "/" + l.key;
    }
    return p;
  }
  const std::string& text_;
  std::string file_;
  std::vector<Level> stack_;
};

}  // namespace

bool is_int32(const Json& v) {
  if (v.is_number_unsigned()) return v.get<uint64_t>() <= uint64_t(INT32_MAX);
  return v.is_number_integer() && v.get<int64_t>() >= INT32_MIN && v.get<int64_t>() <= INT32_MAX;
}

void check_json_syntax(const std::string& text, const std::string& file) {
  PointerSax sax(text, file);
  Json::sax_parse(text, &sax);
}

}  // namespace trc
