// A flat JSON object written key after key (summary.json): strings escaped as RFC 8259 asks,
// numbers with 17 significant digits (they read back to the same double), and a non-finite number
// as null, which JSON has instead of NaN and infinities.
#pragma once

#include <cstdint>
#include <string>

namespace sable {

class JsonObject {
 public:
  JsonObject& add(const std::string& key, const std::string& value);
  JsonObject& add(const std::string& key, const char* value) { return add(key, std::string(value)); }
  JsonObject& add(const std::string& key, double value);
  JsonObject& add(const std::string& key, std::int64_t value);
  JsonObject& add(const std::string& key, std::uint64_t value);
  JsonObject& add(const std::string& key, bool value);
  // The object, one key a line, ending in a newline.
  std::string text() const { return body_.empty() ? "{}\n" : "{\n" + body_ + "\n}\n"; }

 private:
  void put(const std::string& key, const std::string& json_value);
  std::string body_;
};

// A string as a JSON string literal, quotes included.
std::string json_string(const std::string& s);

}  // namespace sable
