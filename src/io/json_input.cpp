// JSON input with file/line/column errors: see include/terrafit/io/json_input.h.
#include "terrafit/io/json_input.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "terrafit/error.h"
#include "terrafit/io/csv.h"
#include "terrafit/io/number_format.h"

namespace terrafit::io {

std::string json_error_text(const nlohmann::json::exception& e) {
  std::string m = e.what();
  if (m.rfind("[json.exception.", 0) == 0) {
    const auto close = m.find("] ");
    if (close != std::string::npos) m.erase(0, close + 2);
  }
  return m;
}

nlohmann::json parse_json(const std::string& text, const std::string& source) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // "parse error at line L, column C: what" -> file:L: column C: not valid JSON: what
    std::string m = json_error_text(e);
    long line = 0, column = 0;
    int used = 0;
    if (std::sscanf(m.c_str(), "parse error at line %ld, column %ld: %n", &line, &column, &used) == 2 && used > 0)
      m.erase(0, static_cast<std::size_t>(used));
    else if (m.rfind("parse error: ", 0) == 0)
      m.erase(0, 13);
    const std::string where = column > 0 ? "column " + std::to_string(column) + ": " : "";
    throw InputError(source, line, "", where + "not valid JSON: " + m);
  } catch (const nlohmann::json::exception& e) {
    // e.g. out_of_range.406 "number overflow parsing '1e999'"
    throw InputError(source, 0, "", "not valid JSON: " + json_error_text(e) +
                                        (e.id == 406 ? " (beyond the range of a double)" : ""));
  }
}

nlohmann::json read_json_file(const std::string& path) { return parse_json(read_file(path), path); }

std::string json_found_text(const nlohmann::json& j) {
  if (j.is_string()) return "\"" + j.get<std::string>() + "\"";
  if (j.is_number()) return number::significant(j.get<double>(), 6);
  if (j.is_null()) return "null";
  if (j.is_boolean()) return j.get<bool>() ? "true" : "false";
  if (j.is_array()) return j.empty() ? "an empty array" : "an array";
  return "an object";
}

namespace {
using Want = JsonFields::Want;

const char* want_text(Want w) {
  switch (w) {
    case Want::kString:
      return "a string";
    case Want::kNumber:
      return "a number";
    case Want::kNumberOrNull:
      return "a number or null";
    case Want::kCount:
      return "a whole number >= 0";
    case Want::kNonEmptyArray:
      return "a non-empty array";
    case Want::kObject:
      return "an object";
  }
  return "";
}

bool is_count(const nlohmann::json& j) {
  return j.is_number_unsigned() || (j.is_number_integer() && j.get<long long>() >= 0);
}

bool is(const nlohmann::json& j, Want w) {
  switch (w) {
    case Want::kString:
      return j.is_string();
    case Want::kNumber:
      return j.is_number();
    case Want::kNumberOrNull:
      return j.is_number() || j.is_null();
    case Want::kCount:
      return is_count(j);
    case Want::kNonEmptyArray:
      return j.is_array() && !j.empty();
    case Want::kObject:
      return j.is_object();
  }
  return false;
}
}  // namespace

JsonFields::JsonFields(const nlohmann::json& object, std::string source, std::string path)
    : j_(object), source_(std::move(source)), path_(std::move(path)) {
  if (!j_.is_object()) fail("", "a JSON object", j_);
}

std::string JsonFields::at(const std::string& key) const {
  if (key.empty()) return path_;
  if (path_.empty()) return key;
  return key[0] == '[' ? path_ + key : path_ + "." + key;
}

void JsonFields::fail(const std::string& key, const std::string& message) const {
  const std::string where = at(key);
  throw InputError(source_ + ": " + (where.empty() ? "" : "key '" + where + "': ") + message);
}

void JsonFields::fail(const std::string& key, const std::string& expected, const nlohmann::json& found) const {
  fail(key, "expected " + expected + ", found " + json_found_text(found));
}

bool JsonFields::has(const std::string& key) {
  seen_.insert(key);
  return j_.contains(key);
}

