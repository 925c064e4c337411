// The DOT lexer shared by the pre-scan (dot_scan.cpp) and the editable document
// (dot_document.cpp) (internal header). Tokens carry their byte range, so the document can splice
// the text around them and leave every other byte, comments and spacing included, as it was.
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>

#include "ids.h"
#include "wingman/topology/formation.h"

namespace wingman::topology::detail {

enum class Kind { End, Id, Arrow, DashDash, LBrace, RBrace, LBracket, RBracket, Equal, Semi,
                  Comma, Colon, Plus, Error };

struct Token {
  Kind kind = Kind::End;
  std::string text;  ///< ids: unquoted content (as Boost reads it); errors: the message
  bool quoted = false;
  std::size_t line = 0;
  std::size_t offset = 0;  ///< byte offset of its first character
  std::size_t end = 0;     ///< byte offset just past its last character
};

inline std::string describe(const Token& t) {
  switch (t.kind) {
    case Kind::End: return "end of file";
    case Kind::Id: return "'" + display_id(t.text) + "'";
    case Kind::Arrow: return "'->'";
    case Kind::DashDash: return "'--'";
    case Kind::LBrace: return "'{'";
    case Kind::RBrace: return "'}'";
    case Kind::LBracket: return "'['";
    case Kind::RBracket: return "']'";
    case Kind::Equal: return "'='";
    case Kind::Semi: return "';'";
    case Kind::Comma: return "','";
    case Kind::Colon: return "':'";
    case Kind::Plus: return "'+'";
    case Kind::Error: return "error";
  }
  return "?";
}

class Lexer {
 public:
  explicit Lexer(std::string_view text) : s_(text) {}

  /// The next token; after an Error token, only End follows.
  Token next() {
    Token t = next_token();
    t.end = t.kind == Kind::Error ? t.offset : pos_;
    return t;
  }

 private:
  Token next_token() {
    skip_space_and_comments();
    Token t;
    t.line = line_;
    t.offset = pos_;
    if (!error_.empty()) return error(t, error_);
    if (pos_ >= s_.size()) return t;
    const auto c = static_cast<unsigned char>(s_[pos_]);
    if (is_id_start(c)) {
      const std::size_t b = pos_;
      while (pos_ < s_.size() && is_id_char(static_cast<unsigned char>(s_[pos_]))) ++pos_;
      return id(t, b, pos_, false);
    }
    if (c == '-' || c == '.' || (c >= '0' && c <= '9')) {
      if (c == '-' && pos_ + 1 < s_.size() && s_[pos_ + 1] == '>') return punct(t, Kind::Arrow, 2);
      if (c == '-' && pos_ + 1 < s_.size() && s_[pos_ + 1] == '-')
        return punct(t, Kind::DashDash, 2);
      const std::size_t b = pos_;
      if (c == '-') ++pos_;
      const std::size_t digits_from = pos_;
      while (pos_ < s_.size() && ((s_[pos_] >= '0' && s_[pos_] <= '9') || s_[pos_] == '.')) ++pos_;
      if (pos_ == digits_from) return error(t, "unexpected character '-'");
      return id(t, b, pos_, false);
    }
    if (c == '"') return quoted(t);
    if (c == '<') return html(t);
    switch (c) {
      case '{': return punct(t, Kind::LBrace, 1);
      case '}': return punct(t, Kind::RBrace, 1);
      case '[': return punct(t, Kind::LBracket, 1);
      case ']': return punct(t, Kind::RBracket, 1);
      case '=': return punct(t, Kind::Equal, 1);
      case ';': return punct(t, Kind::Semi, 1);
      case ',': return punct(t, Kind::Comma, 1);
      case ':': return punct(t, Kind::Colon, 1);
      case '+': return punct(t, Kind::Plus, 1);
      default: break;
    }
    if (c < 0x20 || c == 0x7f) return error(t, not_text(c));
    return error(t, std::string("unexpected character '") + static_cast<char>(c) + "'");
  }

