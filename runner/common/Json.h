// A minimal ordered JSON writer for command output and result files (numbers round-trip exactly).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

namespace stairlab {

class JsonObject {
 public:
  JsonObject& add(const std::string& key, double value);
  JsonObject& add(const std::string& key, int value);
  JsonObject& add(const std::string& key, const std::string& value);
  JsonObject& add(const std::string& key, const char* value) { return add(key, std::string(value)); }
  JsonObject& add(const std::string& key, const Eigen::VectorXd& values);
  JsonObject& add(const std::string& key, const std::vector<std::string>& values);
  JsonObject& add(const std::string& key, const JsonObject& object);
  // Pretty-printed with two-space indentation.
  std::string str(int indent = 0) const;

 private:
  std::vector<std::pair<std::string, std::string>> items_;  // key -> serialized value
  std::vector<bool> is_object_;
  std::vector<JsonObject> objects_;
};

std::string jsonNumber(double value);
std::string jsonString(const std::string& text);

}  // namespace stairlab
