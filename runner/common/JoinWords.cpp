#include "runner/common/JoinWords.h"

namespace stairlab {

std::string joinWords(const std::vector<std::string>& words, const std::string& separator) {
  std::string text;
  for (size_t i = 0; i < words.size(); ++i) text += (i ? separator : "") + words[i];
  return text;
}

}  // namespace stairlab
