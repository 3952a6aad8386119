// A small streaming JSON writer for the page's data: commas and nesting kept track of, numbers
// and strings as tools/famc/json_text.h writes them.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "tools/famc/json_text.h"

namespace famc::inspect {

class JsonWriter {
 public:
  JsonWriter& begin_object() { return open('{'); }
  JsonWriter& end_object() { return close('}'); }
  JsonWriter& begin_array() { return open('['); }
  JsonWriter& end_array() { return close(']'); }
  // The key of the next value in an object.
  JsonWriter& key(std::string_view k) {
    comma();
    out_ += cli::json_string(std::string(k));
    out_ += ':';
    keyed_ = true;
    return *this;
  }
  JsonWriter& value(const std::string& s) { return raw(cli::json_string(s)); }
  JsonWriter& value(const char* s) { return raw(cli::json_string(s)); }
  JsonWriter& value(double v) { return raw(cli::json_number(v)); }
  JsonWriter& value(int64_t v) { return raw(std::to_string(v)); }
  JsonWriter& value(uint64_t v) { return raw(std::to_string(v)); }
  JsonWriter& value(int v) { return raw(std::to_string(v)); }
  JsonWriter& value(bool v) { return raw(v ? "true" : "false"); }
  JsonWriter& null() { return raw("null"); }
  template <class T>
  JsonWriter& values(const std::vector<T>& v) {
    begin_array();
    for (const T& x : v) value(x);
    return end_array();
  }
  // Text that is JSON already.
  JsonWriter& raw(std::string_view json) {
    comma();
    out_ += json;
    return *this;
  }
  template <class T>
  JsonWriter& field(std::string_view k, const T& v) {
    key(k);
    return value(v);
  }
  const std::string& text() const { return out_; }
  std::string take() { return std::move(out_); }

 private:
  JsonWriter& open(char c) {
    comma();
    out_ += c;
    first_.push_back(true);
    return *this;
  }
  JsonWriter& close(char c) {
    out_ += c;
    first_.pop_back();
    return *this;
  }
  void comma() {
    if (keyed_) {
      keyed_ = false;
      return;
    }
    if (!first_.empty()) {
      if (!first_.back()) out_ += ',';
      first_.back() = false;
    }
  }
  std::string out_;
  std::vector<bool> first_;
  bool keyed_ = false;
};

}  // namespace famc::inspect
