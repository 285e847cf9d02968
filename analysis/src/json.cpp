#include "jumptrack/analysis/json.hpp"

#include <cmath>
#include <cstdio>

namespace jt::app::json {

std::string quote(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += b;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string number(double v, NumberFormat f) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, f.fixed ? "%.*f" : "%.*g", f.digits, v);
  std::string out = b;
  if (f.point && out.find_first_of(".eE") == std::string::npos) out += ".0";
  return out;
}

Writer::Writer(Spacing spacing, NumberFormat numbers)
    : spacing_(spacing), numbers_(numbers), first_{true} {}

void Writer::before_value() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (!first_.back()) text_ += spacing_ == Spacing::kSpaced ? ", " : ",";
  first_.back() = false;
}

Writer& Writer::begin_object() {
  before_value();
  text_ += '{';
  first_.push_back(true);
  return *this;
}

Writer& Writer::end_object() {
  first_.pop_back();
  text_ += '}';
  return *this;
}

Writer& Writer::begin_array() {
  before_value();
  text_ += '[';
  first_.push_back(true);
  return *this;
}

Writer& Writer::end_array() {
  first_.pop_back();
  text_ += ']';
  return *this;
}

Writer& Writer::key(std::string_view name) {
  before_value();
  text_ += quote(name);
  text_ += spacing_ == Spacing::kSpaced ? ": " : ":";
  after_key_ = true;
  return *this;
}

Writer& Writer::value(std::string_view s) {
  before_value();
  text_ += quote(s);
  return *this;
}

Writer& Writer::value(bool b) { return raw(b ? "true" : "false"); }

Writer& Writer::value(double v, NumberFormat f) { return raw(number(v, f)); }

Writer& Writer::null() { return raw("null"); }

Writer& Writer::raw(std::string_view json_text) {
  before_value();
  text_ += json_text;
  return *this;
}

Writer& Writer::raw_members(std::string_view members) {
  if (members.empty()) return *this;
  before_value();
  text_ += members;
  return *this;
}

}  // namespace jt::app::json