  static bool is_id_start(unsigned char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_' || c >= 0x80;
  }
  static bool is_id_char(unsigned char c) { return is_id_start(c) || (c >= '0' && c <= '9'); }
  static bool is_space(unsigned char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
  }
  static std::string not_text(unsigned char c) {
    char buf[96];
    std::snprintf(buf, sizeof buf,
                  "byte 0x%02x is not text; a topology file is a DOT text file (binary file?)", c);
    return buf;
  }

  Token punct(Token& t, Kind k, std::size_t n) {
    pos_ += n;
    t.kind = k;
    return t;
  }
  Token error(Token& t, std::string msg) {
    t.kind = Kind::Error;
    t.text = std::move(msg);
    pos_ = s_.size();
    return t;
  }
  Token too_long(Token& t, std::size_t n) {
    return error(t, "token of " + std::to_string(n) + " bytes; the limit is " +
                        std::to_string(kMaxTokenBytes) + " bytes");
  }
  Token id(Token& t, std::size_t b, std::size_t e, bool q) {
    if (e - b > kMaxTokenBytes) return too_long(t, e - b);
    t.kind = Kind::Id;
    t.text.assign(s_.substr(b, e - b));
    t.quoted = q;
    return t;
  }

  Token quoted(Token& t) {
    std::string text;
    ++pos_;
    while (pos_ < s_.size()) {
      const char c = s_[pos_];
      if (c == '"') {
        ++pos_;
        t.kind = Kind::Id;
        t.text = std::move(text);
        t.quoted = true;
        return t;
      }
      if (c == '\0') return error(t, not_text(0));
      if (c == '\\' && pos_ + 1 < s_.size()) {
        const char d = s_[pos_ + 1];
        if (d == '"') {
          text += '"';
          pos_ += 2;
          continue;
        }
        if (d == '\n' || d == '\r') {  // line continuation, as Boost reads it
          pos_ += 2;
          if (d == '\r' && pos_ < s_.size() && s_[pos_] == '\n') ++pos_;
          ++line_;
          continue;
        }
      }
      if (c == '\n') ++line_;
      text += c;
      ++pos_;
      if (text.size() > kMaxTokenBytes) return too_long(t, text.size());
    }
    return error(t, "unterminated string: the '\"' opened here is never closed");
  }

  Token html(Token& t) {
    std::size_t depth = 0;
    const std::size_t b = pos_;
    while (pos_ < s_.size()) {
      const char c = s_[pos_++];
      if (c == '\0') return error(t, not_text(0));
      if (c == '\n') ++line_;
      if (c == '<') ++depth;
      if (c == '>' && --depth == 0) return id(t, b, pos_, true);
      if (pos_ - b > kMaxTokenBytes) return too_long(t, pos_ - b);
    }
    return error(t, "unterminated HTML string: the '<' opened here is never closed");
  }

  void skip_space_and_comments() {
    while (pos_ < s_.size()) {
      const auto c = static_cast<unsigned char>(s_[pos_]);
      if (c == '\n') {
        ++line_;
        ++pos_;
        at_line_start_ = true;
        continue;
      }
      if (is_space(c)) {
        ++pos_;
        continue;
      }
      const bool slash = c == '/' && pos_ + 1 < s_.size();
      if ((c == '#' && at_line_start_) || (slash && s_[pos_ + 1] == '/')) {
        while (pos_ < s_.size() && s_[pos_] != '\n') {
          if (s_[pos_] == '\0') {
            error_ = not_text(0);
            return;
          }
          ++pos_;
        }
        continue;
      }
      if (slash && s_[pos_ + 1] == '*') {
        const std::size_t open = line_;
        const auto end = s_.find("*/", pos_ + 2);
        const std::size_t stop = end == std::string_view::npos ? s_.size() : end + 2;
        for (; pos_ < stop; ++pos_) {
          if (s_[pos_] == '\n') ++line_;
          if (s_[pos_] == '\0') {
            error_ = not_text(0);
            return;
          }
        }
        if (end == std::string_view::npos) {
          line_ = open;
          error_ = "unterminated comment: the '/*' opened here is never closed";
          return;
        }
        continue;
      }
      at_line_start_ = false;
      return;
    }
  }

  std::string_view s_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
  bool at_line_start_ = true;
  std::string error_;
};

}  // namespace wingman::topology::detail
