// The one JSON writer of the program: every JSON output (eval, segments, calibrate, allan,
// run --stream) is built with it, so strings are escaped one way (quote, backslash and control
// characters, RFC 8259 section 7) and numbers print with the digits each output documents.
// Host side only (it builds a std::string); run --stream uses it on the logger thread.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace jt::app::json {

/// A JSON string literal of `s`: `"`, `\` and control characters below 0x20 escaped.
std::string quote(std::string_view s);

/// How a double is printed: `%.<digits>g` (`fixed`: `%.<digits>f`); `point`: append ".0" to an
/// integral-looking result (the calibration file's numbers). Not finite: null.
struct NumberFormat {
  int digits = 9;
  bool fixed = false;
  bool point = false;
};
/// %.9g: eval, dataset metrics, segments (docs/eval.md).
inline constexpr NumberFormat kNine{9, false, false};
std::string number(double v, NumberFormat f = kNine);

enum class Spacing {
  kSpaced,   ///< `{"a": 1, "b": 2}`: eval, segments, calibrate
  kCompact,  ///< `{"a":1,"b":2}`: allan, run --stream
};

/// Builds one JSON text. The top level may also be a list of members without braces (a
/// fragment spliced into another object, e.g. dataset_report_json).
class Writer {
 public:
  explicit Writer(Spacing spacing = Spacing::kSpaced, NumberFormat numbers = kNine);

  Writer& begin_object();
  Writer& end_object();
  Writer& begin_array();
  Writer& end_array();
  /// The member name; the next call writes its value.
  Writer& key(std::string_view name);

  Writer& value(std::string_view s);
  Writer& value(const char* s) { return value(std::string_view(s)); }
  Writer& value(const std::string& s) { return value(std::string_view(s)); }
  Writer& value(bool b);
  Writer& value(double v) { return value(v, numbers_); }
  Writer& value(double v, NumberFormat f);
  template <class I, std::enable_if_t<std::is_integral_v<I> && !std::is_same_v<I, bool>, int> = 0>
  Writer& value(I v) {
    return raw(std::to_string(v));
  }
  Writer& null();
  /// A value that is already JSON text (e.g. another writer's result).
  Writer& raw(std::string_view json_text);
  /// Members that are already JSON text (`"k": v, ...`, a fragment) appended inside the open
  /// object.
  Writer& raw_members(std::string_view members);

  /// key(name).value(v) in one call.
  template <class T>
  Writer& member(std::string_view name, const T& v) {
    return key(name).value(v);
  }
  Writer& member(std::string_view name, double v, NumberFormat f) { return key(name).value(v, f); }

  const std::string& str() const { return text_; }

 private:
  void before_value();

  std::string text_;
  Spacing spacing_;
  NumberFormat numbers_;
  std::vector<bool>
      first_;  ///< per open container (the bottom one is the top level): no member yet
  bool after_key_ = false;
};

}  // namespace jt::app::json
