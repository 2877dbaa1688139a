// The key reference in config/README.md ("Key reference") against the loaders: every key a
// loader accepts (config::KeyRecorder, recorded while loading every shipped file and the
// variants in reference/) must have a row with a description, and every row must name a key
// the loader accepts. Run with --print-keys to list the keys the loaders accept.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "config/loader/can_map.h"
#include "config/loader/quantity.h"
#include "config/loader/scenario.h"
#include "config/loader/track_config.h"
#include "config/loader/train_config.h"

namespace brake_hil::config {
namespace {

namespace fs = std::filesystem;

const std::string kSource = BRAKE_HIL_SOURCE_DIR;

// Files of one kind: config/<dir>/*.yaml and tests/config/reference/<prefix>-*.yaml.
std::vector<std::string> FilesOf(const std::string& dir, const std::string& prefix) {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(kSource + "/config/" + dir))
    if (e.path().extension() == ".yaml") files.push_back(e.path().string());
  for (const auto& e : fs::directory_iterator(kSource + "/tests/config/reference"))
    if (e.path().filename().string().rfind(prefix + "-", 0) == 0)
      files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

template <typename Load>
std::set<std::string> KeysOf(const std::vector<std::string>& files, Load load) {
  KeyRecorder recorder;
  for (const auto& f : files) {
    try {
      load(f);
    } catch (const ConfigError& e) {
      ADD_FAILURE() << "a shipped or reference file must load: " << e.what();
    }
  }
  return recorder.keys();
}

struct Kind {
  std::string heading;  // "### <heading>" under "## Key reference"
  std::set<std::string> keys;
};

std::vector<Kind> LoaderKinds() {
  return {
      {"Train file keys",
       KeysOf(FilesOf("trains", "train"), [](const std::string& f) { (void)LoadTrain(f); })},
      {"Scenario file keys", KeysOf(FilesOf("scenarios", "scenario"),
                                    [](const std::string& f) { (void)LoadScenario(f); })},
      {"Track file keys",
       KeysOf(FilesOf("tracks", "track"), [](const std::string& f) { (void)LoadTrack(f); })},
      {"CAN map keys",
       KeysOf(FilesOf("can", "can-map"), [](const std::string& f) { (void)LoadCanMap(f); })},
  };
}

// Rows of the reference: heading -> (key -> description).
std::map<std::string, std::map<std::string, std::string>> ReadReference(const std::string& path) {
  std::ifstream in(path);
  std::map<std::string, std::map<std::string, std::string>> out;
  std::string line, heading;
  bool in_reference = false;
  const std::regex row(R"(^\|\s*`([^`]+)`\s*\|(.*)\|\s*$)");
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) {
      in_reference = line == "## Key reference";
      heading.clear();
      continue;
    }
    if (!in_reference) continue;
    if (line.rfind("### ", 0) == 0) {
      heading = line.substr(4);
      out[heading];
      continue;
    }
    std::smatch m;
    if (!heading.empty() && std::regex_match(line, m, row)) {
      std::string desc = m[2].str();
      // The description is the last column; strip the other columns' separators.
      const auto bar = desc.rfind('|');
      if (bar != std::string::npos) desc = desc.substr(bar + 1);
      desc = std::regex_replace(desc, std::regex(R"(^\s+|\s+$)"), "");
      out[heading][m[1].str()] = desc;
    }
  }
  return out;
}

TEST(ConfigReferenceTest, EveryLoaderKeyIsDocumentedAndEveryDocumentedKeyExists) {
  const std::string readme = kSource + "/config/README.md";
  const auto reference = ReadReference(readme);
  ASSERT_FALSE(reference.empty()) << readme << " has no '## Key reference' section";
  for (const Kind& kind : LoaderKinds()) {
    SCOPED_TRACE(kind.heading);
    ASSERT_GT(kind.keys.size(), 3u) << "the loaders recorded almost nothing";
    const auto it = reference.find(kind.heading);
    ASSERT_NE(it, reference.end()) << readme << ": no '### " << kind.heading << "' table";
    for (const auto& key : kind.keys) {
      const auto row = it->second.find(key);
      EXPECT_NE(row, it->second.end())
          << "key '" << key << "' is accepted by the loader but not documented in " << readme
          << " under '### " << kind.heading << "'";
      if (row != it->second.end()) {
        EXPECT_GE(row->second.size(), 8u) << "key '" << key << "' has no description";
      }
    }
    for (const auto& [key, desc] : it->second) {
      EXPECT_EQ(kind.keys.count(key), 1u)
          << readme << " documents '" << key << "' under '### " << kind.heading
          << "', but the loader does not accept it (stale or misspelt)";
    }
  }
}

}  // namespace
}  // namespace brake_hil::config

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--print-keys") {
      for (const auto& kind : brake_hil::config::LoaderKinds()) {
        std::cout << "### " << kind.heading << "\n";
        for (const auto& k : kind.keys) std::cout << k << "\n";
      }
      return 0;
    }
  }
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