void JsonFields::read(const std::string& key, double& v) {
  if (!has(key)) return;
  const nlohmann::json& x = j_.at(key);
  if (!x.is_number() || !std::isfinite(x.get<double>())) fail(key, "a number", x);
  v = x.get<double>();
}

void JsonFields::read(const std::string& key, int& v) {
  if (!has(key)) return;
  const nlohmann::json& x = j_.at(key);
  const bool fits = x.is_number_unsigned() ? x.get<unsigned long long>() <= static_cast<unsigned long long>(
                                                                               std::numeric_limits<int>::max())
                                           : x.is_number_integer() &&
                                                 x.get<long long>() >= std::numeric_limits<int>::min() &&
                                                 x.get<long long>() <= std::numeric_limits<int>::max();
  if (!fits) fail(key, "an integer", x);
  v = x.get<int>();
}

void JsonFields::read(const std::string& key, std::uint64_t& v) {
  if (!has(key)) return;
  const nlohmann::json& x = j_.at(key);
  if (!is_count(x)) fail(key, "a whole number >= 0", x);
  v = x.get<std::uint64_t>();
}

void JsonFields::read(const std::string& key, bool& v) {
  if (!has(key)) return;
  const nlohmann::json& x = j_.at(key);
  if (!x.is_boolean()) fail(key, "true or false", x);
  v = x.get<bool>();
}

void JsonFields::read(const std::string& key, std::string& v) {
  if (!has(key)) return;
  const nlohmann::json& x = j_.at(key);
  if (!x.is_string()) fail(key, "a string", x);
  v = x.get<std::string>();
}

JsonFields JsonFields::sub(const std::string& key) {
  seen_.insert(key);
  return object(key);
}

JsonFields JsonFields::object(const std::string& key) const { return JsonFields(need(key, Want::kObject), source_, at(key)); }

const nlohmann::json& JsonFields::raw(const std::string& key) {
  seen_.insert(key);
  if (!j_.contains(key)) fail(key, "expected a value, found none");
  return j_.at(key);
}

void JsonFields::ignore(const std::string& key) { seen_.insert(key); }

void JsonFields::finish() const {
  for (auto it = j_.begin(); it != j_.end(); ++it)
    if (!seen_.count(it.key())) fail(it.key(), "unknown key");
}

const nlohmann::json& JsonFields::need(const std::string& key, Want want) const {
  if (!j_.contains(key)) fail(key, "expected " + std::string(want_text(want)) + ", found none");
  const nlohmann::json& v = j_.at(key);
  if (!is(v, want)) fail(key, want_text(want), v);
  return v;
}

const nlohmann::json& JsonFields::one_of(const std::string& key, const std::vector<std::string>& allowed) const {
  const nlohmann::json& v = need(key, Want::kString);
  for (const std::string& a : allowed)
    if (v == a) return v;
  std::string list;
  for (std::size_t k = 0; k < allowed.size(); ++k)
    list += (k == 0 ? "" : (k + 1 == allowed.size() ? " or " : ", ")) + allowed[k];
  fail(key, list, v);
}

void JsonFields::numbers(const std::string& key, std::size_t size) const {
  const nlohmann::json& a = need(key, Want::kNonEmptyArray);
  if (size && a.size() != size)
    fail(key, "expected " + std::to_string(size) + " numbers, found " + json_found_text(a) + " of " +
                  std::to_string(a.size()));
  for (std::size_t k = 0; k < a.size(); ++k)
    if (!a[k].is_number()) fail(key + "[" + std::to_string(k) + "]", "a number", a[k]);
}

JsonFields JsonFields::element(const std::string& key, std::size_t k) const {
  const nlohmann::json& a = need(key, Want::kNonEmptyArray);
  const std::string where = key + "[" + std::to_string(k) + "]";
  if (k >= a.size()) fail(where, "expected an element, found none");
  if (!a[k].is_object()) fail(where, "an object", a[k]);
  return JsonFields(a[k], source_, at(where));
}

}  // namespace terrafit::io
