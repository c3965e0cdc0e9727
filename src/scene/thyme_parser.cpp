// Thyme lexer and parser.
//
// Design: a hand-written lexer over the whole text into a token vector, then a recursive
// descent parser whose recursion is bounded by `ThymeLimits::max_depth`. Anything that is
// not a literal is skipped by bracket matching (with an explicit stack, not recursion), so
// closures and scripts never need a Thyme interpreter. The rejected alternative, a full
// expression grammar, would have to track a language Algodoo does not document.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>

#include <fmt/format.h>

#include "mechfab/thyme.hpp"

namespace mechfab {
namespace {

enum class Tok {
  Ident, Number, String, LBrace, RBrace, LBracket, RBracket, LParen, RParen,
  Semicolon, Comma, Assign /* := */, Equals /* = */, Arrow /* -> */, Dot, Plus, Minus,
  Other, End,
};

struct Token {
  Tok kind = Tok::End;
  std::size_t begin = 0;  // byte range in the text
  std::size_t end = 0;
  int line = 1;
  int column = 1;
  double number = 0.0;
  std::string text;  // identifier (lower-case) or decoded string
};

const char* describe(Tok t) {
  switch (t) {
    case Tok::Ident: return "a name";
    case Tok::Number: return "a number";
    case Tok::String: return "a string";
    case Tok::LBrace: return "'{'";
    case Tok::RBrace: return "'}'";
    case Tok::LBracket: return "'['";
    case Tok::RBracket: return "']'";
    case Tok::LParen: return "'('";
    case Tok::RParen: return "')'";
    case Tok::Semicolon: return "';'";
    case Tok::Comma: return "','";
    case Tok::Assign: return "':='";
    case Tok::Equals: return "'='";
    case Tok::Arrow: return "'->'";
    case Tok::Dot: return "'.'";
    case Tok::Plus: return "'+'";
    case Tok::Minus: return "'-'";
    case Tok::Other: return "an operator";
    case Tok::End: return "the end of the file";
  }
  return "?";
}

class Lexer {
 public:
  Lexer(std::string_view text, std::string_view file) : s_(text), file_(file) {}

  Result<std::vector<Token>> run() {
    std::vector<Token> out;
    out.reserve(s_.size() / 4 + 16);
    if (s_.starts_with("\xEF\xBB\xBF")) advance(3);
    for (;;) {
      if (auto e = skip_space_and_comments(); !e) return std::unexpected(e.error());
      Token t;
      t.begin = i_;
      t.line = line_;
      t.column = col_;
      if (i_ >= s_.size()) {
        t.kind = Tok::End;
        t.end = i_;
        out.push_back(std::move(t));
        return out;
      }
      const char c = s_[i_];
      if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
        std::size_t j = i_;
        while (j < s_.size() &&
               (std::isalnum(static_cast<unsigned char>(s_[j])) || s_[j] == '_'))
          ++j;
        t.kind = Tok::Ident;
        t.text.assign(s_.substr(i_, j - i_));
        for (char& ch : t.text) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
        advance(j - i_);
      } else if (std::isdigit(static_cast<unsigned char>(c)) ||
                 (c == '.' && i_ + 1 < s_.size() &&
                  std::isdigit(static_cast<unsigned char>(s_[i_ + 1])))) {
        if (auto e = lex_number(t); !e) return std::unexpected(e.error());
      } else if (c == '"') {
        if (auto e = lex_string(t); !e) return std::unexpected(e.error());
      } else {
        t.kind = punct(c);
        std::size_t n = 1;
        if (c == ':' && peek(1) == '=') { t.kind = Tok::Assign; n = 2; }
        else if (c == '-' && peek(1) == '>') { t.kind = Tok::Arrow; n = 2; }
        else if (c == '=' && peek(1) == '>') { t.kind = Tok::Other; n = 2; }
        else if (c == '=' && peek(1) == '=') { t.kind = Tok::Other; n = 2; }
        advance(n);
      }
      t.end = i_;
      out.push_back(std::move(t));
    }
  }

