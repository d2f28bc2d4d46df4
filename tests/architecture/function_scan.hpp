// A small C++ scanner for the architecture tests: the function bodies of a source file, with their
// first line and length. Not a parser: comments, string and character literals and preprocessor
// lines are blanked first, then the braces are matched and each brace at namespace or class scope
// is classified by the text before it (a parameter list and no '=' make it a function). Good enough
// for this project's code, which clang-format keeps regular.
#pragma once

#include <cctype>
#include <cstddef>
#include <regex>
#include <string>
#include <string_view>
#include <vector>

namespace icv_test {

struct FunctionBody {
  int first_line = 0;  // 1-based: the first line of its signature (template line included)
  int brace_line = 0;  // the line of its opening brace
  int last_line = 0;   // the line of its closing brace
  std::string name;    // the signature, squeezed onto one line (for messages)
  int lines() const { return last_line - brace_line + 1; }
};

// `source` with comments, literals and preprocessor lines replaced by spaces (newlines kept), so
// that offsets and line numbers stay those of the original.
inline std::string blank_non_code(std::string_view source) {
  std::string out(source);
  const std::size_t n = source.size();
  std::size_t i = 0;
  bool line_start = true;  // only whitespace since the last newline
  auto blank = [&](std::size_t from, std::size_t to) {
    for (std::size_t k = from; k < to && k < n; ++k)
      if (out[k] != '\n') out[k] = ' ';
  };
  while (i < n) {
    const char c = source[i];
    if (c == '\n') {
      line_start = true;
      ++i;
      continue;
    }
    if (line_start && c == '#') {  // a preprocessor line, with its continuations
      std::size_t end = i;
      while (end < n && (source[end] != '\n' || (end > 0 && source[end - 1] == '\\'))) ++end;
      blank(i, end);
      i = end;
      continue;
    }
    if (!std::isspace(static_cast<unsigned char>(c))) line_start = false;
    if (c == '/' && i + 1 < n && source[i + 1] == '/') {
      const std::size_t end = source.find('\n', i);
      blank(i, end == std::string_view::npos ? n : end);
      i = end == std::string_view::npos ? n : end;
    } else if (c == '/' && i + 1 < n && source[i + 1] == '*') {
      const std::size_t end = source.find("*/", i + 2);
      const std::size_t stop = end == std::string_view::npos ? n : end + 2;
      blank(i, stop);
      i = stop;
    } else if (c == 'R' && i + 1 < n && source[i + 1] == '"' &&
               (i == 0 ||
                !(std::isalnum(static_cast<unsigned char>(source[i - 1])) || source[i - 1] == '_'))) {
      const std::size_t open = source.find('(', i + 2);
      const std::string close = ")" + std::string(source.substr(i + 2, open - (i + 2))) + "\"";
      const std::size_t end = source.find(close, open);
      const std::size_t stop = end == std::string_view::npos ? n : end + close.size();
      blank(i + 1, stop);
      i = stop;
    } else if (c == '"' || c == '\'') {
      // A ' after a number's digits is a digit separator (1'000), not a character literal.
      if (c == '\'') {
        std::size_t t = i;
        while (t > 0 && (std::isalnum(static_cast<unsigned char>(source[t - 1])) || source[t - 1] == '.'))
          --t;
        if (t < i && std::isdigit(static_cast<unsigned char>(source[t]))) {
          ++i;
          continue;
        }
      }
      std::size_t k = i + 1;
      while (k < n && source[k] != c && source[k] != '\n') k += source[k] == '\\' ? 2 : 1;
      blank(i + 1, k);
      i = k + 1;
    } else {
      ++i;
    }
  }
  return out;
}

namespace scan_detail {

// `head` with the contents of balanced (), [], {} and <> removed, so that only its shape is left.
inline std::string squeeze_groups(const std::string& head) {
  std::string out;
  int depth = 0;
  for (const char c : head) {
    if (c == '(' || c == '[' || c == '{') {
      if (depth++ == 0) out += c;
    } else if (c == ')' || c == ']' || c == '}') {
      if (depth > 0 && --depth == 0) out += c;
    } else if (depth == 0) {
      out += c;
    }
  }
  return out;
}

enum class Scope { kNamespace, kClass, kFunction, kOther };

inline Scope classify(const std::string& raw_head) {
  static const std::regex operator_name(R"(\boperator\s*(\(\)|[^(\s]+)\s*\()");
  static const std::regex template_prefix(R"(^\s*template\s*<[^{;]*?>\s*)");
  static const std::regex namespace_head(R"(^\s*(inline\s+)?(namespace\b|extern\s*"))");
  static const std::regex class_head(
      R"(^\s*((public|private|protected)\s*:\s*)*(class|struct|union|enum)\b)");
  std::string head = std::regex_replace(raw_head, operator_name, "operator_(");
  head = std::regex_replace(head, template_prefix, "");
  if (std::regex_search(head, namespace_head)) return Scope::kNamespace;
  if (std::regex_search(head, class_head)) return Scope::kClass;
  const std::string shape = squeeze_groups(head);
  const std::size_t params = shape.find("()");
  if (params == std::string::npos) return Scope::kOther;
  // `A::A() : b_{1}`: a member's brace initializer in a constructor's init list (its body comes
  // after), told from a trailing return type (`-> a::B`) by the single ':' after the parameters.
  static const std::regex member_init(R"((^|[^:]):([^:]|$)[^;]*[\w>]\s*$)");
  if (std::regex_search(shape.substr(params), member_init)) return Scope::kOther;
  // `x = [](...) {`, `T v = f() {`: an initializer, not a function (an init list's `: a(b)` has
  // no '=').
  if (shape.find('=') != std::string::npos) return Scope::kOther;
  return Scope::kFunction;
}

inline int line_of(const std::vector<std::size_t>& line_starts, std::size_t offset) {
  std::size_t lo = 0, hi = line_starts.size();
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (line_starts[mid] <= offset ? lo : hi) = mid;
  }
  return static_cast<int>(lo) + 1;
}

}  // namespace scan_detail

