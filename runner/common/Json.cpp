#include "runner/common/Json.h"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace stairlab {

std::string jsonNumber(double value) {
  if (!std::isfinite(value)) return "null";
  // The shortest representation that round-trips, printed as "%.*g" with at least 6 digits: the
  // digit count comes from std::to_chars' shortest scientific form (one printf instead of a
  // printf-strtod search per precision; the same text, checked on 3e6 values).
  char shortest[32];
  const char* const end = std::to_chars(shortest, shortest + sizeof shortest, value, std::chars_format::scientific).ptr;
  int digits = 0;
  bool leading = true;
  for (const char* c = shortest; c != end && *c != 'e'; ++c) {
    if (*c < '0' || *c > '9' || (leading && *c == '0')) continue;
    leading = false;
    ++digits;
  }
  const int precision = digits < 6 ? 6 : digits > 16 ? 17 : digits;
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*g", precision, value);
  return buffer;
}

std::string jsonString(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buffer[8];
          std::snprintf(buffer, sizeof buffer, "\\u%04x", c);
          out += buffer;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

JsonObject& JsonObject::add(const std::string& key, double value) {
  items_.emplace_back(key, jsonNumber(value));
  is_object_.push_back(false);
  return *this;
}

JsonObject& JsonObject::add(const std::string& key, int value) {
  items_.emplace_back(key, std::to_string(value));
  is_object_.push_back(false);
  return *this;
}

JsonObject& JsonObject::add(const std::string& key, const std::string& value) {
  items_.emplace_back(key, jsonString(value));
  is_object_.push_back(false);
  return *this;
}

JsonObject& JsonObject::add(const std::string& key, const Eigen::VectorXd& values) {
  std::string text = "[";
  for (int i = 0; i < values.size(); ++i) text += (i ? ", " : "") + jsonNumber(values[i]);
  items_.emplace_back(key, text + "]");
  is_object_.push_back(false);
  return *this;
}

JsonObject& JsonObject::add(const std::string& key, const std::vector<std::string>& values) {
  std::string text = "[";
  for (size_t i = 0; i < values.size(); ++i) text += (i ? ", " : "") + jsonString(values[i]);
  items_.emplace_back(key, text + "]");
  is_object_.push_back(false);
  return *this;
}

JsonObject& JsonObject::add(const std::string& key, const JsonObject& object) {
  items_.emplace_back(key, std::to_string(objects_.size()));
  is_object_.push_back(true);
  objects_.push_back(object);
  return *this;
}

std::string JsonObject::str(int indent) const {
  if (items_.empty()) return "{}";
  const std::string pad(indent + 2, ' ');
  std::string out = "{\n";
  for (size_t i = 0; i < items_.size(); ++i) {
    const std::string value = is_object_[i] ? objects_[std::stoul(items_[i].second)].str(indent + 2) : items_[i].second;
    out += pad + jsonString(items_[i].first) + ": " + value + (i + 1 < items_.size() ? ",\n" : "\n");
  }
  return out + std::string(indent, ' ') + "}";
}

}  // namespace stairlab