 private:
  char peek(std::size_t k) const { return i_ + k < s_.size() ? s_[i_ + k] : '\0'; }

  void advance(std::size_t n) {
    for (std::size_t k = 0; k < n && i_ < s_.size(); ++k, ++i_) {
      if (s_[i_] == '\n') { ++line_; col_ = 1; }
      else ++col_;
    }
  }

  static Tok punct(char c) {
    switch (c) {
      case '{': return Tok::LBrace;
      case '}': return Tok::RBrace;
      case '[': return Tok::LBracket;
      case ']': return Tok::RBracket;
      case '(': return Tok::LParen;
      case ')': return Tok::RParen;
      case ';': return Tok::Semicolon;
      case ',': return Tok::Comma;
      case '=': return Tok::Equals;
      case '.': return Tok::Dot;
      case '+': return Tok::Plus;
      case '-': return Tok::Minus;
      default: return Tok::Other;
    }
  }

  Error error_here(std::string message, int line, int col) const {
    return Error{ErrorCode::BadInput, std::move(message), SourceLocation{std::string(file_), line, col}};
  }

  Result<void> skip_space_and_comments() {
    while (i_ < s_.size()) {
      const char c = s_[i_];
      if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v') {
        advance(1);
      } else if (c == '/' && peek(1) == '/') {
        while (i_ < s_.size() && s_[i_] != '\n') advance(1);
      } else if (c == '/' && peek(1) == '*') {
        const int l = line_, k = col_;
        const std::size_t close = s_.find("*/", i_ + 2);
        if (close == std::string_view::npos)
          return std::unexpected(error_here("unterminated comment '/*'", l, k));
        advance(close + 2 - i_);
      } else {
        break;
      }
    }
    return {};
  }

  Result<void> lex_number(Token& t) {
    std::size_t j = i_;
    auto digits = [&] { while (j < s_.size() && std::isdigit(static_cast<unsigned char>(s_[j]))) ++j; };
    digits();
    if (j < s_.size() && s_[j] == '.') { ++j; digits(); }
    if (j < s_.size() && (s_[j] == 'e' || s_[j] == 'E')) {
      std::size_t k = j + 1;
      if (k < s_.size() && (s_[k] == '+' || s_[k] == '-')) ++k;
      if (k < s_.size() && std::isdigit(static_cast<unsigned char>(s_[k]))) {
        j = k;
        digits();
      }
    }
    // from_chars does not take "9." or ".5" forms portably: normalise into a small buffer.
    const std::string_view raw = s_.substr(i_, j - i_);
    std::string buf;
    buf.reserve(raw.size() + 2);
    if (raw.front() == '.') buf += '0';
    for (std::size_t k = 0; k < raw.size(); ++k) {
      buf += raw[k];
      if (raw[k] == '.' && (k + 1 == raw.size() || !std::isdigit(static_cast<unsigned char>(raw[k + 1])))) buf += '0';
    }
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(buf.data(), buf.data() + buf.size(), v);
    if (ec == std::errc::result_out_of_range) {
      // Over- and underflow: keep the sign-correct limit, validation judges the magnitude.
      const bool tiny = buf.find("e-") != std::string::npos || buf.find("E-") != std::string::npos;
      v = tiny ? 0.0 : std::numeric_limits<double>::infinity();
    } else if (ec != std::errc{} || ptr != buf.data() + buf.size()) {
      return std::unexpected(error_here(fmt::format("malformed number '{}'", buf), line_, col_));
    }
    t.kind = Tok::Number;
    t.number = v;
    advance(j - i_);
    return {};
  }

