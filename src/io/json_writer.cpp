#include "sable/io/json_writer.hpp"

#include <cmath>
#include <cstdio>

namespace sable {

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += ch;  // UTF-8 passes through as it is
        }
    }
  }
  return out + "\"";
}

void JsonObject::put(const std::string& key, const std::string& json_value) {
  if (!body_.empty()) body_ += ",\n";
  body_ += "  " + json_string(key) + ": " + json_value;
}

JsonObject& JsonObject::add(const std::string& key, const std::string& value) {
  put(key, json_string(value));
  return *this;
}

JsonObject& JsonObject::add(const std::string& key, double value) {
  if (!std::isfinite(value)) {
    put(key, "null");
    return *this;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", value);
  put(key, buf);
  return *this;
}

JsonObject& JsonObject::add(const std::string& key, std::int64_t value) {
  put(key, std::to_string(value));
  return *this;
}

JsonObject& JsonObject::add(const std::string& key, std::uint64_t value) {
  put(key, std::to_string(value));
  return *this;
}

JsonObject& JsonObject::add(const std::string& key, bool value) {
  put(key, value ? "true" : "false");
  return *this;
}

}  // namespace sable
