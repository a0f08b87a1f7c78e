// Reading a JSON input document with the error policy of every terrafit input (docs/robustness.md): a bad
// document is an InputError naming the file, the line and column where the JSON library gives them, and what was
// wrong in plain words -- never the library's own exception text ("[json.exception.parse_error.101] ...").
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

namespace terrafit::io {

// Parses `text`; `source` (a file name) names it in errors. Numbers beyond the double range (1e999) are an
// error, not infinity.
nlohmann::json parse_json(const std::string& text, const std::string& source);
// read_file + parse_json.
nlohmann::json read_json_file(const std::string& path);
// The message of a nlohmann exception without its "[json.exception.<kind>.<id>] " prefix.
std::string json_error_text(const nlohmann::json::exception& e);

// What a JSON value is, for an error's "found ...": a string in quotes, a number (6 digits), true/false, null,
// "an array" / "an empty array", "an object".
std::string json_found_text(const nlohmann::json& value);

// The checked reader of one JSON object's fields, for every terrafit JSON input (scenario files, the study and
// bulk-test documents a report reads). Every failure is an InputError of one line naming the file, the field's
// path from the document's root, what was expected and what was found:
//   s.json: key 'intrusion.speed_m_per_s': expected a number, found "fast"
//   s.json: key 'levels[1].mean_N': expected a number, found none
//   s.json: key 'bed.box_z_m': unknown key
//   s.json: expected a JSON object, found an array                        (the document itself)
// Two styles: optional fields that keep a default when absent (read(); finish() then refuses keys never asked
// for, so a misspelled key is an error), and required fields (need(), one_of(), numbers()).
class JsonFields {
 public:
  enum class Want { kString, kNumber, kNumberOrNull, kCount, kNonEmptyArray, kObject };

  // `object` must outlive the reader; not an object -> InputError. `path`: where it sits ("" for the root).
  JsonFields(const nlohmann::json& object, std::string source, std::string path = "");

  const nlohmann::json& doc() const { return j_; }
  const std::string& source() const { return source_; }
  std::string at(const std::string& key) const;  // the path of `key`: "bed.box_x_m", "levels[1]"

  // Failures: "<source>: key '<path of key>': <message>" ("<source>: <message>" for key ""), and the same with
  // the message "expected <expected>, found <json_found_text(found)>".
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;
  [[noreturn]] void fail(const std::string& key, const std::string& expected, const nlohmann::json& found) const;

  // Optional fields: absent keeps `v`; present and of another type fails. Each marks the key as known.
  bool has(const std::string& key);
  void read(const std::string& key, double& v);          // a finite number
  void read(const std::string& key, int& v);             // an integer that fits an int
  void read(const std::string& key, std::uint64_t& v);   // a whole number >= 0
  void read(const std::string& key, bool& v);            // true or false
  void read(const std::string& key, std::string& v);     // a string
  // A string turned into an enumeration by `from`, whose InputError becomes this key's failure.
  template <typename E, typename F>
  void read_enum(const std::string& key, E& v, F from) {
    if (!has(key)) return;
    std::string s;
    read(key, s);
    try {
      v = from(s);
    } catch (const std::exception& e) {
      fail(key, e.what());
    }
  }
  JsonFields sub(const std::string& key);                // the object at `key` (present; an object)
  const nlohmann::json& raw(const std::string& key);     // the value at `key` (present), unchecked
  void ignore(const std::string& key);                   // known, not read
  void finish() const;                                   // a key never asked for -> "unknown key"

  // Required fields: present and of the wanted kind, else fail ("found none" when absent).
  const nlohmann::json& need(const std::string& key, Want want) const;
  // A required string that is one of `allowed` ("expected a, b or c").
  const nlohmann::json& one_of(const std::string& key, const std::vector<std::string>& allowed) const;
  // A required array of numbers, of `size` numbers unless size is 0.
  void numbers(const std::string& key, std::size_t size) const;
  // The required object at `key`, and the object at element k of the required array `key` ("levels[k]").
  JsonFields object(const std::string& key) const;
  JsonFields element(const std::string& key, std::size_t k) const;

 private:
  const nlohmann::json& j_;
  std::string source_, path_;
  std::set<std::string> seen_;
};

}  // namespace terrafit::io