  Result<void> lex_string(Token& t) {
    const int l = line_, k = col_;
    std::size_t j = i_ + 1;
    std::string out;
    while (j < s_.size() && s_[j] != '"') {
      char c = s_[j];
      if (c == '\\' && j + 1 < s_.size()) {
        const char e = s_[j + 1];
        switch (e) {
          case 'n': out += '\n'; break;
          case 't': out += '\t'; break;
          case 'r': out += '\r'; break;
          default: out += e; break;  // \" \\ and unknown escapes keep the character
        }
        j += 2;
      } else {
        out += c;
        ++j;
      }
    }
    if (j >= s_.size()) return std::unexpected(error_here("unterminated string", l, k));
    t.kind = Tok::String;
    t.text = std::move(out);
    advance(j + 1 - i_);
    return {};
  }

  std::string_view s_;
  std::string_view file_;
  std::size_t i_ = 0;
  int line_ = 1;
  int col_ = 1;
};

class Parser {
 public:
  Parser(std::string_view text, std::string_view file, std::vector<Token> tokens, const ThymeLimits& limits)
      : s_(text), file_(file), t_(std::move(tokens)), limits_(limits) {}

  Result<ThymeDocument> run() {
    ThymeDocument doc;
    for (;;) {
      while (at(Tok::Semicolon)) ++p_;
      if (at(Tok::End)) return doc;
      auto st = statement();
      if (!st) return std::unexpected(st.error());
      doc.statements.push_back(std::move(*st));
      if (at(Tok::Semicolon)) ++p_;
      else if (!at(Tok::End))
        return fail(fmt::format("expected ';' after the statement, found {}", describe(cur().kind)));
    }
  }

 private:
  const Token& cur() const { return t_[p_]; }
  bool at(Tok k) const { return t_[p_].kind == k; }

  std::unexpected<Error> fail(std::string message) const { return fail_at(message, cur()); }
  std::unexpected<Error> fail_at(std::string message, const Token& tok) const {
    return std::unexpected(
        Error{ErrorCode::BadInput, std::move(message), SourceLocation{std::string(file_), tok.line, tok.column}});
  }

  Result<ThymeStatement> statement() {
    ThymeStatement st;
    st.line = cur().line;
    st.column = cur().column;
    if (!at(Tok::Ident))
      return fail(fmt::format("expected a statement (a name such as Scene.addBox), found {}",
                              describe(cur().kind)));
    st.path = cur().text;
    ++p_;
    while (at(Tok::Dot)) {
      ++p_;
      if (!at(Tok::Ident)) return fail("expected a name after '.'");
      st.path += '.';
      st.path += cur().text;
      ++p_;
    }
    if (at(Tok::Arrow)) {
      ++p_;
      if (!at(Tok::LBrace)) return fail(fmt::format("expected '{{' after '{} ->'", st.path));
      st.kind = ThymeStatement::Kind::Settings;
      auto obj = object(0);
      if (!obj) return std::unexpected(obj.error());
      st.value = std::move(*obj);
    } else if (at(Tok::LBrace)) {
      st.kind = ThymeStatement::Kind::Call;
      auto obj = object(0);
      if (!obj) return std::unexpected(obj.error());
      st.value = std::move(*obj);
    } else if (at(Tok::LParen)) {
      st.kind = ThymeStatement::Kind::Call;
      if (t_[p_ + 1].kind == Tok::LBrace) {  // Path({ ... })
        ++p_;
        auto obj = object(0);
        if (!obj) return std::unexpected(obj.error());
        if (!at(Tok::RParen)) return fail("expected ')' after the object");
        ++p_;
        st.value = std::move(*obj);
      } else {
        auto code = skip_code();
        if (!code) return std::unexpected(code.error());
        st.value = std::move(*code);
      }
    } else if (at(Tok::Assign) || at(Tok::Equals)) {
      ++p_;
      st.kind = ThymeStatement::Kind::Assign;
      auto v = value(0);
      if (!v) return std::unexpected(v.error());
      st.value = std::move(*v);
    } else {
      return fail(fmt::format("expected '->', '{{', ':=' or '=' after '{}', found {}", st.path,
                              describe(cur().kind)));
    }
    return st;
  }

