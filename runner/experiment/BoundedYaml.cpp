#include "runner/experiment/BoundedYaml.h"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>
#include <unordered_map>
#include <vector>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include "runner/experiment/YamlConfig.h"

namespace stairlab {
namespace {

// Counts the nodes of a document as yaml-cpp would build them with every alias expanded, and the
// depth of collections, refusing at the first node past a bound.
class BoundsCheck : public YAML::EventHandler {
 public:
  BoundsCheck(const YamlBounds& bounds, const std::string& where) : bounds_(bounds), where_(where) {}

  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents_ > 1)
      refuse(mark, "a second YAML document (expected one document; '---' starts another)");
  }
  void OnDocumentEnd() override {}
  void OnAnchor(const YAML::Mark&, const std::string& name) override { pending_name_ = name; }

  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override { leaf(mark, anchor); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor, const std::string&) override {
    leaf(mark, anchor);
  }

  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    for (const Open& open : open_)
      if (open.anchor == anchor)
        refuse(mark, "alias *" + nameOf(anchor) + " inside its own anchor (expected no alias cycle)");
    const auto it = closed_.find(anchor);
    if (it == closed_.end()) return;  // yaml-cpp refuses an unknown anchor itself
    add(mark, it->second.nodes, it->second.height);
  }

  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(mark, anchor);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor, YAML::EmitterStyle::value) override {
    open(mark, anchor);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Open {
    YAML::anchor_t anchor;
    uint64_t nodes_before;  // nodes_ when it opened, itself excluded
    int level;              // collections open around it, itself included
    int deepest;            // the deepest level reached inside it so far
  };
  struct Closed {
    uint64_t nodes;  // itself and everything inside, aliases expanded
    int height;      // collection levels it spans (0 for a scalar)
  };

  [[noreturn]] void refuse(const YAML::Mark& mark, const std::string& what) const {
    throw YamlConfigError(where_ + ": " + what + " at line " + std::to_string(mark.line + 1));
  }

  std::string nameOf(YAML::anchor_t anchor) const {
    const auto it = names_.find(anchor);
    return it == names_.end() ? std::to_string(anchor) : it->second;
  }

  void remember(YAML::anchor_t anchor) {
    if (anchor == YAML::NullAnchor) return;
    names_[anchor] = pending_name_;
    pending_name_.clear();
  }

  // `nodes` more nodes spanning `height` collection levels below the innermost open collection.
  void add(const YAML::Mark& mark, uint64_t nodes, int height) {
    nodes_ += nodes;  // each addend is at most max_nodes + 1: no overflow
    if (nodes_ > bounds_.max_nodes)
      refuse(mark, "more than " + std::to_string(bounds_.max_nodes) +
                       " YAML nodes, aliases expanded (expected at most " + std::to_string(bounds_.max_nodes) + ")");
    const int level = static_cast<int>(open_.size()) + height;
    if (level > bounds_.max_depth)
      refuse(mark, "YAML nested deeper than " + std::to_string(bounds_.max_depth) + " levels, aliases expanded (expected at most " +
                       std::to_string(bounds_.max_depth) + ")");
    if (!open_.empty()) open_.back().deepest = std::max(open_.back().deepest, level);
  }

  void leaf(const YAML::Mark& mark, YAML::anchor_t anchor) {
    remember(anchor);
    add(mark, 1, 0);
    if (anchor != YAML::NullAnchor) closed_[anchor] = {1, 0};
  }

  void open(const YAML::Mark& mark, YAML::anchor_t anchor) {
    remember(anchor);
    add(mark, 1, 1);
    const int level = static_cast<int>(open_.size()) + 1;
    open_.push_back({anchor, nodes_ - 1, level, level});
  }

  void close() {
    const Open done = open_.back();
    open_.pop_back();
    if (!open_.empty()) open_.back().deepest = std::max(open_.back().deepest, done.deepest);
    if (done.anchor != YAML::NullAnchor) closed_[done.anchor] = {nodes_ - done.nodes_before, done.deepest - done.level + 1};
  }

  const YamlBounds& bounds_;
  const std::string& where_;
  int documents_ = 0;
  uint64_t nodes_ = 0;
  std::vector<Open> open_;
  std::unordered_map<YAML::anchor_t, Closed> closed_;
  std::unordered_map<YAML::anchor_t, std::string> names_;
  std::string pending_name_;
};

std::string bytesText(size_t bytes) {
  return std::to_string(bytes) + " bytes" + (bytes % (size_t{1} << 20) == 0 ? " (" + std::to_string(bytes >> 20) + " MiB)" : "");
}

}  // namespace

YAML::Node loadBoundedYaml(const std::string& text, const std::string& where, const YamlBounds& bounds) {
  if (text.size() > bounds.max_bytes)
    throw YamlConfigError(where + ": more than " + bytesText(bounds.max_bytes) + " of YAML (expected at most that)");
  {
    std::istringstream stream(text);
    YAML::Parser parser(stream);
    BoundsCheck check(bounds, where);
    while (parser.HandleNextDocument(check)) {
    }
  }
  return YAML::Load(text);
}

std::string readBoundedYamlFile(const std::string& path, const YamlBounds& bounds) {
  std::error_code error;
  const auto size = std::filesystem::file_size(path, error);
  const std::string limit = "expected a YAML file of at most " + bytesText(bounds.max_bytes);
  if (!error && size > bounds.max_bytes)
    throw YamlConfigError(path + ": file of " + std::to_string(size) + " bytes (" + limit + ")");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw YamlConfigError(path + ": cannot open file (expected a YAML file)");
  // Read in chunks up to one byte past the bound: a file that grew since its size was taken, or
  // one without a size (a pipe), is refused the same way.
  std::string bytes;
  char chunk[65536];
  while (in && bytes.size() <= bounds.max_bytes) {
    in.read(chunk, sizeof chunk);
    bytes.append(chunk, static_cast<size_t>(in.gcount()));
  }
  if (in.bad()) throw YamlConfigError(path + ": cannot read file (expected a YAML file)");
  if (bytes.size() > bounds.max_bytes)
    throw YamlConfigError(path + ": file of more than " + bytesText(bounds.max_bytes) + " (expected a YAML file of at most that)");
  return bytes;
}

}  // namespace stairlab
