#pragma once
/// Thyme, the language Algodoo saves scenes in: a tolerant parser into a plain value tree.
///
/// What is kept: statements `Path -> { k = v; ... }` (settings), `Path { k := v; ... }`
/// (object constructors such as `Scene.addBox`), `Path := v` / `Path = v` (assignments).
/// Values are literals (numbers, booleans, strings, lists) or, for anything else (closures
/// `(e)=>{...}`, reactive `{...}` blocks, expressions), `Code` holding the skipped source.
/// Identifiers are case-insensitive: names and paths are stored lower-case.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "mechfab/error.hpp"

namespace mechfab {

struct ThymeField;

struct ThymeValue {
  enum class Kind { Number, Bool, String, List, Object, Code };
  Kind kind = Kind::Code;
  double number = 0.0;
  bool boolean = false;
  std::string text;                 ///< String: its value; Code: the source skipped.
  std::vector<ThymeValue> items;    ///< List items.
  std::vector<ThymeField> fields;   ///< Object fields, in source order.
  int line = 0;                     ///< Where the value starts (1-based).
  int column = 0;
};

struct ThymeField {
  std::string name;  ///< lower-case
  ThymeValue value;
  int line = 0;
  int column = 0;
};

struct ThymeStatement {
  enum class Kind {
    Settings,  ///< Path -> { ... }
    Call,      ///< Path { ... } or Path(...)
    Assign,    ///< Path := value, Path = value
  };
  Kind kind = Kind::Assign;
  std::string path;  ///< dotted, lower-case, e.g. "scene.addbox"
  ThymeValue value;  ///< Object for Settings and object constructors.
  int line = 0;
  int column = 0;
};

struct ThymeDocument {
  std::vector<ThymeStatement> statements;
};

struct ThymeLimits {
  int max_depth = 64;                            ///< nesting of brackets, lists and blocks
  std::size_t max_bytes = 64u * 1024u * 1024u;   ///< refuse larger texts
};

/// Parses a whole .phn text. `file` is used in error locations only.
/// Errors (BadInput) carry file:line:col: unterminated strings, comments or brackets,
/// unexpected tokens, nesting deeper than `limits.max_depth`, texts over `max_bytes`.
[[nodiscard]] Result<ThymeDocument> parse_thyme(std::string_view text, std::string_view file,
                                                const ThymeLimits& limits = {});

/// The field named `name` (lower-case) of an Object value, or nullptr.
[[nodiscard]] const ThymeField* find_field(const ThymeValue& object, std::string_view name);

}  // namespace mechfab