  // At '{': fields `name (:=|=) value` separated by ';', until the matching '}'.
  Result<ThymeValue> object(int depth) {
    if (depth >= limits_.max_depth) return fail("nesting too deep");
    const Token& open = cur();
    ThymeValue obj;
    obj.kind = ThymeValue::Kind::Object;
    obj.line = open.line;
    obj.column = open.column;
    ++p_;
    for (;;) {
      while (at(Tok::Semicolon)) ++p_;
      if (at(Tok::RBrace)) { ++p_; return obj; }
      if (at(Tok::End))
        return fail_at(fmt::format("unterminated '{{' (opened at line {}, column {})", open.line, open.column), cur());
      if (!at(Tok::Ident))
        return fail(fmt::format("expected a property name, found {}", describe(cur().kind)));
      ThymeField f;
      f.line = cur().line;
      f.column = cur().column;
      f.name = cur().text;
      ++p_;
      while (at(Tok::Dot) && t_[p_ + 1].kind == Tok::Ident) {
        f.name += '.';
        f.name += t_[p_ + 1].text;
        p_ += 2;
      }
      if (!at(Tok::Assign) && !at(Tok::Equals))
        return fail(fmt::format("expected ':=' or '=' after '{}', found {}", f.name, describe(cur().kind)));
      ++p_;
      auto v = value(depth + 1);
      if (!v) return std::unexpected(v.error());
      f.value = std::move(*v);
      obj.fields.push_back(std::move(f));
      if (at(Tok::Semicolon)) continue;
      if (at(Tok::RBrace)) continue;
      if (at(Tok::End)) continue;  // reported as unterminated above
      return fail(fmt::format("expected ';' or '}}' after property '{}', found {}",
                              obj.fields.back().name, describe(cur().kind)));
    }
  }

  static bool is_terminator(Tok k) {
    return k == Tok::Semicolon || k == Tok::Comma || k == Tok::RBrace || k == Tok::RBracket ||
           k == Tok::RParen || k == Tok::End;
  }

  // A literal when the whole value is one; otherwise the skipped source as Code.
  Result<ThymeValue> value(int depth) {
    if (depth >= limits_.max_depth) return fail("nesting too deep");
    const std::size_t start = p_;
    auto lit = literal(depth);
    if (!lit) return std::unexpected(lit.error());
    if (lit->has_value() && is_terminator(cur().kind)) return std::move(**lit);
    p_ = start;
    return skip_code();
  }

  // Result<optional>: error = hard syntax error; nullopt = not a literal (caller skips).
  Result<std::optional<ThymeValue>> literal(int depth) {
    ThymeValue v;
    v.line = cur().line;
    v.column = cur().column;
    double sign = 1.0;
    bool signed_ = false;
    if (at(Tok::Plus) || at(Tok::Minus)) {
      sign = at(Tok::Minus) ? -1.0 : 1.0;
      signed_ = true;
      ++p_;
    }
    if (at(Tok::Number)) {
      v.kind = ThymeValue::Kind::Number;
      v.number = sign * cur().number;
      ++p_;
      return v;
    }
    if (at(Tok::Ident)) {
      const std::string& w = cur().text;
      if (w == "inf" || w == "infinity") {
        v.kind = ThymeValue::Kind::Number;
        v.number = sign * std::numeric_limits<double>::infinity();
        ++p_;
        return v;
      }
      if (w == "nan") {
        v.kind = ThymeValue::Kind::Number;
        v.number = std::numeric_limits<double>::quiet_NaN();
        ++p_;
        return v;
      }
      if (!signed_ && (w == "true" || w == "false")) {
        v.kind = ThymeValue::Kind::Bool;
        v.boolean = w == "true";
        ++p_;
        return v;
      }
      return std::optional<ThymeValue>{};
    }
    if (signed_) return std::optional<ThymeValue>{};
    if (at(Tok::String)) {
      v.kind = ThymeValue::Kind::String;
      v.text = cur().text;
      ++p_;
      return v;
    }
    if (at(Tok::LBracket)) {
      const Token& open = cur();
      v.kind = ThymeValue::Kind::List;
      ++p_;
      if (at(Tok::RBracket)) { ++p_; return v; }
      for (;;) {
        auto item = value(depth + 1);
        if (!item) return std::unexpected(item.error());
        v.items.push_back(std::move(*item));
        if (at(Tok::Comma)) {
          ++p_;
          if (at(Tok::RBracket)) { ++p_; return v; }  // trailing comma
          continue;
        }
        if (at(Tok::RBracket)) { ++p_; return v; }
        if (at(Tok::End))
          return fail_at(fmt::format("unterminated '[' (opened at line {}, column {})", open.line, open.column), cur());
        return fail(fmt::format("expected ',' or ']' in a list, found {}", describe(cur().kind)));
      }
    }
    return std::optional<ThymeValue>{};
  }

