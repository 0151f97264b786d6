#include "runner/common/OutputFields.h"

#include <cmath>

namespace stairlab {
namespace {

std::string boundText(double value) {
  if (std::isinf(value)) return value > 0 ? "∞" : "−∞";
  return printedValue(value);
}

// A '|' inside a cell would end it.
std::string markdownCell(const std::string& text) {
  std::string out;
  for (const char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

}  // namespace

int unitDecimals(const std::string& unit) {
  if (unit == "m") return 6;
  if (unit == "rad") return 5;
  if (unit == "s" || unit == "N" || unit == "N·m") return 3;
  return -1;
}

std::string domainText(const Domain& domain) {
  switch (domain.kind) {
    case Domain::Kind::Any: return "";
    case Domain::Kind::FrameName: return "a frame of the model";
    case Domain::Kind::JointNames: return "joints of the model";
    case Domain::Kind::FilePath: return "a file";
    case Domain::Kind::Choice: return domain.choices;
    case Domain::Kind::Interval: break;
  }
  const bool open_below = domain.min_open || std::isinf(domain.min);
  const bool open_above = domain.max_open || std::isinf(domain.max);
  std::string text = open_below ? "(" : "[";
  text += boundText(domain.min);
  text += ", ";
  text += boundText(domain.max);
  text += open_above ? ")" : "]";
  return text;
}

void appendMarkdownRow(std::string& table, const std::string& key, const FieldInfo& info) {
  table += "| `" + key + "` | " + info.unit + " | " + domainText(info.domain) + " | " + markdownCell(info.doc) + " |\n";
}

}  // namespace stairlab
