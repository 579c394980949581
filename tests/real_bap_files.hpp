// The VREng .bap files under ../shared/data/bap and .fap files anywhere under ../shared/data
// (GPL: read there, never copied), sorted.
#pragma once

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

inline const std::string kBapDir = std::string(BONESTREAM_SHARED_DATA) + "/bap";

inline std::vector<std::string> RealBapFiles() {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(kBapDir)) {
    if (!e.is_regular_file()) continue;
    const std::string name = e.path().filename().string();
    if (name == "SOURCE.md" || name == "INVENTORY.tsv") continue;
    files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

inline std::vector<std::string> RealFapFiles() {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(std::string(BONESTREAM_SHARED_DATA))) {
    if (e.is_regular_file() && e.path().extension() == ".fap") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}