  // Skips one expression by bracket matching until a terminator at depth 0.
  Result<ThymeValue> skip_code() {
    ThymeValue v;
    v.kind = ThymeValue::Kind::Code;
    v.line = cur().line;
    v.column = cur().column;
    const std::size_t begin = cur().begin;
    std::vector<std::size_t> open;  // token indices of open brackets
    for (;;) {
      const Tok k = cur().kind;
      if (k == Tok::End) {
        if (!open.empty()) {
          const Token& o = t_[open.back()];
          return fail_at(fmt::format("unterminated {} (opened at line {}, column {})", describe(o.kind),
                                     o.line, o.column),
                         cur());
        }
        break;
      }
      if (k == Tok::LBrace || k == Tok::LBracket || k == Tok::LParen) {
        if (static_cast<int>(open.size()) >= limits_.max_depth) return fail("nesting too deep");
        open.push_back(p_);
      } else if (k == Tok::RBrace || k == Tok::RBracket || k == Tok::RParen) {
        if (open.empty()) break;  // closes an enclosing construct: the value ends here
        const Tok o = t_[open.back()].kind;
        const bool match = (o == Tok::LBrace && k == Tok::RBrace) ||
                           (o == Tok::LBracket && k == Tok::RBracket) ||
                           (o == Tok::LParen && k == Tok::RParen);
        if (!match)
          return fail(fmt::format("{} does not close {} opened at line {}, column {}", describe(k),
                                  describe(o), t_[open.back()].line, t_[open.back()].column));
        open.pop_back();
      } else if ((k == Tok::Semicolon || k == Tok::Comma) && open.empty()) {
        break;
      }
      ++p_;
    }
    if (p_ == 0 || cur().begin == begin) {
      return fail(fmt::format("expected a value, found {}", describe(cur().kind)));
    }
    v.text.assign(s_.substr(begin, t_[p_ - 1].end - begin));
    return v;
  }

  std::string_view s_;
  std::string_view file_;
  std::vector<Token> t_;
  const ThymeLimits& limits_;
  std::size_t p_ = 0;
};

}  // namespace

Result<ThymeDocument> parse_thyme(std::string_view text, std::string_view file, const ThymeLimits& limits) {
  if (text.size() > limits.max_bytes)
    return make_error(ErrorCode::BadInput,
                      fmt::format("scene text is {} bytes, more than the {} bytes accepted", text.size(),
                                  limits.max_bytes),
                      SourceLocation{std::string(file), 0, 0});
  if (text.find('\0') != std::string_view::npos) {
    // Count the line for the message; a NUL byte means binary data, not Thyme.
    const auto at = text.find('\0');
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
    return make_error(ErrorCode::BadInput, "binary data (a NUL byte) in a Thyme scene text",
                      SourceLocation{std::string(file), line, 0});
  }
  auto tokens = Lexer(text, file).run();
  if (!tokens) return std::unexpected(tokens.error());
  return Parser(text, file, std::move(*tokens), limits).run();
}

const ThymeField* find_field(const ThymeValue& object, std::string_view name) {
  // Last one wins, as in an assignment sequence (Algodoo files repeat e.g. timeFactor).
  for (auto it = object.fields.rbegin(); it != object.fields.rend(); ++it)
    if (it->name == name) return &*it;
  return nullptr;
}

}  // namespace mechfab
