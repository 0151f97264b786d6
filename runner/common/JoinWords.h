// Words joined into one line with a separator ("a, b, c"; "k=v k2=v2"): the one join of the
// runner's messages, descriptions and labels.
#pragma once

#include <string>
#include <vector>

namespace stairlab {

std::string joinWords(const std::vector<std::string>& words, const std::string& separator = " ");

}  // namespace stairlab