// Every function body at namespace or class scope of `source` (a lambda or local class inside a
// function belongs to that function).
inline std::vector<FunctionBody> function_bodies(std::string_view source) {
  using namespace scan_detail;
  const std::string code = blank_non_code(source);
  std::vector<std::size_t> line_starts{0};
  for (std::size_t i = 0; i < code.size(); ++i)
    if (code[i] == '\n') line_starts.push_back(i + 1);
  struct Open {
    Scope scope;
    std::size_t offset;
    std::size_t head_start;
    std::string head;
  };
  std::vector<Open> stack;
  std::vector<FunctionBody> bodies;
  std::size_t head_start = 0;  // where the text before the next brace at this scope begins
  auto inside_body = [&] {
    for (const Open& o : stack)
      if (o.scope == Scope::kFunction || o.scope == Scope::kOther) return true;
    return false;
  };
  for (std::size_t i = 0; i < code.size(); ++i) {
    const char c = code[i];
    if (c == '{') {
      const std::string head = code.substr(head_start, i - head_start);
      const Scope scope = inside_body() ? Scope::kOther : classify(head);
      stack.push_back({scope, i, head_start, head});
      if (scope == Scope::kNamespace || scope == Scope::kClass) head_start = i + 1;
    } else if (c == '}') {
      if (stack.empty()) continue;
      const Open open = stack.back();
      stack.pop_back();
      if (inside_body()) continue;
      if (open.scope == Scope::kFunction) {
        std::size_t first = open.head_start;
        while (first < open.offset && std::isspace(static_cast<unsigned char>(code[first]))) ++first;
        std::string name;
        for (const char h : open.head) {
          if (std::isspace(static_cast<unsigned char>(h))) {
            if (!name.empty() && name.back() != ' ') name += ' ';
          } else {
            name += h;
          }
        }
        bodies.push_back(
            {line_of(line_starts, first), line_of(line_starts, open.offset), line_of(line_starts, i), name});
      }
      // An initializer (`= {...};`, `: a_{b} {`) is ended by its ';' or continued by the body.
      if (open.scope != Scope::kOther) head_start = i + 1;
    } else if (c == ';' && !inside_body()) {
      head_start = i + 1;
    }
  }
  return bodies;
}

}  // namespace icv_test
