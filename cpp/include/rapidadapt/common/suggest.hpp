#pragma once
// "Did you mean …?" for misspelt names (scenarios, arenas, options): the candidate closest to a
// word by edit distance (Damerau–Levenshtein with adjacent transpositions, case-insensitive).
#include <string>
#include <vector>

namespace rapidadapt {

// The closest candidate within max(2, word.size() / 3) edits, or "" when none is that close.
std::string closest_name(const std::string& word, const std::vector<std::string>& candidates);
// " (did you mean 'NAME'?)" when closest_name finds one, else "".
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace rapidadapt
